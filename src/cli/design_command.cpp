// dyra design: the best Q found inside the certified set for the nonlinear loop's tracking error,
// held-out payloads compared with K0 and a random Q, the Q file, and with several rho the Pareto
// table and plot.

#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <utility>

#include "common.hpp"
#include "dyra/core/version.hpp"
#include "dyra/io/checkpoint_file.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/design_setup.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/io/plot.hpp"
#include "dyra/robot/q_design.hpp"
#include "interrupt.hpp"

namespace dyra::cli {

int run_design(const DesignCliOptions& cli) {
  DesignFile file = load_design_file(cli.config);
  const std::vector<std::string> inputs = design_inputs(cli.config, file);
  const std::vector<OutputPath> outputs = {{"--out-q", cli.out_q}, {"--out", cli.out}, {"--plot", cli.plot}};
  check_output_paths(outputs, cli.force, inputs);
  PreparedDesign prepared = prepare_design(cli.config, std::move(file), cli.overrides);
  check_outputs_not_read(outputs);
  const DesignFile& design = prepared.file;
  const QDesignOptions& o = prepared.sweep.design;
  QDesignSweepOptions& sweep_options = prepared.sweep;

  const bool show = show_progress(cli.progress, cli.quiet, cli.json);
  const InterruptFlag interrupt;
  sweep_options.design.cancel = interrupt.cancel();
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
  // Checkpoint: with --out or --out-q, every evaluation goes to a .partial file at once (one write and
  // fsync), so an interrupted design resumes (--resume) by replaying them and ends with the same files.
  const std::string& base = cli.out.empty() ? cli.out_q : cli.out;
  const std::string partial = base.empty() ? std::string() : base + ".partial";
  std::unique_ptr<SweepCsvAppender> appender;
  DesignPartial previous;
  if (!partial.empty()) {
    const std::string signature = design_partial_signature(prepared);
    appender = open_checkpoint(partial, "design", signature, design_partial_columns(), cli.resume, [&] {
      previous = read_design_partial(partial, signature);
      return previous.valid_bytes;
    });
    sweep_options.replay = &previous.replay;
    sweep_options.on_evaluation = [&](std::size_t k, int evaluation, const RecordedEvaluation& e) {
      appender->append(design_partial_row(k, evaluation, e));
    };
  }
  const QDesignSweepSummary sweep = design_q_sweep(prepared.model, prepared.loaded.scenario, sweep_options);
  if (show) std::fprintf(stderr, "\n");
  const std::vector<QDesignSummary>& designs = sweep.designs;
  if (!sweep.complete) {
    if (partial.empty())
      std::fprintf(stderr,
                   "dyra design: interrupted at rho %g after %d evaluations; nothing written (without --out or "
                   "--out-q there is no checkpoint)\n",
                   designs.back().rho, designs.back().evaluations);
    else
      std::fprintf(stderr,
                   "dyra design: interrupted at rho %g after %d evaluations, kept in %s; continue with --resume\n",
                   designs.back().rho, designs.back().evaluations, partial.c_str());
    return 130;
  }
  const std::optional<std::size_t> chosen = sweep.chosen;
  // No design qualifies: every other output is still written (the CSV and JSON say so), the
  // checkpoint kept until they are, and the missing Q file is the error at the end.
  const bool no_q = !cli.out_q.empty() && !chosen;
  if (!cli.out_q.empty() && chosen) write_file_atomically(cli.out_q, design_q_file_text(prepared, designs[*chosen]));
  if (!cli.out.empty()) write_file_atomically(cli.out, design_csv(prepared, sweep, utc_timestamp()));
  auto finish = [&] {
    if (!partial.empty()) {
      appender.reset();
      std::filesystem::remove(partial);  // complete: a rerun computes the same
    }
    if (no_q)
      throw ConfigError(
          fmt::format("--out-q {}: no design has ||Q||_inf gamma < 1, so no Q was written{}", cli.out_q,
                      cli.out.empty() ? std::string() : fmt::format(" ({} lists every design)", cli.out)));
  };
  if (!cli.plot.empty()) plot_design_pareto(design_pareto_plot(prepared, sweep), cli.plot);
  if (cli.json) {
    print_json(design_sweep_report(prepared, sweep));
    std::cout.flush();
    finish();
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
        d.rho, d.q_norm, d.loop_norm, design_certificate(prepared, d), d.train_objective, d.test_error_q0,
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
  if (!cli.out_q.empty() && chosen)
    fmt::print("  wrote        {} (rho {})\n", cli.out_q, format_number(designs[*chosen].rho));
  if (!cli.out.empty()) fmt::print("  wrote        {}\n", cli.out);
  if (!cli.plot.empty()) fmt::print("  wrote        {}\n", cli.plot);
  std::fflush(stdout);
  finish();
  return 0;
}

}  // namespace dyra::cli
