#pragma once
// A robot closed-loop scenario (true robot and payload, the controller's estimate, the task) and its
// simulation under an outer-loop controller: one library call for `dyra simulate` and the studies.

#include <Eigen/Core>
#include <string>
#include <string_view>

#include "dyra/core/simulation.hpp"
#include "dyra/robot/bounds.hpp"
#include "dyra/robot/robot.hpp"

namespace dyra {

struct RobotScenario {
  RobotDescription unloaded;                                 // the robot without payload
  Eigen::Vector3d payload_offset = Eigen::Vector3d::Zero();  // in the last link frame
  double payload = 0.0;                                      // the true payload mass (kg)
  Estimate estimate;
  Vector diagonal;  // M_hat of SID and DS (see resolve_diagonal)
  SinusoidTrajectory reference;
  Vector x0;                        // (q0, q'0)
  double coulomb_smoothing = 1e-3;  // rad/s (see smooth_friction_torque), both robot and inner loop

  // Names the first problem: joint counts, a negative payload, a payload outside a payload estimate's
  // range, x0 of the wrong size or non-finite.
  bool IsValid(std::string* error) const;
  RobotDescription truth() const;  // unloaded with the true payload
};

// M_hat's diagonal for SID and DS: the estimate's own, else the workspace mean of diag M(q) as
// dyra bounds computes it (default BoundsOptions). Empty for the other loops.
Vector resolve_diagonal(const RobotDescription& truth, const Estimate& estimate);

// What integrates the true robot. kDyra: KDL's dynamics with dyra's Bogacki-Shampine integrator
// (simulation.hpp). kMujoco: MuJoCo's (libmujoco 2.2.2) dynamics and RK4 integrator, on the truth
// written as MJCF (robot_mjcf.hpp), at most `mujoco_timestep` per step; MuJoCo's friction law
// (frictionloss) for the symmetric Coulomb part; a discrete controller only.
enum class RobotEngine { kDyra, kMujoco };
const char* to_string(RobotEngine engine);
bool from_string(std::string_view text, RobotEngine* engine);
std::string name_list(RobotEngine);
struct EngineOptions {
  RobotEngine engine = RobotEngine::kDyra;
  double mujoco_timestep = 2.5e-4;  // s
};
// The closed loop with J in continuous time and `q` at the sampling instants (simulate_sampled_q;
// dyra's engine).
SimulationSummary simulate_robot_sampled_q(const RobotScenario& scenario, const StateSpace& central,
                                           SampledParameter& q, const SimulationOptions& options,
                                           SimulationWorkspace& workspace);

// The closed loop with J and `q` both in continuous time (simulate_continuous_q; dyra's engine).
SimulationSummary simulate_robot_continuous_q(const RobotScenario& scenario, const StateSpace& central,
                                              ContinuousParameter& q, const SimulationOptions& options,
                                              SimulationWorkspace& workspace, ParameterEnergies* energies = nullptr);

// The MuJoCo library's version ("2.2.2"), for outputs that used it.
std::string mujoco_version();

// The closed loop of `scenario` under `controller` (K(Q) or K0; continuous or discrete per options).
SimulationSummary simulate_robot(const RobotScenario& scenario, const StateSpace& controller,
                                 const SimulationOptions& options, SimulationWorkspace& workspace,
                                 const EngineOptions& engine = {});

}  // namespace dyra
