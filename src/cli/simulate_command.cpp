// dyra simulate: the true robot under its inner loop and the outer loop K(Q) (K0 when no Q is given),
// tracking a task trajectory: a tidy CSV time series, the error norms and a stability verdict.

#include <fmt/format.h>

#include <chrono>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include "common.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/io/plot.hpp"
#include "dyra/io/simulation_setup.hpp"
#include "dyra/robot/robot_simulation.hpp"

namespace dyra::cli {

namespace {

Vector parse_list(const std::string& option, const std::string& text, int size, const char* unit) {
  std::vector<double> values;
  for (const std::string& part : split_text(text, ',')) {
    double v = 0.0;
    if (!parse_number(part, &v) || !std::isfinite(v))
      throw ConfigError(fmt::format("{} '{}': '{}' is not a finite number", option, text, part));
    values.push_back(v);
  }
  if (static_cast<int>(values.size()) != size)
    throw ConfigError(
        fmt::format("{} '{}': {} values; expected {} (one per joint, {})", option, text, values.size(), size, unit));
  return Eigen::Map<const Vector>(values.data(), size);
}

}  // namespace

int run_simulate(const CommonOptions& common, const SimulateCliOptions& cli) {
  const Config config = load(common, nullptr);
  const DualYoulaModel model = config.make_model();
  SimulationRequest request;
  request.scenario.model = cli.model;
  request.scenario.chain = cli.chain.chain();
  request.scenario.estimate = cli.estimate;
  request.scenario.trajectory = cli.trajectory;
  request.scenario.payload = cli.payload;
  constexpr double kRadPerDegree = std::numbers::pi / 180.0;
  if (!cli.q0.empty()) request.scenario.q0 = parse_list("--q0", cli.q0, config.plant.dof, "rad");
  if (!cli.q0_deg.empty())
    request.scenario.q0 = parse_list("--q0-deg", cli.q0_deg, config.plant.dof, "degrees") * kRadPerDegree;
  if (!cli.qdot0.empty()) request.scenario.qdot0 = parse_list("--qdot0", cli.qdot0, config.plant.dof, "rad/s");
  if (!cli.qdot0_deg.empty())
    request.scenario.qdot0 = parse_list("--qdot0-deg", cli.qdot0_deg, config.plant.dof, "degrees/s") * kRadPerDegree;
  request.scenario.coulomb_smoothing = cli.coulomb_smoothing;
  request.q_file = cli.q;
  request.options.ts = cli.ts;
  request.options.continuous_controller = cli.continuous;
  request.options.speed_limit = cli.speed_limit;
  request.options.check_joint_limits = !cli.no_joint_limits;
  request.options.integrator.relative_tolerance = cli.rtol;
  request.options.integrator.absolute_tolerance = cli.atol;
  request.duration = cli.duration;
  const std::vector<std::string> inputs = simulation_inputs(common.config, request);
  const std::vector<OutputPath> outputs = {{"--out", cli.out}, {"--plot", cli.plot}};
  check_output_paths(outputs, cli.force, inputs);
  const PreparedSimulation run = prepare_simulation(config, model, request);
  check_outputs_not_read(outputs);
  const RobotFile& robot = run.loaded.robot;
  const RobotScenario& scenario = run.loaded.scenario;
  const SimulationOptions& options = run.options;

  SimulationWorkspace workspace;
  const auto start = std::chrono::steady_clock::now();
  const SimulationSummary s = simulate_robot(scenario, run.controller.controller, options, workspace);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  if (!cli.out.empty()) write_file_atomically(cli.out, simulation_csv(config, request, run, s, utc_timestamp()));
  if (!cli.plot.empty()) {
    SimulationPlot plot;
    plot.title = fmt::format("{} — {} — {}", robot.robot.name, scenario.estimate.spec,
                             cli.q.empty() ? std::string("K0 (Q = 0)") : "K(Q), Q from " + cli.q);
    plot.series = s.series;
    plot.dof = robot.robot.dof();
    plot_simulation(plot, cli.plot);
  }
  if (common.json) {
    // The config's radii are not used here (the estimate is): they are not reported, so they cannot
    // be read as the estimate's.
    json j = to_json(config.provenance(/*with_radii=*/false));
    add_reported_fields(j, simulation_report(request, run, s));
    add_reported_fields(j, s);
    j["seconds"] = seconds;
    j["out"] = cli.out;
    j["model_warnings"] = json::array();
    for (const ModelWarning& w : robot.warnings) j["model_warnings"].push_back(w.message);
    std::cout << j.dump() << "\n";
    return 0;
  }
  fmt::print("dyra simulate  {} on {}  ({})\n", label(config), robot.robot.name, scenario.estimate.spec);
  for (const ModelWarning& w : robot.warnings) fmt::print("  warning       {}\n", w.message);
  fmt::print("  controller    {} ({}), ||Q||_inf = {:.6g}, ts = {} s\n",
             cli.q.empty() ? std::string("K0") : "K(Q), Q from " + cli.q,
             options.continuous_controller ? "continuous" : "discrete, ZOH torque", run.controller.q_norm, options.ts);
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
