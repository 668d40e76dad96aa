// dyra simulate: the true robot under its inner loop and the outer loop K(Q) (K0 when no Q is given),
// tracking a task trajectory: a tidy CSV time series, the error norms and a stability verdict.

#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <sstream>

#include "common.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/estimate_spec.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/io/plot.hpp"
#include "dyra/io/q_file.hpp"
#include "dyra/io/robot_file.hpp"
#include "dyra/io/scenario_file.hpp"
#include "dyra/robot_simulation.hpp"
#include "dyra/version.hpp"
#include "dyra/youla_controller.hpp"

namespace dyra::cli {

namespace {

Vector parse_list(const std::string& option, const std::string& text, int size) {
  std::vector<double> values;
  for (const std::string& part : split_text(text, ',')) {
    double v = 0.0;
    if (!parse_number(part, &v) || !std::isfinite(v))
      throw ConfigError(fmt::format("{} '{}': '{}' is not a finite number", option, text, part));
    values.push_back(v);
  }
  if (static_cast<int>(values.size()) != size)
    throw ConfigError(
        fmt::format("{} '{}': {} values; expected {} (one per joint, rad)", option, text, values.size(), size));
  return Eigen::Map<const Vector>(values.data(), size);
}

std::string series_csv(const SimulationSummary& s, int n, const std::string& header) {
  std::string csv = header;
  csv += "t,joint,q,qdot,q_d,error,tau\n";
  for (Index i = 0; i < s.series.rows(); ++i) {
    const auto row = s.series.row(i);
    for (int j = 0; j < n; ++j)
      csv += fmt::format("{},{},{},{},{},{},{}\n", format_number(row(0)), j + 1, format_number(row(1 + j)),
                         format_number(row(1 + n + j)), format_number(row(1 + 2 * n + j)),
                         format_number(row(1 + 3 * n + j)), format_number(row(1 + 4 * n + j)));
  }
  return csv;
}

}  // namespace

int run_simulate(const CommonOptions& common, const SimulateCliOptions& cli) {
  const Config config = load(common, nullptr);
  config.require_manipulator("dyra simulate (the robot closes the loop)");
  const DualYoulaModel model = config.make_model();
  std::vector<std::string> inputs = {common.config, cli.model, cli.trajectory, cli.q};
  if (cli.estimate.rfind("AID:", 0) == 0) inputs.push_back(cli.estimate.substr(4));
  check_output_path("--out", cli.out, cli.force, inputs);
  check_output_path("--plot", cli.plot, cli.force, inputs);

  SimulationOptions options;
  options.ts = cli.ts;
  options.continuous_controller = cli.continuous;
  options.speed_limit = cli.speed_limit;
  options.check_joint_limits = !cli.no_joint_limits;
  options.integrator.relative_tolerance = cli.rtol;
  options.integrator.absolute_tolerance = cli.atol;

  ScenarioSpec spec;
  spec.model = cli.model;
  spec.chain = cli.chain.chain();
  spec.estimate = cli.estimate;
  spec.trajectory = cli.trajectory;
  spec.payload = cli.payload;
  if (!cli.q0.empty()) spec.q0 = parse_list("--q0", cli.q0, config.plant.dof);
  spec.coulomb_smoothing = cli.coulomb_smoothing;
  const LoadedScenario loaded = load_scenario(config, spec);
  const RobotFile& robot = loaded.robot;
  const RobotScenario& scenario = loaded.scenario;
  const std::string& trajectory_hash = loaded.trajectory_hash;
  const int n = robot.robot.dof();
  options.duration = cli.duration.value_or(scenario.reference.duration);
  std::string error;
  if (!options.IsValid(&error)) throw ConfigError(error);
  const LoadedController k = load_controller(config, model, cli.q, options);
  const StateSpace& controller = k.controller;
  const std::string& q_hash = k.q_hash;
  const double q_norm = k.q_norm;

  SimulationWorkspace workspace;
  const auto start = std::chrono::steady_clock::now();
  const SimulationSummary s = simulate_robot(scenario, controller, options, workspace);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  std::string header = fmt::format("# dyra {} simulate, written {}\n", version(), utc_timestamp());
  header +=
      fmt::format("# config {} (hash {}), model {} (fnv1a {}), estimate '{}', trajectory {} (fnv1a {})\n", config.path,
                  config.hash, cli.model, robot.hash, scenario.estimate.spec, cli.trajectory, trajectory_hash);
  header +=
      fmt::format("# Q {} (fnv1a {}), ||Q||_inf {}, payload {} kg, ts {} s, T {} s, {} controller, rtol {}, atol {}\n",
                  cli.q.empty() ? "none (K0)" : cli.q, q_hash, format_number(q_norm), format_number(scenario.payload),
                  format_number(options.ts), format_number(options.duration),
                  options.continuous_controller ? "continuous" : "discrete (ZOH)", format_number(cli.rtol),
                  format_number(cli.atol));
  header += fmt::format("# verdict {}{}, error_l2 {}, error_peak {}\n", to_string(s.verdict),
                        s.reason.empty() ? "" : " (" + s.reason + ")", format_number(s.error_l2),
                        format_number(s.error_peak));
  header += "# t in s; q, q_d, error = q_d - q in rad (m); qdot in rad/s; tau: the inner loop's torque (N m)\n";
  if (!cli.out.empty()) write_file_atomically(cli.out, series_csv(s, n, header));
  if (!cli.plot.empty()) {
    SimulationPlot plot;
    plot.title = fmt::format("{} — {} — {}", robot.robot.name, scenario.estimate.spec,
                             cli.q.empty() ? std::string("K0 (Q = 0)") : "K(Q), Q from " + cli.q);
    plot.series = s.series;
    plot.dof = n;
    plot_simulation(plot, cli.plot);
  }
  if (common.json) {
    json j = provenance_json(config);
    j["model"] = cli.model;
    j["model_hash"] = robot.hash;
    j["estimate"] = scenario.estimate.spec;
    j["trajectory"] = cli.trajectory;
    j["trajectory_hash"] = trajectory_hash;
    j["q_file"] = cli.q;
    j["q_hash"] = q_hash;
    j["q_norm"] = json_number(q_norm);
    j["payload"] = scenario.payload;
    j["ts"] = options.ts;
    j["duration"] = options.duration;
    j["controller_mode"] = options.continuous_controller ? "continuous" : "discrete";
    add_reported_fields(j, s);
    j["stable"] = s.stable();
    j["seconds"] = seconds;
    j["out"] = cli.out;
    j["version"] = version();
    std::cout << j.dump() << "\n";
    return 0;
  }
  fmt::print("dyra simulate  {} on {}  ({})\n", label(config), robot.robot.name, scenario.estimate.spec);
  fmt::print("  controller    {} ({}), ||Q||_inf = {:.6g}, ts = {} s\n",
             cli.q.empty() ? std::string("K0") : "K(Q), Q from " + cli.q,
             options.continuous_controller ? "continuous" : "discrete, ZOH torque", q_norm, options.ts);
  fmt::print("  payload       {} kg; T = {} s\n", scenario.payload, options.duration);
  fmt::print("  verdict       {}{}\n", to_string(s.verdict), s.reason.empty() ? "" : ": " + s.reason);
  fmt::print("  error         ||e||_L2 = {:.6g} rad s^0.5 over [0, {:.4g}] s, peak |e_i| = {:.6g} rad\n", s.error_l2,
             s.end_time, s.error_peak);
  fmt::print("  max ||q'||    {:.6g} rad/s; max |tau_i| = {:.6g}\n", s.max_speed, s.max_torque);
  fmt::print("  integrator    {} steps ({} rejected), {} evaluations, {:.3f} s\n", s.integrator.steps,
             s.integrator.rejected, s.integrator.evaluations, seconds);
  if (!cli.out.empty()) fmt::print("  wrote         {}\n", cli.out);
  return 0;
}

}  // namespace dyra::cli
