#pragma once
// The inner loop of approximate inverse dynamics (paper (3)): tau = M_hat(q) u + n_hat(q, q'), with
// the controller's estimate of the robot: a second model or a payload estimate (AID), or one of
// Table C1's loops. n_hat includes the estimate's friction where the loop compensates it (PFL, AID).
//
//   PFL  M_hat = M, n_hat = n (the true robot, friction included)
//   AID  M_hat, n_hat of the estimate model (second model, or the robot with the nominal payload)
//   SID  M_hat = diag, n_hat = g          DS   M_hat = diag, n_hat = 0
//   GC   M_hat = I,    n_hat = g          NID  M_hat = I,    n_hat = 0

#include <optional>

#include "dyra/robot/bounds.hpp"
#include "dyra/robot/robot.hpp"

namespace dyra {

class InverseDynamicsLaw {
 public:
  // `truth` is the robot the controller runs on (used by PFL, and for g by SID and GC);
  // `unloaded` is the same robot without any payload (a payload estimate adds its nominal payload
  // to it). `diagonal` is M_hat for SID and DS (estimate.diagonal when given, else
  // workspace_mean_diagonal). `coulomb_smoothing` is the friction law's (smooth_friction_torque).
  // Throws std::invalid_argument for an estimate that does not fit the robot.
  InverseDynamicsLaw(const RobotDescription& truth, const RobotDescription& unloaded, const Estimate& estimate,
                     const Vector& diagonal, double coulomb_smoothing);

  InnerLoop loop() const { return loop_; }
  int dof() const { return dof_; }
  const Vector& diagonal() const { return diagonal_; }

  // Per-thread scratch (KDL solvers of the models the law evaluates).
  struct Workspace {
    std::optional<RobotWorkspace> model, gravity;
    Vector scratch;
  };
  Workspace make_workspace() const;

  // tau = M_hat(q) u + n_hat(q, q').
  void torque(Workspace& workspace, ConstVectorRef q, ConstVectorRef qdot, ConstVectorRef u, VectorRef tau) const;

 private:
  InnerLoop loop_;
  int dof_;
  Vector diagonal_;
  double smoothing_;
  std::optional<RobotModel> model_;    // PFL, AID: inverse dynamics and friction of this model
  std::optional<RobotModel> gravity_;  // SID, GC: g of the true robot
};

}  // namespace dyra
