#pragma once
// The true robot under its inner loop, as a plant for simulation.hpp: the actuation is the inner
// loop's torque tau = M_hat(q) u + n_hat(q, q') (held over a control period in discrete mode), and
// q'' = M(q)^-1 (tau - C(q, q') q' - g(q) - f(q')) comes from KDL's forward dynamics.

#include "dyra/core/simulation.hpp"
#include "dyra/robot/inner_loop.hpp"
#include "dyra/robot/robot.hpp"

namespace dyra {

class RobotPlant final : public SimulatedPlant {
 public:
  // Both are referenced, not copied: they must outlive the plant. `coulomb_smoothing` is the true
  // robot's friction law (smooth_friction_torque); the law carries its own.
  RobotPlant(const RobotModel& truth, const InverseDynamicsLaw& law, double coulomb_smoothing);

  int dof() const override { return truth_.dof(); }
  void actuate(ConstVectorRef x, ConstVectorRef u, VectorRef held) override;
  void derivative(ConstVectorRef x, ConstVectorRef held, VectorRef xdot) override;
  const Vector& lower_limits() const override { return lower_; }
  const Vector& upper_limits() const override { return upper_; }

 private:
  const RobotModel& truth_;
  const InverseDynamicsLaw& law_;
  double smoothing_;
  RobotWorkspace truth_ws_;
  InverseDynamicsLaw::Workspace law_ws_;
  Vector lower_, upper_, friction_, net_;
};

}  // namespace dyra
