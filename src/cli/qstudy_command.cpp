// dyra qstudy: the Figure 9 study (random stable Q over loop-norm thresholds, nonlinear closed-loop
// simulations), its tidy CSV, the plot, the paper's facts counted, and the best Q inside K_R as a file.

#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <numbers>
#include <utility>

#include "common.hpp"
#include "dyra/core/version.hpp"
#include "dyra/io/checkpoint_file.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/io/plot.hpp"
#include "dyra/io/q_study_csv.hpp"
#include "dyra/io/study_setup.hpp"
#include "dyra/robot/q_study.hpp"
#include "interrupt.hpp"

namespace dyra::cli {

int run_study(const StudyCliOptions& cli) {
  StudyFile file = load_study_file(cli.config);
  const std::vector<std::string> inputs = study_inputs(cli.config, file);
  const std::vector<OutputPath> outputs = {{"--out", cli.out}, {"--plot", cli.plot}, {"--best-q", cli.best_q}};
  check_output_paths(outputs, cli.force, inputs);
  PreparedStudy prepared = prepare_study(cli.config, std::move(file), cli.threads);
  check_outputs_not_read(outputs);
  StudyFile& study = prepared.file;

  const bool show = show_progress(cli.progress, cli.quiet, cli.json);
  const auto start = std::chrono::steady_clock::now();
  study.options.progress = [&](std::size_t done, std::size_t total) {
    if (!show) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "\r  %zu/%zu runs  elapsed %.0f s  ETA %.0f s   ", done, total, elapsed,
                 elapsed / done * (total - done));
    std::fflush(stderr);
  };
  const InterruptFlag interrupt;
  study.options.cancel = interrupt.cancel();
  // Checkpoint: with --out, every finished run goes to OUT.partial at once (one write and fsync), so
  // an interrupted study resumes (--resume) where it stopped and ends with the same CSV.
  const std::string partial = cli.out.empty() ? std::string() : cli.out + ".partial";
  const std::string signature = study_partial_signature(prepared);
  std::vector<QStudyRun> completed;
  std::unique_ptr<SweepCsvAppender> appender;
  if (!partial.empty()) {
    appender = open_checkpoint(partial, "study", signature, q_study_columns(), cli.resume, [&] {
      const QStudyPartial previous = read_study_checkpoint(prepared, partial);
      completed = previous.runs;
      return previous.valid_bytes;
    });
    study.options.on_run = [&](const QStudyRun& r) { appender->append(q_study_row(r, study.options.v_max)); };
  }
  const QStudySummary s = run_q_study(prepared.model, prepared.scenario, study.options, completed);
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

  const std::string csv = study_csv(prepared, s, utc_timestamp());
  if (!cli.out.empty()) {
    write_file_atomically(cli.out, csv);
    appender.reset();
    std::filesystem::remove(partial);
  }
  if (!cli.best_q.empty() && f.inside > f.inside_unstable)
    write_file_atomically(cli.best_q, study_best_q_text(prepared, s));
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
    print_json(report_of(study_report(prepared, s)));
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
