#pragma once
// The true robot under its inner loop, simulated by MuJoCo (internal; robot_simulation.hpp chooses
// it): the actuation is the inner loop's torque, as in RobotPlant, held over each control period and
// applied as qfrc_applied while MuJoCo's RK4 integrator steps the rigid-body dynamics (the truth
// written by robot_mjcf: armature, viscous friction as damping, the symmetric part of the Coulomb
// torque as MuJoCo's frictionloss; an asymmetric remainder is applied with dyra's smooth law at each
// step). Contacts and joint-limit constraints are off: leaving the range is the verdict's business.

#include "dyra/core/simulation.hpp"
#include "dyra/robot/inner_loop.hpp"
#include "dyra/robot/robot.hpp"
#include "robot/mujoco_model.hpp"

namespace dyra {

class MujocoPlant final : public SimulatedPlant {
 public:
  // `law` is referenced and must outlive the plant. `timestep` is MuJoCo's step (s).
  MujocoPlant(const RobotDescription& truth, const InverseDynamicsLaw& law, double coulomb_smoothing, double timestep);

  int dof() const override { return n_; }
  void actuate(ConstVectorRef x, ConstVectorRef u, VectorRef held) override;
  // x' from MuJoCo's forward dynamics at x with `held` applied (not used for stepping).
  void derivative(ConstVectorRef x, ConstVectorRef held, VectorRef xdot) override;
  const Vector& lower_limits() const override { return lower_; }
  const Vector& upper_limits() const override { return upper_; }
  bool integrates_itself() const override { return true; }
  IntegrationStatus advance(double t0, double t1, VectorRef x, ConstVectorRef held,
                            IntegratorStatistics& statistics) override;

 private:
  void apply(ConstVectorRef held);

  int n_;
  const InverseDynamicsLaw& law_;
  InverseDynamicsLaw::Workspace law_ws_;
  double smoothing_, timestep_;
  mujoco::ModelPtr model_;
  mujoco::DataPtr data_;
  Vector coulomb_offset_, lower_, upper_;
};

}  // namespace dyra
