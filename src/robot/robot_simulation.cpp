#include "dyra/robot/robot_simulation.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "dyra/robot/inner_loop.hpp"
#include "dyra/robot/robot_plant.hpp"
#include "robot/mujoco_plant.hpp"

namespace dyra {

bool RobotScenario::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  const int n = unloaded.dof();
  if (!unloaded.IsValid(error)) return false;
  if (!std::isfinite(payload) || payload < 0.0)
    return fail(fmt::format("payload {} kg: expected a mass >= 0", payload));
  if (!payload_offset.allFinite()) return fail("payload offset is not finite");
  if (!estimate.IsValid(n, error)) return false;
  if (estimate.payload && (payload < estimate.payload->min || payload > estimate.payload->max))
    return fail(fmt::format("payload {} kg is outside the estimate's range [{}, {}] kg", payload, estimate.payload->min,
                            estimate.payload->max));
  if (!reference.IsValid(n, error)) return false;
  if (x0.size() != 2 * n || !x0.allFinite())
    return fail(fmt::format("initial state has {} entries; expected {} finite numbers (q0, q'0)", x0.size(), 2 * n));
  if (!(std::isfinite(coulomb_smoothing) && coulomb_smoothing >= 0.0))
    return fail(fmt::format("coulomb smoothing {}: expected >= 0", coulomb_smoothing));
  return true;
}

RobotDescription RobotScenario::truth() const { return with_payload(unloaded, payload, payload_offset); }

Vector resolve_diagonal(const RobotDescription& truth, const Estimate& estimate) {
  if (estimate.loop != InnerLoop::kSID && estimate.loop != InnerLoop::kDS) return Vector();
  if (estimate.diagonal.size() > 0) return estimate.diagonal;
  return workspace_mean_diagonal(truth, estimate, BoundsOptions{});
}

std::string mujoco_version() { return mujoco::version(); }

namespace {
// f(plant) with the scenario's true robot under its inner loop (dyra's engine).
template <class F>
SimulationSummary with_robot_plant(const RobotScenario& scenario, F&& f) {
  std::string error;
  if (!scenario.IsValid(&error)) throw std::invalid_argument("scenario: " + error);
  const RobotModel truth(scenario.truth());
  const InverseDynamicsLaw law(truth.description(), scenario.unloaded, scenario.estimate, scenario.diagonal,
                               scenario.coulomb_smoothing);
  RobotPlant plant(truth, law, scenario.coulomb_smoothing);
  return f(plant);
}
}  // namespace

SimulationSummary simulate_robot_sampled_q(const RobotScenario& scenario, const StateSpace& central,
                                           SampledParameter& q, const SimulationOptions& options,
                                           SimulationWorkspace& workspace) {
  return with_robot_plant(scenario, [&](RobotPlant& plant) {
    return simulate_sampled_q(plant, central, q, scenario.reference, scenario.x0, options, workspace);
  });
}

SimulationSummary simulate_robot_continuous_q(const RobotScenario& scenario, const StateSpace& central,
                                              ContinuousParameter& q, const SimulationOptions& options,
                                              SimulationWorkspace& workspace, ParameterEnergies* energies) {
  return with_robot_plant(scenario, [&](RobotPlant& plant) {
    return simulate_continuous_q(plant, central, q, scenario.reference, scenario.x0, options, workspace, energies);
  });
}

SimulationSummary simulate_robot(const RobotScenario& scenario, const StateSpace& controller,
                                 const SimulationOptions& options, SimulationWorkspace& workspace,
                                 const EngineOptions& engine) {
  std::string error;
  if (!scenario.IsValid(&error)) throw std::invalid_argument("scenario: " + error);
  const RobotModel truth(scenario.truth());
  const InverseDynamicsLaw law(truth.description(), scenario.unloaded, scenario.estimate, scenario.diagonal,
                               scenario.coulomb_smoothing);
  if (engine.engine == RobotEngine::kMujoco) {
    MujocoPlant plant(truth.description(), law, scenario.coulomb_smoothing, engine.mujoco_timestep);
    return simulate(plant, controller, scenario.reference, scenario.x0, options, workspace);
  }
  RobotPlant plant(truth, law, scenario.coulomb_smoothing);
  return simulate(plant, controller, scenario.reference, scenario.x0, options, workspace);
}

}  // namespace dyra
