// dyra design: the best Q found inside the certified set for the nonlinear loop's tracking error,
// held-out payloads compared with K0 and a random Q, the Q file, and with several rho the Pareto
// table and plot.

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <iostream>
#include <limits>

#include "common.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/design_file.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/io/plot.hpp"
#include "dyra/io/q_file.hpp"
#include "dyra/io/scenario_file.hpp"
#include "dyra/q_design.hpp"
#include "dyra/version.hpp"

namespace dyra::cli {

namespace {

std::atomic<bool> g_design_interrupted{false};
extern "C" void on_design_signal(int) { g_design_interrupted.store(true); }

std::string certificate_of(const std::string& gamma_source, const QDesignSummary& s) {
  if (gamma_source != "upper") return fmt::format("none (gamma {} is not a certified upper bound)", gamma_source);
  return s.certified ? "certified (||Q||_inf gamma_upper < 1)" : "none (||Q||_inf gamma_upper >= 1)";
}

}  // namespace

int run_design(const DesignCliOptions& cli) {
  DesignFile design = load_design_file(cli.config);
  std::vector<std::string> inputs = {cli.config, design.config_path, design.model, design.trajectory};
  if (!design.compare_q.empty()) inputs.push_back(design.compare_q);
  for (const auto* list : {&design.train_trajectories, &design.test_trajectories})
    inputs.insert(inputs.end(), list->begin(), list->end());
  check_output_path("--out-q", cli.out_q, cli.force, inputs);
  check_output_path("--out", cli.out, cli.force, inputs);
  check_output_path("--plot", cli.plot, cli.force, inputs);
  QDesignOptions& o = design.options;
  if (cli.order) o.parameterization.order = *cli.order;
  if (cli.budget) o.budget = *cli.budget;
  if (cli.rho) design.rho = {*cli.rho};
  if (!cli.method.empty() && !from_string(cli.method, &o.method))
    throw ConfigError(fmt::format("--method {}: expected {}", cli.method, name_list(DesignMethod{})));
  o.threads = cli.threads;

  const Config config = load_config(design.config_path);
  config.require_manipulator("a design (the robot closes the loop)");
  const DualYoulaModel model = config.make_model();
  ScenarioSpec spec;
  spec.model = design.model;
  spec.estimate = design.estimate;
  spec.trajectory = design.trajectory;
  spec.q0 = design.q0;
  spec.coulomb_smoothing = design.coulomb_smoothing;
  const LoadedScenario loaded = load_scenario(config, spec);
  const int n = loaded.robot.robot.dof();
  if (!loaded.scenario.estimate.payload && !loaded.robot.has_payload)
    for (const auto* list : {&design.options.train_payloads, &design.options.test_payloads})
      for (double p : *list)
        if (p != 0.0)
          throw ConfigError(fmt::format("{}: payload {} kg: the model {} has no [payload] block to say where it sits",
                                        cli.config, p, design.model));
  o.simulation.duration = design.duration.value_or(loaded.scenario.reference.duration);
  for (const std::string& path : design.train_trajectories)
    o.train_trajectories.push_back(load_trajectory_toml(path, n));
  for (const std::string& path : design.test_trajectories) o.test_trajectories.push_back(load_trajectory_toml(path, n));
  if (!design.compare_q.empty()) o.compare = load_q_file(design.compare_q, model).q;
  if (design.gamma_source != "given") design.gamma = resolve_gamma(design.gamma_source, model, config, cli.config);
  o.gamma = design.gamma;
  QDesignSweepOptions sweep_options;
  sweep_options.design = o;
  sweep_options.rho = design.rho;
  std::string error;
  if (!sweep_options.IsValid(&error)) throw ConfigError(fmt::format("{}: design: {}", cli.config, error));

  const bool show = cli.progress || (!cli.quiet && !cli.json && ::isatty(STDERR_FILENO));
  g_design_interrupted.store(false);
  sweep_options.design.cancel = &g_design_interrupted;
  std::signal(SIGINT, on_design_signal);
  std::signal(SIGTERM, on_design_signal);
  auto start = std::chrono::steady_clock::now();
  std::size_t current = 0;
  sweep_options.progress = [&](std::size_t k, int done, int budget, double best) {
    if (!show) return;
    if (k != current) {
      std::fprintf(stderr, "\n");
      current = k;
      start = std::chrono::steady_clock::now();
    }
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "\r  rho %g (%zu/%zu): %d/%d evaluations  best %.6f  elapsed %.0f s  ETA %.0f s   ",
                 design.rho[k], k + 1, design.rho.size(), done, budget, best, elapsed,
                 elapsed / done * (budget - done));
    std::fflush(stderr);
  };
  const QDesignSweepSummary sweep = design_q_sweep(model, loaded.scenario, sweep_options);
  if (show) std::fprintf(stderr, "\n");
  const std::vector<QDesignSummary>& designs = sweep.designs;
  if (!sweep.complete) {
    std::fprintf(stderr, "dyra design: interrupted at rho %g after %d evaluations; nothing written\n",
                 designs.back().rho, designs.back().evaluations);
    return 130;
  }
  const std::optional<std::size_t> chosen = sweep.chosen;
  const std::string provenance = fmt::format(
      "design {} (fnv1a {}); config {} (hash {}); model {} (fnv1a {}); estimate '{}'; trajectory {}", cli.config,
      design.hash, config.path, config.hash, design.model, loaded.robot.hash, design.estimate, design.trajectory);
  if (!cli.out_q.empty()) {
    if (!chosen)
      throw ConfigError(fmt::format("--out-q {}: no design has ||Q||_inf gamma < 1; nothing to write", cli.out_q));
    const QDesignSummary& d = designs[*chosen];
    write_file_atomically(
        cli.out_q,
        q_file_text(d.q, n,
                    fmt::format("dyra {} design: rho {}, {} {} of order {}, {} evaluations ({}, seed {})\n{}\n"
                                "loop norm ||Q||_inf gamma = {} with gamma = {} ({}): {}\n"
                                "held out: error {} against K0's {} ({:.4g} % better)",
                                version(), format_number(d.rho), to_string(o.parameterization.structure), "Q",
                                o.parameterization.order, d.evaluations, to_string(o.method), o.seed, provenance,
                                format_number(d.loop_norm), format_number(d.gamma), design.gamma_source,
                                certificate_of(design.gamma_source, d), format_number(d.test_error_design),
                                format_number(d.test_error_q0), 100 * d.improvement)));
  }
  if (!cli.out.empty()) {
    std::string csv =
        fmt::format("# dyra {} design '{}', written {}\n# {}\n", version(), design.name, utc_timestamp(), provenance);
    csv +=
        fmt::format("# gamma {} ({}); {} Q of order {}, poles [{}, {}] rad/s; {} from seed {}, budget {}, {} starts\n",
                    format_number(design.gamma), design.gamma_source, to_string(o.parameterization.structure),
                    o.parameterization.order, format_number(o.parameterization.pole_min),
                    format_number(o.parameterization.pole_max), to_string(o.method), o.seed, o.budget, o.starts);
    csv += fmt::format("# v_max {} rad/s (the bounds' speed limit)\n", format_number(o.v_max));
    csv += "# test trajectories: ";
    if (design.test_trajectories.empty()) csv += "1 = " + design.trajectory;
    for (std::size_t i = 0; i < design.test_trajectories.size(); ++i)
      csv += fmt::format("{}{} = {}", i ? "; " : "", i + 1, design.test_trajectories[i]);
    csv += "\n";
    csv +=
        "rho,q_norm_limit,q_norm,loop_norm,certified,train_objective,evaluations,payload,trajectory,error_q0,"
        "error_design,error_compare,max_speed_design,verdict_design\n";
    for (const QDesignSummary& d : designs)
      for (const DesignTestRun& t : d.test)
        csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", format_number(d.rho),
                           format_number(d.rho / d.gamma), format_number(d.q_norm), format_number(d.loop_norm),
                           d.certified && design.gamma_source == "upper" ? "true" : "false",
                           format_number(d.train_objective), d.evaluations, format_number(t.payload), t.trajectory + 1,
                           format_number(t.error_q0), format_number(t.error_design), format_number(t.error_compare),
                           format_number(t.max_speed_design), to_string(t.verdict_design));
    write_file_atomically(cli.out, csv);
  }
  if (!cli.plot.empty()) {
    DesignParetoPlot plot;
    plot.title = design.name;
    for (const QDesignSummary& d : designs)
      plot.points.push_back({d.rho / d.gamma, d.improvement, d.certified && design.gamma_source == "upper"});
    plot.borders.push_back(
        {design.gamma, fmt::format("this design's γ_{{{}}} = {:.4g}", design.gamma_source, design.gamma)});
    for (std::size_t i = 0; i < design.reference_gammas.size(); ++i)
      plot.borders.push_back({design.reference_gammas[i],
                              fmt::format("{} = {:.4g}", design.reference_labels[i], design.reference_gammas[i])});
    if (o.compare)
      plot.compare =
          std::make_pair(designs.front().compare_loop_norm / design.gamma, designs.front().compare_improvement);
    plot_design_pareto(plot, cli.plot);
  }
  if (cli.json) {
    json j;
    j["design"] = cli.config;
    j["design_hash"] = design.hash;
    j["name"] = design.name;
    j["config"] = config.path;
    j["config_hash"] = config.hash;
    j["gamma_source"] = design.gamma_source;
    j["structure"] = to_string(o.parameterization.structure);
    j["order"] = o.parameterization.order;
    j["method"] = to_string(o.method);
    j["budget"] = o.budget;
    j["seed"] = o.seed;
    j["compare_q"] = design.compare_q;
    j["version"] = version();
    json list = json::array();
    for (const QDesignSummary& d : designs) {
      json e;
      add_reported_fields(e, d);
      e["certificate"] = certificate_of(design.gamma_source, d);
      list.push_back(e);
    }
    j["designs"] = list;
    std::cout << j.dump() << "\n";
    return 0;
  }
  fmt::print("dyra design  {}\n", design.name);
  fmt::print("  gamma        {:.10g} ({}); {} Q of order {} ({} numbers), {} search, budget {}\n", design.gamma,
             design.gamma_source, to_string(o.parameterization.structure), o.parameterization.order,
             designs.front().dimension, to_string(o.method), o.budget);
  for (const QDesignSummary& d : designs) {
    fmt::print(
        "  rho {:<8g} ||Q||_inf {:.6g} (loop norm {:.6g}, {}); train {:.6f}; held out: K0 {:.6g}, design {:.6g} "
        "({:+.3f} %)",
        d.rho, d.q_norm, d.loop_norm, certificate_of(design.gamma_source, d), d.train_objective, d.test_error_q0,
        d.test_error_design, 100 * d.improvement);
    if (o.compare)
      fmt::print(", random Q {:.6g} ({:+.3f} %, loop norm {:.4g})", d.test_error_compare, 100 * d.compare_improvement,
                 d.compare_loop_norm);
    fmt::print("; max ||q'|| {:.3g} rad/s", d.test_max_speed);
    if (d.test_above_v_max > 0)
      fmt::print(" ({} held-out runs above v_max = {:g}: outside the bounds' region, which the certificate assumes)",
                 d.test_above_v_max, o.v_max);
    if (d.test_unstable > 0) fmt::print("; {} held-out runs not stable", d.test_unstable);
    fmt::print("; {} evaluations, {:.1f} s\n", d.evaluations, d.seconds);
  }
  if (!cli.out_q.empty()) fmt::print("  wrote        {} (rho {})\n", cli.out_q, format_number(designs[*chosen].rho));
  if (!cli.out.empty()) fmt::print("  wrote        {}\n", cli.out);
  if (!cli.plot.empty()) fmt::print("  wrote        {}\n", cli.plot);
  return 0;
}

}  // namespace dyra::cli
