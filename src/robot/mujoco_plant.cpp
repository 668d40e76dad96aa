#include "robot/mujoco_plant.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "dyra/robot/robot_mjcf.hpp"

namespace dyra {

MujocoPlant::MujocoPlant(const RobotDescription& truth, const InverseDynamicsLaw& law, double coulomb_smoothing,
                         double timestep)
    : n_(truth.dof()), law_(law), law_ws_(law.make_workspace()), smoothing_(coulomb_smoothing), timestep_(timestep) {
  if (law.dof() != n_)
    throw std::invalid_argument(fmt::format("MuJoCo plant: the inner loop has {} joints, the robot {}", law.dof(), n_));
  if (!(std::isfinite(timestep) && timestep > 0.0))
    throw std::invalid_argument(fmt::format("MuJoCo plant: timestep {}: expected > 0 s", timestep));
  RobotDescription symmetric = truth;
  coulomb_offset_.setZero(n_);
  lower_.resize(n_);
  upper_.resize(n_);
  for (int i = 0; i < n_; ++i) {
    LinkDescription& link = symmetric.links[i];
    const double c = (link.coulomb_positive - link.coulomb_negative) / 2;
    coulomb_offset_(i) = (link.coulomb_positive + link.coulomb_negative) / 2;
    link.coulomb_positive = c;
    link.coulomb_negative = -c;
    const bool range = !link.continuous && link.lower < link.upper;
    lower_(i) = range ? link.lower : -std::numeric_limits<double>::infinity();
    upper_(i) = range ? link.upper : std::numeric_limits<double>::infinity();
  }
  mujoco::Compiled compiled = mujoco::compile_text(robot_mjcf(symmetric), "truth.xml");
  if (!compiled.model) throw std::invalid_argument("MuJoCo plant: MuJoCo rejected the robot: " + compiled.error);
  model_ = std::move(compiled.model);
  model_->opt.timestep = timestep;
  model_->opt.integrator = mjINT_RK4;
  model_->opt.disableflags |= mjDSBL_CONTACT | mjDSBL_LIMIT;
  data_.reset(mj_makeData(model_.get()));
  if (model_->nv != n_ || model_->nq != n_)
    throw std::invalid_argument(
        fmt::format("MuJoCo plant: MuJoCo compiled {} degrees of freedom for a robot of {}", model_->nv, n_));
}

void MujocoPlant::actuate(ConstVectorRef x, ConstVectorRef u, VectorRef held) {
  law_.torque(law_ws_, x.head(n_), x.tail(n_), u, held);
}

// The held torque, less the asymmetric Coulomb remainder at the current speed.
void MujocoPlant::apply(ConstVectorRef held) {
  for (int i = 0; i < n_; ++i) {
    const double v = data_->qvel[i];
    const double weight = smoothing_ > 0.0 ? std::tanh(std::abs(v) / smoothing_) : (v != 0.0 ? 1.0 : 0.0);
    data_->qfrc_applied[i] = held(i) - weight * coulomb_offset_(i);
  }
}

void MujocoPlant::derivative(ConstVectorRef x, ConstVectorRef held, VectorRef xdot) {
  for (int i = 0; i < n_; ++i) data_->qpos[i] = x(i), data_->qvel[i] = x(n_ + i);
  apply(held);
  mj_forward(model_.get(), data_.get());
  for (int i = 0; i < n_; ++i) xdot(i) = x(n_ + i), xdot(n_ + i) = data_->qacc[i];
}

IntegrationStatus MujocoPlant::advance(double t0, double t1, VectorRef x, ConstVectorRef held,
                                       IntegratorStatistics& statistics) {
  for (int i = 0; i < n_; ++i) data_->qpos[i] = x(i), data_->qvel[i] = x(n_ + i);
  data_->time = t0;
  // Whole steps of at most `timestep` that end exactly at t1.
  const long steps = std::max(1L, static_cast<long>(std::ceil((t1 - t0) / timestep_ - 1e-9)));
  model_->opt.timestep = (t1 - t0) / static_cast<double>(steps);
  for (long s = 0; s < steps; ++s) {
    apply(held);
    mj_step(model_.get(), data_.get());
    ++statistics.steps;
    statistics.evaluations += 4;  // RK4
    for (int i = 0; i < n_; ++i)
      if (!std::isfinite(data_->qpos[i]) || !std::isfinite(data_->qvel[i])) {
        for (int j = 0; j < n_; ++j) x(j) = data_->qpos[j], x(n_ + j) = data_->qvel[j];
        return IntegrationStatus::kNonFinite;
      }
    // MuJoCo resets a state whose accelerations are not finite (mjWARN_BADQACC) instead of failing.
    if (data_->warning[mjWARN_BADQACC].number > 0) {
      for (int j = 0; j < 2 * n_; ++j) x(j) = std::numeric_limits<double>::quiet_NaN();
      return IntegrationStatus::kNonFinite;
    }
  }
  for (int i = 0; i < n_; ++i) x(i) = data_->qpos[i], x(n_ + i) = data_->qvel[i];
  return IntegrationStatus::kOk;
}

}  // namespace dyra
