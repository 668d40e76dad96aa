#include "dyra/io/scenario_file.hpp"

#include <fmt/format.h>

#include "dyra/core/youla_controller.hpp"
#include "dyra/io/estimate_spec.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/io/q_file.hpp"

namespace dyra {

LoadedScenario load_scenario(const Config& config, const ScenarioSpec& spec) {
  config.require_manipulator("a robot simulation");
  LoadedScenario out;
  out.robot = load_robot_file(spec.model, spec.chain);
  const RobotFile& robot = out.robot;
  const int n = robot.robot.dof();
  if (config.plant.dof != n)
    throw ConfigError(fmt::format("{}: model.dof = {}, but the robot {} has {} joints", config.path, config.plant.dof,
                                  spec.model, n));
  RobotScenario& scenario = out.scenario;
  scenario.unloaded = robot.robot;
  scenario.estimate = parse_estimate(spec.estimate, robot);
  scenario.reference = load_trajectory_toml(spec.trajectory, n);
  out.trajectory_hash = fnv1a_hex(read_input_file(spec.trajectory, "trajectory file"));
  scenario.coulomb_smoothing = spec.coulomb_smoothing;
  if (scenario.estimate.payload) {
    scenario.payload_offset = scenario.estimate.payload->offset;
    scenario.payload = spec.payload.value_or(scenario.estimate.payload->nominal);
  } else {
    if (spec.payload && !robot.has_payload)
      throw ConfigError(fmt::format("payload {}: the model {} has no [payload] block to say where the payload sits",
                                    *spec.payload, spec.model));
    scenario.payload_offset = robot.payload_offset;
    scenario.payload = spec.payload.value_or(robot.has_payload ? robot.payload_mass : 0.0);
  }
  scenario.x0 = Vector::Zero(2 * n);
  if (spec.q0 && spec.q0->size() != n)
    throw ConfigError(fmt::format("q0: {} values; expected {} (one per joint, rad)", spec.q0->size(), n));
  if (spec.qdot0 && spec.qdot0->size() != n)
    throw ConfigError(fmt::format("qdot0: {} values; expected {} (one per joint, rad/s)", spec.qdot0->size(), n));
  scenario.x0.head(n) = spec.q0 ? *spec.q0 : scenario.reference.q0;
  if (spec.qdot0) scenario.x0.tail(n) = *spec.qdot0;
  std::string error;
  if (!scenario.IsValid(&error)) throw ConfigError(error);
  scenario.diagonal = resolve_diagonal(scenario.truth(), scenario.estimate);
  return out;
}

LoadedController load_controller(const Config& config, const DualYoulaModel& model, const std::string& q_path,
                                 const SimulationOptions& options) {
  LoadedController out;
  YoulaParameter q = zero_parameter(model);
  if (!q_path.empty()) {
    const std::string text = read_text_file(q_path, "Q file");
    if (is_network_file_text(text, q_path)) {
      out.network = parse_network_file(text, q_path, model);
      out.q_hash = out.network->hash;
      out.q_norm = out.network->recorded_bound;
      out.controller = central_system(model);
      out.q = std::move(q);
      return out;
    }
    const QFile qf = parse_q_file(text, q_path, model);
    q = qf.q;
    out.q_hash = qf.hash;
  }
  try {
    out.controller = implemented_controller(model, q, options.continuous_controller, options.ts);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(fmt::format("{}: {}", q_path.empty() ? config.path : q_path, e.what()));
  }
  out.q_norm = parameter_norm(q);
  out.q = std::move(q);
  return out;
}

}  // namespace dyra
