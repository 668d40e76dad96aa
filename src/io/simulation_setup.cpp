#include "dyra/io/simulation_setup.hpp"

#include <fmt/format.h>

#include "dyra/core/version.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/input_error.hpp"
#include "dyra/robot/bounds.hpp"

namespace dyra {

namespace {

// Where SID's and DS's M_hat diagonal comes from, for the report (empty for other loops).
std::string diagonal_source(const Estimate& e) {
  if (e.loop != InnerLoop::kSID && e.loop != InnerLoop::kDS) return {};
  if (e.diagonal.size() > 0) return "given by the estimate (diag=)";
  return fmt::format("the mean of diag M(q) over {} Sobol points of the joint ranges (no diag= given)",
                     BoundsOptions{}.sobol_points);
}

// What the error norms are computed on (the report's error_grid and the CSV header).
std::string error_grid_text(double ts) {
  return fmt::format("the {} s sampling grid (trapezoidal rule; the peak over its instants)", format_number(ts));
}

}  // namespace

std::vector<std::string> simulation_inputs(const std::string& config_path, const SimulationRequest& request) {
  std::vector<std::string> inputs = {config_path, request.scenario.model, request.scenario.trajectory, request.q_file};
  if (request.scenario.estimate.rfind("AID:", 0) == 0) inputs.push_back(request.scenario.estimate.substr(4));
  return inputs;
}

PreparedSimulation prepare_simulation(const Config& config, const DualYoulaModel& model,
                                      const SimulationRequest& request) {
  config.require_manipulator("a robot simulation (the robot closes the loop)");
  PreparedSimulation run;
  run.loaded = load_scenario(config, request.scenario);
  run.options = request.options;
  run.options.duration = request.duration.value_or(run.loaded.scenario.reference.duration);
  std::string error;
  if (!run.options.IsValid(&error)) throw ConfigError(error);
  run.controller = load_controller(config, model, request.q_file, run.options);
  return run;
}

std::string simulation_csv(const Config& config, const SimulationRequest& request, const PreparedSimulation& run,
                           const SimulationSummary& s, const std::string& timestamp) {
  const SimulationOptions& o = run.options;
  const IntegratorOptions& integrator = o.integrator;
  std::string csv = fmt::format("# dyra {} simulate, written {}\n", version(), timestamp);
  csv += fmt::format("# config {} (hash {}), model {} (fnv1a {}), estimate '{}', trajectory {} (fnv1a {})\n",
                     config.path, config.hash, request.scenario.model, run.loaded.robot.hash,
                     run.loaded.scenario.estimate.spec, request.scenario.trajectory, run.loaded.trajectory_hash);
  csv +=
      fmt::format("# Q {} (fnv1a {}), ||Q||_inf {}, payload {} kg, ts {} s, T {} s, {} controller, rtol {}, atol {}\n",
                  request.q_file.empty() ? "none (K0)" : request.q_file, run.controller.q_hash,
                  format_number(run.controller.q_norm), format_number(run.loaded.scenario.payload), format_number(o.ts),
                  format_number(o.duration), o.continuous_controller ? "continuous" : "discrete (ZOH)",
                  format_number(integrator.relative_tolerance), format_number(integrator.absolute_tolerance));
  {
    const Vector& x0 = run.loaded.scenario.x0;
    const Index n = x0.size() / 2;
    std::string q0, qdot0;
    for (Index i = 0; i < n; ++i) {
      q0 += (i ? "," : "") + format_number(x0(i));
      qdot0 += (i ? "," : "") + format_number(x0(n + i));
    }
    csv += fmt::format("# initial state: q0 = [{}] rad, qdot0 = [{}] rad/s\n", q0, qdot0);
  }
  csv += fmt::format("# error_l2 and error_peak on {}\n", error_grid_text(o.ts));
  if (const Vector& d = run.loaded.scenario.diagonal; d.size() > 0) {
    std::string values;
    for (Index i = 0; i < d.size(); ++i) values += (i ? "," : "") + format_number(d(i));
    csv += fmt::format("# inner loop: M_hat = diag({}), {}\n", values, diagonal_source(run.loaded.scenario.estimate));
  }
  csv += fmt::format("# verdict {}{}, error_l2 {}, error_peak {}\n", to_string(s.verdict),
                     s.reason.empty() ? "" : " (" + s.reason + ")", format_number(s.error_l2),
                     format_number(s.error_peak));
  csv += "# t in s; q, q_d, error = q_d - q in rad (m); qdot in rad/s; tau: the inner loop's torque (N m)\n";
  csv += "t,joint,q,qdot,q_d,error,tau\n";
  const int n = run.loaded.robot.robot.dof();
  for (Index i = 0; i < s.series.rows(); ++i) {
    const auto row = s.series.row(i);
    for (int j = 0; j < n; ++j)
      csv += fmt::format("{},{},{},{},{},{},{}\n", format_number(row(0)), j + 1, format_number(row(1 + j)),
                         format_number(row(1 + n + j)), format_number(row(1 + 2 * n + j)),
                         format_number(row(1 + 3 * n + j)), format_number(row(1 + 4 * n + j)));
  }
  return csv;
}

SimulationReport simulation_report(const SimulationRequest& request, const PreparedSimulation& run,
                                   const SimulationSummary& summary) {
  SimulationReport r;
  r.model = request.scenario.model;
  r.model_hash = run.loaded.robot.hash;
  r.estimate = run.loaded.scenario.estimate.spec;
  r.trajectory = request.scenario.trajectory;
  r.trajectory_hash = run.loaded.trajectory_hash;
  r.q_file = request.q_file;
  r.q_hash = run.controller.q_hash;
  r.q_norm = run.controller.q_norm;
  r.payload = run.loaded.scenario.payload;
  const Index n = run.loaded.scenario.x0.size() / 2;
  r.q0 = run.loaded.scenario.x0.head(n);
  r.qdot0 = run.loaded.scenario.x0.tail(n);
  r.ts = run.options.ts;
  r.duration = run.options.duration;
  r.controller_mode = run.options.continuous_controller ? "continuous" : "discrete";
  r.error_grid = error_grid_text(run.options.ts);
  r.inner_loop_diagonal = run.loaded.scenario.diagonal;
  r.diagonal_source = diagonal_source(run.loaded.scenario.estimate);
  r.stable = summary.stable();
  r.version = version();
  return r;
}

}  // namespace dyra
