// dyra design's options, its whole run with the checkpoint, and its text, for both front ends.

#include <fmt/format.h>

#include <filesystem>
#include <iterator>
#include <memory>

#include "dyra/io/checkpoint_file.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/design_setup.hpp"
#include "dyra/io/input_error.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/io/plot.hpp"

namespace dyra {

std::vector<BoundOption> bind_design_request(DesignRequest& request) {
  using R = DesignRequest;
  static const RequestOptions<R> files = {
      {{.flag = "--config",
        .keyword = "path",
        .help = "design TOML ([design], [scenario]; e.g. configs/design_p560.toml)",
        .required = true},
       &R::config},
      {{.flag = "--out-q",
        .keyword = "out_q",
        .help = "write the designed Q (the certified one of least training error)"},
       &R::out_q},
      {{.flag = "--out", .keyword = "out", .help = "tidy CSV, one row per design and held-out payload"}, &R::out},
      {{.flag = "--plot", .keyword = "plot", .help = "PNG: held-out improvement against the norm allowed (Pareto)"},
       &R::plot},
      {{.flag = "--force", .keyword = "force", .help = "replace existing output files"}, &R::force},
      {{.flag = "--resume",
        .keyword = "resume",
        .help = "continue an interrupted design from its checkpoint (--out's, else --out-q's .partial)"},
       &R::resume},
  };
  using O = DesignOverrides;
  static const RequestOptions<O> search = {
      {{.flag = "--order",
        .keyword = "order",
        .help = "poles of Q per joint (decentralized) or in all (full) (default: the file's)",
        .min = 0,
        .max = 20},
       &O::order},
      {{.flag = "--rho",
        .keyword = "rho",
        .help = "the loop norm allowed, ||Q||_inf gamma <= rho (one design; default: the file's list)"},
       &O::rho},
      {{.flag = "--budget",
        .keyword = "budget",
        .help = "objective evaluations (default: the file's)",
        .min = 1,
        .max = 10000000},
       &O::budget},
      {{.flag = "--method",
        .keyword = "method",
        .help = "multistart (BOBYQA) or global (CRS2, then BOBYQA) (default: the file's)"},
       &O::method},
      {{.flag = "--family",
        .keyword = "family",
        .help = "linear (a stable linear Q) or network (a network Q with its gain bound; J and Q in continuous "
                "time) (default: the file's)",
        .choices = {"linear", "network"}},
       &O::family},
      {{.flag = "--threads",
        .keyword = "threads",
        .help = "worker threads (0: all cores)",
        .min = 0,
        .max = kMaxThreads},
       &O::threads},
  };
  std::vector<BoundOption> bound = bind_options(request, files);
  const std::vector<BoundOption> more = bind_options(request.overrides, search);
  bound.insert(bound.begin() + 4, more.begin(), more.end());
  return bound;
}

DesignRun run_design_request(const DesignRequest& request, OptionSpelling spelling,
                             const std::function<void(const PreparedDesign&, std::size_t, int, int, double)>& progress,
                             const std::atomic<bool>* cancel) {
  DesignRequest named = request;
  const std::vector<BoundOption> bound = bind_design_request(named);
  check_options(bound, spelling);
  DesignFile file = load_design_file(request.config);
  const std::vector<std::string> inputs = design_inputs(request.config, file);
  const std::vector<OutputPath> outputs = {{option_name(bound, &named.out_q, spelling), request.out_q},
                                           {option_name(bound, &named.out, spelling), request.out},
                                           {option_name(bound, &named.plot, spelling), request.plot}};
  check_output_paths(outputs, request.force, inputs);
  DesignRun run;
  run.prepared.emplace(prepare_design(request.config, std::move(file), request.overrides));
  check_outputs_not_read(outputs);
  PreparedDesign& prepared = *run.prepared;
  QDesignSweepOptions& sweep_options = prepared.sweep;
  sweep_options.design.cancel = cancel;
  if (progress)
    sweep_options.progress = [&](std::size_t k, int done, int budget, double best) {
      progress(prepared, k, done, budget, best);
    };
  const std::string& base = request.out.empty() ? request.out_q : request.out;
  run.partial = base.empty() ? std::string() : base + ".partial";
  std::unique_ptr<SweepCsvAppender> appender;
  DesignPartial previous;
  if (!run.partial.empty()) {
    const std::string signature = design_partial_signature(prepared);
    appender = open_checkpoint(run.partial, "design", signature, design_partial_columns(), request.resume, [&] {
      previous = read_design_partial(run.partial, signature);
      return previous.valid_bytes;
    });
    sweep_options.replay = &previous.replay;
    sweep_options.on_evaluation = [&](std::size_t k, int evaluation, const RecordedEvaluation& e) {
      appender->append(design_partial_row(k, evaluation, e));
    };
  }
  run.sweep = design_q_sweep(prepared.model, prepared.loaded.scenario, sweep_options);
  sweep_options.progress = nullptr;  // they hold this call's locals
  sweep_options.on_evaluation = nullptr;
  sweep_options.replay = nullptr;
  sweep_options.design.cancel = nullptr;
  if (!run.sweep.complete) return run;
  const std::vector<QDesignSummary>& designs = run.sweep.designs;
  const std::optional<std::size_t> chosen = run.sweep.chosen;
  if (!request.out_q.empty() && chosen)
    write_file_atomically(request.out_q, design_q_file_text(prepared, designs[*chosen]));
  if (!request.out.empty()) write_file_atomically(request.out, design_csv(prepared, run.sweep, utc_timestamp()));
  if (!request.plot.empty()) plot_design_pareto(design_pareto_plot(prepared, run.sweep), request.plot);
  if (!run.partial.empty()) {
    appender.reset();
    std::filesystem::remove(run.partial);  // complete: a rerun computes the same
  }
  return run;
}

void check_design_q_written(const DesignRequest& request, const DesignRun& run, OptionSpelling spelling) {
  if (request.out_q.empty() || run.sweep.chosen || !run.sweep.complete) return;
  DesignRequest named = request;
  throw ConfigError(
      fmt::format("{} {}: no design has ||Q||_inf gamma < 1, so no Q was written{}",
                  option_name(bind_design_request(named), &named.out_q, spelling), request.out_q,
                  request.out.empty() ? std::string() : fmt::format(" ({} lists every design)", request.out)));
}

std::string design_text(const DesignRequest& request, const DesignRun& run) {
  std::string text;
  const auto out = std::back_inserter(text);
  const PreparedDesign& prepared = *run.prepared;
  const DesignFile& design = prepared.file;
  const QDesignOptions& o = prepared.sweep.design;
  const std::vector<QDesignSummary>& designs = run.sweep.designs;
  fmt::format_to(out, "dyra design  {}\n", design.name);
  fmt::format_to(out, "  gamma        {:.10g} ({}); {} ({} numbers), {} search, budget {}\n", design.gamma,
                 design.gamma_source, design_family_text(o), designs.front().dimension, to_string(o.method), o.budget);
  for (const QDesignSummary& d : designs) {
    fmt::format_to(out,
                   "  rho {:<8g} {} {:.6g} (loop norm {:.6g}, {}); train {:.6f}; held out: K0 {:.6g}, design "
                   "{:.6g} ({:+.3f} %)",
                   d.rho, d.network ? "gamma_Q" : "||Q||_inf", d.q_norm, d.loop_norm, design_certificate(prepared, d),
                   d.train_objective, d.test_error_q0, d.test_error_design, 100 * d.improvement);
    if (o.compare)
      fmt::format_to(out, ", random Q {:.6g} ({:+.3f} %, loop norm {:.4g})", d.test_error_compare,
                     100 * d.compare_improvement, d.compare_loop_norm);
    fmt::format_to(out, "; max ||q'|| {:.3g} rad/s", d.test_max_speed);
    if (d.test_above_v_max > 0)
      fmt::format_to(out,
                     " ({} held-out runs above v_max = {:g}: outside the bounds' region, which the certificate "
                     "assumes)",
                     d.test_above_v_max, o.v_max);
    if (d.test_unstable > 0) fmt::format_to(out, "; {} held-out runs not stable", d.test_unstable);
    fmt::format_to(out, "; {} evaluations, {:.1f} s\n", d.evaluations, d.seconds);
  }
  if (!request.out_q.empty() && run.sweep.chosen)
    fmt::format_to(out, "  wrote        {} (rho {})\n", request.out_q, format_number(designs[*run.sweep.chosen].rho));
  if (!request.out.empty()) fmt::format_to(out, "  wrote        {}\n", request.out);
  if (!request.plot.empty()) fmt::format_to(out, "  wrote        {}\n", request.plot);
  return text;
}

}  // namespace dyra
