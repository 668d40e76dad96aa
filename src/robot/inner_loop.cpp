#include "dyra/robot/inner_loop.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace dyra {

InverseDynamicsLaw::InverseDynamicsLaw(const RobotDescription& truth, const RobotDescription& unloaded,
                                       const Estimate& estimate, const Vector& diagonal, double coulomb_smoothing)
    : loop_(estimate.loop), dof_(truth.dof()), smoothing_(coulomb_smoothing) {
  std::string error;
  if (!estimate.IsValid(dof_, &error)) throw std::invalid_argument("estimate: " + error);
  if (unloaded.dof() != dof_)
    throw std::invalid_argument(
        fmt::format("inner loop: the unloaded robot has {} joints, expected {}", unloaded.dof(), dof_));
  switch (loop_) {
    case InnerLoop::kPFL:
      model_.emplace(truth);
      break;
    case InnerLoop::kAID:
      if (estimate.model)
        model_.emplace(*estimate.model);
      else
        model_.emplace(with_payload(unloaded, estimate.payload->nominal, estimate.payload->offset));
      break;
    case InnerLoop::kSID:
    case InnerLoop::kDS:
      if (diagonal.size() != dof_ || !diagonal.allFinite() || !(diagonal.minCoeff() > 0.0))
        throw std::invalid_argument(
            fmt::format("inner loop {}: the M_hat diagonal has {} entries; expected {} positive numbers",
                        to_string(loop_), diagonal.size(), dof_));
      diagonal_ = diagonal;
      if (loop_ == InnerLoop::kSID) gravity_.emplace(truth);
      break;
    case InnerLoop::kGC:
      gravity_.emplace(truth);
      break;
    case InnerLoop::kNID:
      break;
  }
}

InverseDynamicsLaw::Workspace InverseDynamicsLaw::make_workspace() const {
  Workspace w;
  if (model_) w.model.emplace(*model_);
  if (gravity_) w.gravity.emplace(*gravity_);
  w.scratch.setZero(dof_);
  return w;
}

void InverseDynamicsLaw::torque(Workspace& w, ConstVectorRef q, ConstVectorRef qdot, ConstVectorRef u,
                                VectorRef tau) const {
  switch (loop_) {
    case InnerLoop::kPFL:
    case InnerLoop::kAID:
      inverse_dynamics(*model_, *w.model, q, qdot, u, tau);
      smooth_friction_torque(*model_, qdot, smoothing_, w.scratch);
      tau += w.scratch;
      return;
    case InnerLoop::kSID:
      gravity_torque(*gravity_, *w.gravity, q, w.scratch);
      tau = diagonal_.cwiseProduct(u) + w.scratch;
      return;
    case InnerLoop::kDS:
      tau = diagonal_.cwiseProduct(u);
      return;
    case InnerLoop::kGC:
      gravity_torque(*gravity_, *w.gravity, q, w.scratch);
      tau = u + w.scratch;
      return;
    case InnerLoop::kNID:
      tau = u;
      return;
  }
}

}  // namespace dyra
