// dyra simulate's whole run, its report and its text, for both front ends.

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <limits>
#include <optional>

#include "dyra/core/discrete.hpp"
#include "dyra/core/sampled_parameter.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/io/plot.hpp"
#include "dyra/io/simulation_setup.hpp"

namespace dyra {

SimulationRun run_simulation_request(const Config& config, const DualYoulaModel& model,
                                     const SimulationRequest& request, OptionSpelling spelling) {
  SimulationRequest named = request;
  const std::vector<BoundOption> bound = bind_simulation_request(named);
  const std::vector<std::string> inputs = simulation_inputs(config.path, request);
  const std::vector<OutputPath> outputs = {{option_name(bound, &named.out, spelling), request.out},
                                           {option_name(bound, &named.plot, spelling), request.plot},
                                           {option_name(bound, &named.tank_out, spelling), request.tank_out}};
  check_output_paths(outputs, request.force, inputs);
  SimulationRun run;
  run.prepared = prepare_simulation(config, model, request, spelling);
  check_outputs_not_read(outputs);
  const RobotScenario& scenario = run.prepared.loaded.scenario;
  SimulationWorkspace workspace;
  const auto start = std::chrono::steady_clock::now();
  if (!request.learner.empty() && !request.tank_gain) {
    OnlineLearner learner(model, run.prepared.options.ts, {request.learner_rate, request.learner_period});
    run.summary = simulate_robot_sampled_q(scenario, central_system(model), learner, run.prepared.options, workspace);
  } else if (request.tank_gain) {
    const YoulaParameter& q = run.prepared.controller.q;
    const double ts = run.prepared.options.ts;
    std::optional<LinearSampledParameter> linear;
    std::optional<OnlineLearner> learner;
    SampledParameter* inner = nullptr;
    if (!request.learner.empty())
      inner = &learner.emplace(model, ts, OnlineLearnerOptions{request.learner_rate, request.learner_period});
    else
      inner = &linear.emplace(q.is_discrete() ? q.system : zoh_discretize(q.system, ts));
    GainTank tank(*inner, *request.tank_gain, request.tank_budget);
    tank.reserve(static_cast<std::size_t>(std::ceil(run.prepared.options.duration / ts)) + 2);
    run.summary = simulate_robot_sampled_q(scenario, central_system(model), tank, run.prepared.options, workspace);
    TankReport t;
    t.gain = tank.gain();
    t.budget = tank.budget();
    t.samples = static_cast<long>(tank.records().size());
    t.scaled_samples = tank.scaled_samples();
    t.min_scale = tank.min_scale();
    t.worst_excess = -std::numeric_limits<double>::infinity();
    for (const GainTankRecord& r : tank.records()) {
      const double allowed = t.gain * t.gain * r.input_energy + t.budget;
      t.worst_excess = std::max(t.worst_excess, (r.output_energy - allowed) / std::max(allowed, 1e-300));
    }
    if (!tank.records().empty()) {
      t.input_energy = tank.records().back().input_energy;
      t.output_energy = tank.records().back().output_energy;
      t.final_level = t.gain * t.gain * t.input_energy + t.budget - t.output_energy;
    }
    run.tank = t;
    run.tank_records = tank.records();
  } else if (const std::optional<NetworkFile>& net = run.prepared.controller.network) {
    NetworkOperator q(net->q);
    ParameterEnergies energies;
    run.summary = simulate_robot_continuous_q(scenario, run.prepared.controller.controller, q, run.prepared.options,
                                              workspace, &energies);
    NetworkReport r;
    r.gain_bound = net->recorded_bound;
    r.computed_gain = net->bound.gain;
    r.lipschitz = net->bound.lipschitz;
    r.filter_norm = net->bound.filter_norm;
    r.input_energy = energies.input;
    r.output_energy = energies.output;
    r.measured_gain = energies.input > 0.0 ? std::sqrt(energies.output / energies.input) : 0.0;
    run.network = r;
  } else {
    run.summary = simulate_robot(scenario, run.prepared.controller.controller, run.prepared.options, workspace,
                                 run.prepared.engine);
  }
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!request.out.empty())
    write_file_atomically(request.out, simulation_csv(config, request, run.prepared, run.summary, utc_timestamp()));
  if (!request.tank_out.empty())
    write_file_atomically(request.tank_out, tank_csv(config, request, run, utc_timestamp()));
  if (!request.plot.empty()) {
    SimulationPlot plot;
    plot.title = fmt::format("{} — {} — {}", run.prepared.loaded.robot.robot.name, scenario.estimate.spec,
                             !request.learner.empty() ? "K(Q), Q an online learner (" + request.learner + ")"
                             : request.q_file.empty() ? std::string("K0 (Q = 0)")
                                                      : "K(Q), Q from " + request.q_file);
    plot.series = run.summary.series;
    plot.dof = run.prepared.loaded.robot.robot.dof();
    if (run.tank) {
      plot.title += fmt::format(", behind a gain tank (gamma_Q = {})", run.tank->gain);
      plot.tank.resize(static_cast<Index>(run.tank_records.size()), 3);
      for (std::size_t k = 0; k < run.tank_records.size(); ++k) {
        const GainTankRecord& r = run.tank_records[k];
        plot.tank.row(static_cast<Index>(k)) << r.t, r.output_norm, r.level;
      }
    }
    plot_simulation(plot, request.plot);
  }
  return run;
}

ReportValue simulation_json(const Config& config, const SimulationRequest& request, const SimulationRun& run) {
  ReportValue j = config.provenance(/*with_radii=*/false);
  add_reported_fields(j, simulation_report(request, run.prepared, run.summary));
  add_reported_fields(j, run.summary);
  j.set("seconds", report_value(run.seconds));
  if (run.tank) {
    ReportValue tank = ReportValue::object();
    add_reported_fields(tank, *run.tank);
    j.set("tank", tank);
  }
  if (run.network) {
    ReportValue network = ReportValue::object();
    add_reported_fields(network, *run.network);
    j.set("network", network);
  }
  j.set("out", report_value(request.out));
  ReportValue warnings = ReportValue::list();
  for (const ModelWarning& w : run.prepared.loaded.robot.warnings) warnings.items.push_back(report_value(w.message));
  j.set("model_warnings", warnings);
  return j;
}

std::string simulation_text(const Config& config, const SimulationRequest& request, const SimulationRun& run) {
  std::string text;
  const auto out = std::back_inserter(text);
  const RobotFile& robot = run.prepared.loaded.robot;
  const RobotScenario& scenario = run.prepared.loaded.scenario;
  const SimulationOptions& options = run.prepared.options;
  const SimulationSummary& s = run.summary;
  fmt::format_to(out, "dyra simulate  {} on {}  ({})\n", config_label(config), robot.robot.name,
                 scenario.estimate.spec);
  for (const ModelWarning& w : robot.warnings) fmt::format_to(out, "  warning       {}\n", w.message);
  fmt::format_to(out, "  controller    {} ({}), {} = {:.6g}, ts = {} s\n",
                 !request.learner.empty()
                     ? fmt::format("K(Q), Q an online learner ({}, rate {}, update every {} samples)", request.learner,
                                   request.learner_rate, request.learner_period)
                 : request.q_file.empty() ? std::string("K0")
                                          : "K(Q), Q from " + request.q_file,
                 !request.learner.empty() && !run.tank ? "J continuous, Q sampled at ts, no tank: not certified"
                 : run.tank                            ? "J continuous, Q sampled at ts behind a gain tank"
                 : run.network                         ? "J and the network Q in continuous time"
                 : options.continuous_controller       ? "continuous"
                                                       : "discrete, ZOH torque",
                 !request.learner.empty() ? (run.tank ? "gain held by the tank gamma_Q" : "gain bound: none, ||Q||")
                 : run.network            ? "gain bound gamma_Q"
                                          : "||Q||_inf",
                 !request.learner.empty() ? (run.tank ? run.tank->gain : std::numeric_limits<double>::infinity())
                                          : run.prepared.controller.q_norm,
                 options.ts);
  if (run.network)
    fmt::format_to(out,
                   "  network       gamma_Q <= {:.6g} (Lipschitz bound {:.6g} x ||F||_inf {:.6g}); measured "
                   "sqrt(int ||s||^2 / int ||r||^2) = {:.6g}\n",
                   run.network->computed_gain, run.network->lipschitz, run.network->filter_norm,
                   run.network->measured_gain);
  fmt::format_to(out, "  payload       {} kg; T = {} s\n", scenario.payload, options.duration);
  if (run.tank)
    fmt::format_to(out,
                   "  gain tank     gamma_Q = {}, budget {}: s scaled at {} of {} instants (smallest scale {:.3g}); "
                   "int ||s||^2 = {:.6g} <= gamma_Q^2 int ||r||^2 + budget = {:.6g}\n",
                   run.tank->gain, run.tank->budget, run.tank->scaled_samples, run.tank->samples, run.tank->min_scale,
                   run.tank->output_energy,
                   run.tank->gain * run.tank->gain * run.tank->input_energy + run.tank->budget);
  fmt::format_to(out, "  verdict       {}{}\n", to_string(s.verdict), s.reason.empty() ? "" : ": " + s.reason);
  fmt::format_to(out, "  error         ||e||_L2 = {:.6g} rad s^0.5 over [0, {:.4g}] s, peak |e_i| = {:.6g} rad\n",
                 s.error_l2, s.end_time, s.error_peak);
  fmt::format_to(out, "  max ||q'||    {:.6g} rad/s; max |tau_i| = {:.6g}\n", s.max_speed, s.max_torque);
  fmt::format_to(out, "  integrator    {}: {} steps ({} rejected), {} evaluations, {:.3f} s\n",
                 simulation_report(request, run.prepared, s).engine, s.integrator.steps, s.integrator.rejected,
                 s.integrator.evaluations, run.seconds);
  if (!request.out.empty()) fmt::format_to(out, "  wrote         {}\n", request.out);
  return text;
}

}  // namespace dyra
