#pragma once
// The [scenario] table that study and design configs share (not installed): the robot, estimate and
// task of the closed-loop runs, and the simulation options.

#include <numbers>
#include <optional>
#include <set>
#include <string>

#include "dyra/core/simulation.hpp"
#include "dyra/io/input_error.hpp"
#include "dyra/io/toml_reader.hpp"

namespace dyra::detail {

struct ScenarioTable {
  std::string model, estimate, trajectory;
  std::optional<Vector> q0, qdot0;
  std::optional<double> duration;
  double coulomb_smoothing = 1e-3;
  SimulationOptions simulation;
};

inline void add_scenario_keys(std::set<std::string>& keys) {
  for (const char* key : {"model", "estimate", "trajectory", "q0", "q0_deg", "qdot0", "qdot0_deg", "duration", "ts",
                          "continuous_controller", "speed_limit", "joint_limits", "coulomb_smoothing", "rtol", "atol"})
    keys.insert(std::string("scenario.") + key);
}

inline ScenarioTable read_scenario_table(const TomlReader& r) {
  ScenarioTable t;
  t.model = r.string("scenario.model");
  t.estimate = r.string("scenario.estimate");
  t.trajectory = r.string("scenario.trajectory");
  if (r.has("scenario.q0") && r.has("scenario.q0_deg")) r.fail("scenario.q0_deg", "only one of q0 and q0_deg");
  if (r.has("scenario.q0")) t.q0 = r.numbers("scenario.q0");
  if (r.has("scenario.q0_deg")) t.q0 = r.numbers("scenario.q0_deg") * (std::numbers::pi / 180.0);
  if (r.has("scenario.qdot0") && r.has("scenario.qdot0_deg"))
    r.fail("scenario.qdot0_deg", "only one of qdot0 and qdot0_deg");
  if (r.has("scenario.qdot0")) t.qdot0 = r.numbers("scenario.qdot0");
  if (r.has("scenario.qdot0_deg")) t.qdot0 = r.numbers("scenario.qdot0_deg") * (std::numbers::pi / 180.0);
  if (r.has("scenario.duration")) t.duration = r.number("scenario.duration");
  SimulationOptions& s = t.simulation;
  s.ts = r.number("scenario.ts", 0.005);
  s.continuous_controller = r.boolean("scenario.continuous_controller", false);
  s.speed_limit = r.number("scenario.speed_limit", 50.0);
  s.check_joint_limits = r.boolean("scenario.joint_limits", true);
  s.integrator.relative_tolerance = r.number("scenario.rtol", 1e-6);
  s.integrator.absolute_tolerance = r.number("scenario.atol", 1e-8);
  t.coulomb_smoothing = r.number("scenario.coulomb_smoothing", 1e-3);
  return t;
}

// gamma = a number > 0 ("given"), "upper" (dyra certify on the config; the default) or "hat"
// (Algorithm 1 on the config).
inline void read_gamma(const TomlReader& r, const std::string& key, double* gamma, std::string* source) {
  *source = "upper";
  if (!r.has(key)) return;
  if (r.is_string(key)) {
    *source = r.string(key);
    if (*source != "upper" && *source != "hat") r.fail(key, "a number > 0, \"upper\" (certify) or \"hat\"");
    return;
  }
  try {
    *gamma = r.number(key);
  } catch (const ConfigError&) {  // nan, inf, a boolean: the message quotes the value
    r.fail(key, "a finite number > 0, \"upper\" (certify) or \"hat\"");
  }
  *source = "given";
  if (!(*gamma > 0.0)) r.fail(key, "a number > 0, \"upper\" or \"hat\"");
}

}  // namespace dyra::detail
