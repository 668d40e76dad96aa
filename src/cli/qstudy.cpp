// dyra qstudy: the Figure 9 study (random stable Q over loop-norm thresholds, nonlinear closed-loop
// simulations), its tidy CSV, the plot, the paper's facts counted, and the best Q inside K_R as a file.

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <numbers>

#include "common.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/estimate_spec.hpp"
#include "dyra/io/gamma_source.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/io/plot.hpp"
#include "dyra/io/q_file.hpp"
#include "dyra/io/q_study_csv.hpp"
#include "dyra/io/robot_file.hpp"
#include "dyra/io/study_file.hpp"
#include "dyra/io/sweep_csv.hpp"
#include "dyra/q_study.hpp"
#include "dyra/version.hpp"

namespace dyra::cli {

namespace {

std::atomic<bool> g_study_interrupted{false};
extern "C" void on_study_signal(int) { g_study_interrupted.store(true); }

}  // namespace

int run_study(const StudyCliOptions& cli) {
  StudyFile study = load_study_file(cli.config);
  const std::vector<std::string> inputs = {cli.config, study.config_path, study.model, study.trajectory};
  check_output_path("--out", cli.out, cli.force, inputs);
  check_output_path("--plot", cli.plot, cli.force, inputs);
  check_output_path("--best-q", cli.best_q, cli.force, inputs);

  const Config config = load_config(study.config_path);
  config.require_manipulator("a Q study (the robot closes the loop)");
  const DualYoulaModel model = config.make_model();
  const RobotFile robot = load_robot_file(study.model);
  const int n = robot.robot.dof();
  if (config.plant.dof != n)
    throw ConfigError(fmt::format("{}: study.config {} has model.dof = {}, the robot {} has {} joints", cli.config,
                                  config.path, config.plant.dof, study.model, n));
  RobotScenario scenario;
  scenario.unloaded = robot.robot;
  scenario.estimate = parse_estimate(study.estimate, robot);
  scenario.reference = load_trajectory_toml(study.trajectory, n);
  scenario.coulomb_smoothing = study.coulomb_smoothing;
  scenario.payload_offset = scenario.estimate.payload ? scenario.estimate.payload->offset : robot.payload_offset;
  if (!scenario.estimate.payload && !robot.has_payload &&
      (study.options.payload_min != 0.0 || study.options.payload_max != 0.0))
    throw ConfigError(fmt::format("{}: study.payload: the model {} has no [payload] block to say where it sits",
                                  cli.config, study.model));
  if (!scenario.estimate.payload && robot.has_payload && !(study.options.payload_max > 0.0))
    study.options.payload_min = study.options.payload_max = robot.payload_mass;
  scenario.x0 = Vector::Zero(2 * n);
  if (study.q0 && study.q0->size() != n)
    throw ConfigError(fmt::format("{}: scenario.q0: {} values, expected {}", cli.config, study.q0->size(), n));
  scenario.x0.head(n) = study.q0 ? *study.q0 : scenario.reference.q0;
  study.options.simulation.duration = study.duration.value_or(scenario.reference.duration);
  scenario.payload = study.options.payload_min;
  std::string error;
  if (!scenario.IsValid(&error)) throw ConfigError(fmt::format("{}: {}", cli.config, error));
  scenario.diagonal = resolve_diagonal(scenario.truth(), scenario.estimate);

  if (study.gamma_source != "given") study.gamma = resolve_gamma(study.gamma_source, model, config, cli.config);
  study.options.gamma = study.gamma;
  study.options.threads = cli.threads;
  if (!study.options.IsValid(&error)) throw ConfigError(fmt::format("{}: {}", cli.config, error));

  const bool show = cli.progress || (!cli.quiet && !cli.json && ::isatty(STDERR_FILENO));
  const auto start = std::chrono::steady_clock::now();
  study.options.progress = [&](std::size_t done, std::size_t total) {
    if (!show) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "\r  %zu/%zu runs  elapsed %.0f s  ETA %.0f s   ", done, total, elapsed,
                 elapsed / done * (total - done));
    std::fflush(stderr);
  };
  g_study_interrupted.store(false);
  study.options.cancel = &g_study_interrupted;
  std::signal(SIGINT, on_study_signal);
  std::signal(SIGTERM, on_study_signal);
  // Checkpoint: with --out, every finished run goes to OUT.partial at once (one write and fsync), so
  // an interrupted study resumes (--resume) where it stopped and ends with the same CSV.
  const std::string partial = cli.out.empty() ? std::string() : cli.out + ".partial";
  const std::string signature =
      fmt::format("# dyra qstudy partial: study {} config {} gamma {} seed {} runs {} version {}", study.hash,
                  config.hash, format_number(study.gamma), study.options.seed, study.options.runs(), version());
  std::vector<QStudyRun> completed;
  std::optional<SweepCsvAppender> appender;
  if (!partial.empty()) {
    if (std::filesystem::exists(partial)) {
      if (!cli.resume)
        throw ConfigError(fmt::format(
            "{}: an interrupted study's runs; pass --resume to continue it, or delete the file to start over",
            partial));
      appender.emplace(partial);  // the lock first: never read or cut a file another run writes
      const QStudyPartial previous = read_q_study_partial(partial, signature);
      completed = previous.runs;
      appender->truncate(previous.valid_bytes);  // drop a row torn by a kill
    } else {
      if (!write_new_file_atomically(partial, signature + "\n" + q_study_columns()))
        throw ConfigError(fmt::format("{}: another run created it a moment ago; wait for it or use --resume", partial));
      appender.emplace(partial);
    }
    study.options.on_run = [&](const QStudyRun& r) { appender->append(q_study_row(r, study.options.v_max)); };
  }
  const QStudySummary s = run_q_study(model, scenario, study.options, completed);
  if (show) std::fprintf(stderr, "\n");
  if (!s.complete) {
    if (partial.empty())
      std::fprintf(stderr,
                   "dyra qstudy: interrupted after %zu of %zu runs; nothing written (without --out there is "
                   "no checkpoint)\n",
                   s.runs.size(), study.options.runs());
    else
      std::fprintf(stderr, "dyra qstudy: interrupted after %zu of %zu runs, kept in %s; continue with --resume\n",
                   s.runs.size(), study.options.runs(), partial.c_str());
    return 130;
  }
  const QStudyFacts& f = s.facts;

  std::string header = fmt::format("# dyra {} qstudy '{}', written {}\n", version(), study.name, utc_timestamp());
  header += fmt::format(
      "# study {} (fnv1a {}); config {} (hash {}); model {} (fnv1a {}); estimate '{}'; trajectory {}\n", cli.config,
      study.hash, config.path, config.hash, study.model, robot.hash, study.estimate, study.trajectory);
  header += fmt::format("# gamma {} ({}), seed {}, {} runs = {} thresholds x {}, order [{}, {}], payload [{}, {}] kg\n",
                        format_number(study.gamma), study.gamma_source, study.options.seed, study.options.runs(),
                        study.options.thresholds.size(), study.options.runs_per_threshold, study.options.order_min,
                        study.options.order_max, format_number(study.options.payload_min),
                        format_number(study.options.payload_max));
  header += fmt::format("# ts {} s ({} controller), T {} s, Q_ff = 0; K0 at the nominal payload {} kg: error_l2 {}\n",
                        format_number(study.options.simulation.ts),
                        study.options.simulation.continuous_controller ? "continuous" : "discrete",
                        format_number(study.options.simulation.duration), format_number(s.nominal_payload),
                        format_number(s.nominal_error_l2));
  header += fmt::format(
      "# facts: inside K_R {} (unstable {}, worse than Q = 0 {}, best improvement {}); outside {} (unstable {}, "
      "better {}); first unstable loop norm {}\n",
      f.inside, f.inside_unstable, f.inside_worse, format_number(f.inside_best_improvement), f.outside,
      f.outside_unstable, f.outside_better, format_number(f.first_unstable_loop_norm));
  std::string csv = header + q_study_columns();
  for (const QStudyRun& r : s.runs) csv += q_study_row(r, study.options.v_max);
  if (!cli.out.empty()) {
    write_file_atomically(cli.out, csv);
    appender.reset();
    std::filesystem::remove(partial);
  }
  if (!cli.best_q.empty() && f.inside > f.inside_unstable) {
    const YoulaParameter q = study_parameter(model, study.options, f.best_inside_run);
    write_file_atomically(
        cli.best_q,
        q_file_text(q, n,
                    fmt::format("dyra {} qstudy {}: run {}, the best K(Q) inside K_R ({:.4g} % better than Q = 0)\n"
                                "loop norm ||Q||_inf gamma = {} with gamma = {} ({})",
                                version(), cli.config, f.best_inside_run, 100 * f.inside_best_improvement,
                                format_number(s.runs[f.best_inside_run].loop_norm), format_number(study.gamma),
                                study.gamma_source)));
  }
  if (!cli.plot.empty()) {
    QStudyPlot plot;
    plot.title = study.name;
    plot.gamma_label = study.gamma_source == "given"
                           ? fmt::format("{:.4g}", study.gamma)
                           : fmt::format("γ_{{{}}} = {:.4g}", study.gamma_source, study.gamma);
    plot.nominal_error = s.nominal_error_l2;
    for (const QStudyRun& r : s.runs)
      plot.points.push_back({r.loop_norm, r.error_l2, r.error_l2 / r.error_l2_q0, r.stable()});
    plot_q_study(plot, cli.plot);
  }
  if (cli.json) {
    json j;
    j["study"] = cli.config;
    j["study_hash"] = study.hash;
    j["name"] = study.name;
    j["config"] = config.path;
    j["config_hash"] = config.hash;
    j["gamma"] = study.gamma;
    j["gamma_source"] = study.gamma_source;
    j["runs"] = s.runs.size();
    j["seed"] = study.options.seed;
    j["nominal_payload"] = s.nominal_payload;
    j["nominal_error_l2"] = s.nominal_error_l2;
    j["inside"] = f.inside;
    j["inside_unstable"] = f.inside_unstable;
    j["inside_worse"] = f.inside_worse;
    j["inside_worst_increase"] = json_number(f.inside_worst_increase);
    j["inside_best_improvement"] = json_number(f.inside_best_improvement);
    j["best_inside_run"] = f.best_inside_run;
    j["inside_above_v_max"] = f.inside_above_v_max;
    j["outside"] = f.outside;
    j["outside_unstable"] = f.outside_unstable;
    j["outside_better"] = f.outside_better;
    j["first_unstable_loop_norm"] = json_number(f.first_unstable_loop_norm);
    j["seconds"] = s.seconds;
    j["threads"] = s.threads;
    j["version"] = version();
    std::cout << j.dump() << "\n";
    return 0;
  }
  fmt::print("dyra qstudy  {}\n", study.name);
  fmt::print("  gamma         {:.10g} ({}); {} runs, {} threads, {:.1f} s\n", study.gamma, study.gamma_source,
             s.runs.size(), s.threads, s.seconds);
  fmt::print("  K0 (Q = 0)    error_l2 {:.6g} at the nominal payload {} kg\n", s.nominal_error_l2, s.nominal_payload);
  fmt::print("  inside K_R    {} runs: {} unstable, {} worse than Q = 0 (worst +{:.3g} %), best improvement {:.3g} %\n",
             f.inside, f.inside_unstable, f.inside_worse, 100 * f.inside_worst_increase,
             100 * f.inside_best_improvement);
  fmt::print("  outside K_R   {} runs: {} unstable, {} better than Q = 0\n", f.outside, f.outside_unstable,
             f.outside_better);
  fmt::print("  instability   from loop norm {:.4g}\n", f.first_unstable_loop_norm);
  if (!cli.out.empty()) fmt::print("  wrote         {}\n", cli.out);
  return 0;
}

}  // namespace dyra::cli
