#pragma once
// What the true robot and the controller's model of it give at one state, for the bounds'
// searches: M, M_hat, C, n_tilde, ||x|| (Evaluator), the decoding of a point of [0,1]^d into a
// configuration, direction, payload and speed (Decoder), ||n_tilde|| on the psi rows (NTilde), and
// the witnesses reported. Internal to the robot module.

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "dyra/robot/bounds.hpp"

namespace dyra::bounds_detail {

inline std::vector<int> all_or(const std::vector<int>& list, int n) {
  if (!list.empty()) return list;
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  return all;
}

inline RobotDescription unit_payload_model(const RobotDescription& truth, const Eigen::Vector3d& offset) {
  RobotDescription unit = truth;
  for (LinkDescription& link : unit.links) {
    link.inertial = LinkInertial{};
    link.rotor_inertia = 0.0;
    link.viscous = link.coulomb_positive = link.coulomb_negative = 0.0;
  }
  return with_payload(unit, 1.0, offset);
}

// The true robot (possibly with a payload parameter) and the controller's model of it.
class Evaluator {
 public:
  Evaluator(const RobotDescription& truth, const Estimate& estimate, const BoundsOptions& options)
      : estimate_(estimate),
        n_(truth.dof()),
        rows_(all_or(options.psi_joints, n_)),
        velocities_(all_or(options.psi_velocities, n_)),
        truth_(truth),
        truth_ws_(truth_) {
    // Sized here: the public members are declared before n_.
    for (Matrix* m : {&M, &Mhat, &C, &Chat, &work_}) m->resize(n_, n_);
    for (Vector* v : {&g, &ghat, &c, &chat, &v1_, &v2_}) v->resize(n_);
    std::string error;
    if (!estimate.IsValid(n_, &error)) throw std::invalid_argument("estimate: " + error);
    if (!options.IsValid(n_, &error)) throw std::invalid_argument("bounds options: " + error);
    std::vector<bool> covered(n_, false);
    for (int r : rows_) covered[r] = true;
    for (int i = 0; i < n_; ++i)
      if (!covered[i]) outside_.push_back(i);
    if (estimate.payload) {
      unit_.emplace(unit_payload_model(truth, estimate.payload->offset));
      unit_ws_.emplace(*unit_);
      Munit_.resize(n_, n_);
    }
    if (estimate.model) {
      model_.emplace(*estimate.model);
      model_ws_.emplace(*model_);
    }
  }

  int dof() const { return n_; }
  bool has_payload() const { return unit_.has_value(); }
  const PayloadRange& payload() const { return *estimate_.payload; }
  const std::vector<int>& rows() const { return rows_; }
  const std::vector<int>& velocities() const { return velocities_; }
  const std::vector<int>& outside() const { return outside_; }
  long evaluations = 0;
  Vector diagonal;

  // M (truth at payload p) and M_hat.
  void masses(const Vector& q, double p) {
    ++evaluations;
    payload_at_ = p;
    mass_matrix(truth_, truth_ws_, q, M);
    if (unit_) {
      mass_matrix(*unit_, *unit_ws_, q, Munit_);
      Mhat = M + payload().nominal * Munit_;
      M += p * Munit_;
      return;
    }
    switch (estimate_.loop) {
      case InnerLoop::kPFL:
        Mhat = M;
        break;
      case InnerLoop::kAID:
        mass_matrix(*model_, *model_ws_, q, Mhat);
        break;
      case InnerLoop::kSID:
      case InnerLoop::kDS:
        Mhat = diagonal.asDiagonal();
        break;
      case InnerLoop::kGC:
      case InnerLoop::kNID:
        Mhat.setIdentity();
        break;
    }
  }

  // ||M^-1||_2 = 1 / lambda_min(M); throws if M is not positive definite.
  double inverse_norm(const Vector& q) {
    const double lambda = Eigen::SelfAdjointEigenSolver<Matrix>(M, Eigen::EigenvaluesOnly).eigenvalues()(0);
    if (!(lambda > 0.0)) {
      if (unit_)
        throw std::invalid_argument(fmt::format(
            "robot '{}' with a payload of {:.6g} kg: M(q) is not positive definite at q = [{}] (smallest eigenvalue "
            "{:.6g}); the payload range [{:.6g}, {:.6g}] kg of the estimate is out of scale for this robot, or a "
            "link mass, inertia or rotor inertia is missing or wrong",
            truth_.description().name, payload_at_, fmt::join(q.data(), q.data() + q.size(), ", "), lambda,
            payload().min, payload().max));
      throw std::invalid_argument(fmt::format(
          "robot '{}': M(q) is not positive definite at q = [{}] (smallest eigenvalue {:.6g}); a link mass, inertia "
          "or rotor inertia is missing or wrong",
          truth_.description().name, fmt::join(q.data(), q.data() + q.size(), ", "), lambda));
    }
    return 1.0 / lambda;
  }

  // ||M^-1 M_hat - I|| as ||M^-1 (M_hat - M)||: exactly 0 when M_hat = M, no cancellation otherwise.
  double alpha_M() {
    work_ = M.llt().solve(Matrix(Mhat - M));
    return max_singular_value(work_);
  }

  // g (truth at p) and g_hat.
  void gravities(const Vector& q, double p) {
    ++evaluations;
    gravity_torque(truth_, truth_ws_, q, g);
    if (unit_) {
      gravity_torque(*unit_, *unit_ws_, q, v1_);
      ghat = g + payload().nominal * v1_;
      g += p * v1_;
      return;
    }
    switch (estimate_.loop) {
      case InnerLoop::kPFL:
      case InnerLoop::kSID:
      case InnerLoop::kGC:
        ghat = g;
        break;
      case InnerLoop::kAID:
        gravity_torque(*model_, *model_ws_, q, ghat);
        break;
      case InnerLoop::kDS:
      case InnerLoop::kNID:
        ghat.setZero();
        break;
    }
  }

  // C(q, w) w (truth at p) and C_hat(q, w) w.
  void coriolis(const Vector& q, const Vector& w, double p) {
    ++evaluations;
    coriolis_torque(truth_, truth_ws_, q, w, c);
    if (unit_) {
      coriolis_torque(*unit_, *unit_ws_, q, w, v1_);
      chat = c + payload().nominal * v1_;
      c += p * v1_;
      return;
    }
    if (estimate_.loop == InnerLoop::kPFL)
      chat = c;
    else if (estimate_.loop == InnerLoop::kAID)
      coriolis_torque(*model_, *model_ws_, q, w, chat);
    else
      chat.setZero();
  }

  // C(q, w) and C_hat(q, w) as matrices.
  void coriolis_matrices(const Vector& q, const Vector& w, double p) {
    ++evaluations;
    coriolis_matrix(truth_, truth_ws_, q, w, C);
    if (unit_) {
      coriolis_matrix(*unit_, *unit_ws_, q, w, work_);
      Chat = C + payload().nominal * work_;
      C += p * work_;
      return;
    }
    if (estimate_.loop == InnerLoop::kPFL)
      Chat = C;
    else if (estimate_.loop == InnerLoop::kAID)
      coriolis_matrix(*model_, *model_ws_, q, w, Chat);
    else
      Chat.setZero();
  }

  // f_hat - f at q' (viscous and Coulomb).
  void friction_error(const Vector& qdot, Vector& out) {
    if (unit_ || estimate_.loop == InnerLoop::kPFL) {
      out.setZero();  // a payload change leaves friction compensated; PFL is exact
      return;
    }
    friction_torque(truth_, qdot, v2_);
    if (estimate_.loop == InnerLoop::kAID) {
      friction_torque(*model_, qdot, out);
      out -= v2_;
    } else {
      out = -v2_;
    }
  }

  const RobotModel* estimate_model() const { return model_ ? &*model_ : nullptr; }

  Matrix M, Mhat, C, Chat;

 private:
  const Estimate& estimate_;
  int n_;
  std::vector<int> rows_, velocities_, outside_;
  RobotModel truth_;
  RobotWorkspace truth_ws_;
  std::optional<RobotModel> unit_, model_;
  std::optional<RobotWorkspace> unit_ws_, model_ws_;
  Matrix Munit_, work_;
  double payload_at_ = 0.0;  // the payload of the last masses() call, for messages

 public:
  Vector g, ghat, c, chat;

 private:
  Vector v1_, v2_;
};

inline double norm_of_rows(const Vector& v, const std::vector<int>& rows) {
  double s = 0.0;
  for (int r : rows) s += v(r) * v(r);
  return std::sqrt(s);
}

// Decodes a point of [0,1]^d into a configuration (q, unit direction w, payload, radius).
class Decoder {
 public:
  Decoder(const RobotDescription& truth, const Evaluator& eval, const BoundsOptions& options)
      : n_(truth.dof()), has_payload_(eval.has_payload()), lo_(n_), hi_(n_), qdot_(n_) {
    for (int i = 0; i < n_; ++i) {
      lo_(i) = truth.links[i].lower;
      hi_(i) = truth.links[i].upper;
    }
    if (has_payload_) {
      pmin_ = eval.payload().min;
      pmax_ = eval.payload().max;
    }
    if (options.trajectory) trajectory_ = &*options.trajectory;
    v_max_ = options.v_max;
  }
  bool on_trajectory() const { return trajectory_ != nullptr; }
  int config_dims() const { return (trajectory_ ? 1 : n_) + (has_payload_ ? 1 : 0); }
  int state_dims() const { return (trajectory_ ? 1 : 2 * n_) + (has_payload_ ? 1 : 0); }
  void set_v_max(double v) { v_max_ = v; }

  void config(const double* u, Vector& q, double& p) const {
    if (trajectory_) {
      trajectory_->at(u[0] * trajectory_->duration, q, qdot_);
      p = has_payload_ ? pmin_ + u[1] * (pmax_ - pmin_) : 0.0;
      return;
    }
    for (int i = 0; i < n_; ++i) q(i) = lo_(i) + u[i] * (hi_(i) - lo_(i));
    p = has_payload_ ? pmin_ + u[n_] * (pmax_ - pmin_) : 0.0;
  }
  // State points: q, then the direction (from [-1,1]^n, normalized), then the payload; on a
  // trajectory, the time and the payload. Returns false for a direction too short to normalize.
  bool state(const double* u, Vector& q, Vector& w, double& p) const {
    if (trajectory_) {
      trajectory_->at(u[0] * trajectory_->duration, q, w);
      p = has_payload_ ? pmin_ + u[1] * (pmax_ - pmin_) : 0.0;
      const double norm = w.norm();
      if (norm < 1e-12) return false;
      w /= norm;
      return true;
    }
    for (int i = 0; i < n_; ++i) q(i) = lo_(i) + u[i] * (hi_(i) - lo_(i));
    for (int i = 0; i < n_; ++i) w(i) = 2.0 * u[n_ + i] - 1.0;
    const double norm = w.norm();
    if (norm < 1e-9) return false;
    w /= norm;
    p = has_payload_ ? pmin_ + u[2 * n_] * (pmax_ - pmin_) : 0.0;
    return true;
  }
  // On a trajectory the speed is fixed by the time: ||q'(t)|| / v_max.
  double speed_fraction(const double* u) const {
    Vector q(n_);
    trajectory_->at(u[0] * trajectory_->duration, q, qdot_);
    return qdot_.norm() / v_max_;
  }

 private:
  int n_;
  bool has_payload_;
  Vector lo_, hi_;
  mutable Vector qdot_;
  double pmin_ = 0.0, pmax_ = 0.0;
  const SinusoidTrajectory* trajectory_ = nullptr;
  double v_max_ = 1.0;
};

struct StateValue {
  double x, h, outside;
};

// ||n_tilde|| on the psi rows and ||x|| at q, q' = rho v_max w.
class NTilde {
 public:
  NTilde(Evaluator& eval, const BoundsOptions& options, bool through_inverse = false)
      : eval_(eval),
        options_(options),
        through_inverse_(through_inverse),
        n_(eval.dof()),
        qdot_(n_),
        friction_(n_),
        value_(n_) {}

  StateValue at(const Vector& q, const Vector& w, double p, double rho) {
    const double r = rho * options_.v_max;
    qdot_ = r * w;
    eval_.gravities(q, p);
    value_ = eval_.ghat - eval_.g;
    if (r > 0.0) {
      eval_.coriolis(q, qdot_, p);
      eval_.friction_error(qdot_, friction_);
      value_ += eval_.chat - eval_.c + friction_;
    }
    if (through_inverse_) {
      eval_.masses(q, p);
      value_ = eval_.M.llt().solve(value_);  // w_Psi = M^-1 n_tilde itself
    }
    StateValue s;
    s.h = norm_of_rows(value_, eval_.rows());
    s.outside = norm_of_rows(value_, eval_.outside());
    double x2 = 0.0;
    for (int j : eval_.velocities()) x2 += qdot_(j) * qdot_(j);
    if (options_.structure == Structure::kGeneral) x2 += q.squaredNorm();
    s.x = std::sqrt(x2);
    return s;
  }

 private:
  Evaluator& eval_;
  const BoundsOptions& options_;
  bool through_inverse_;
  int n_;
  Vector qdot_, friction_, value_;
};

inline BoundWitness witness_config(const Decoder& decoder, int n, const std::vector<double>& u, double value) {
  BoundWitness w;
  w.value = value;
  w.q.resize(n);
  decoder.config(u.data(), w.q, w.payload);
  w.qdot = Vector::Zero(n);
  return w;
}

inline BoundWitness witness_state(const Decoder& decoder, int n, const double* u, double speed, double value) {
  BoundWitness w;
  w.value = value;
  w.q.resize(n);
  Vector dir(n);
  if (!decoder.state(u, w.q, dir, w.payload)) dir.setZero();
  w.qdot = speed * dir;
  return w;
}

}  // namespace dyra::bounds_detail
