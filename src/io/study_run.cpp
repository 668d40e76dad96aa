// dyra qstudy's options, its whole run with the checkpoint, and its text, for both front ends.

#include <fmt/format.h>

#include <filesystem>
#include <iterator>
#include <memory>

#include "dyra/io/checkpoint_file.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/io/plot.hpp"
#include "dyra/io/study_setup.hpp"

namespace dyra {

std::vector<BoundOption> bind_study_request(StudyRequest& request) {
  using R = StudyRequest;
  static const RequestOptions<R> options = {
      {{.flag = "--config",
        .keyword = "path",
        .help = "study TOML ([study], [scenario]; e.g. configs/fig9.toml)",
        .required = true},
       &R::config},
      {{.flag = "--out", .keyword = "out", .help = "tidy CSV, one row per run"}, &R::out},
      {{.flag = "--plot", .keyword = "plot", .help = "PNG: error norm against loop norm, and the magnified panel"},
       &R::plot},
      {{.flag = "--best-q", .keyword = "best_q", .help = "write the best Q inside K_R as a Q file"}, &R::best_q},
      {{.flag = "--threads",
        .keyword = "threads",
        .help = "worker threads (0: all cores)",
        .min = 0,
        .max = kMaxThreads},
       &R::threads},
      {{.flag = "--force", .keyword = "force", .help = "replace existing output files"}, &R::force},
      {{.flag = "--resume",
        .keyword = "resume",
        .help = "continue an interrupted study from its --out file's .partial"},
       &R::resume},
  };
  return bind_options(request, options);
}

StudyRun run_study_request(const StudyRequest& request, OptionSpelling spelling,
                           const std::function<void(std::size_t, std::size_t)>& progress,
                           const std::atomic<bool>* cancel) {
  StudyRequest named = request;
  const std::vector<BoundOption> bound = bind_study_request(named);
  check_options(bound, spelling);
  StudyFile file = load_study_file(request.config);
  const std::vector<std::string> inputs = study_inputs(request.config, file);
  const std::vector<OutputPath> outputs = {{option_name(bound, &named.out, spelling), request.out},
                                           {option_name(bound, &named.plot, spelling), request.plot},
                                           {option_name(bound, &named.best_q, spelling), request.best_q}};
  check_output_paths(outputs, request.force, inputs);
  StudyRun run;
  run.prepared.emplace(prepare_study(request.config, std::move(file), request.threads));
  check_outputs_not_read(outputs);
  PreparedStudy& prepared = *run.prepared;
  StudyFile& study = prepared.file;
  study.options.progress = progress;
  study.options.cancel = cancel;
  run.partial = request.out.empty() ? std::string() : request.out + ".partial";
  std::vector<QStudyRun> completed;
  std::unique_ptr<SweepCsvAppender> appender;
  if (!run.partial.empty()) {
    appender = open_checkpoint(run.partial, "study", study_partial_signature(prepared), q_study_columns(),
                               request.resume, [&] {
                                 const QStudyPartial previous = read_study_checkpoint(prepared, run.partial);
                                 completed = previous.runs;
                                 return previous.valid_bytes;
                               });
    study.options.on_run = [&](const QStudyRun& r) { appender->append(q_study_row(r, study.options.v_max)); };
  }
  run.summary = run_q_study(prepared.model, prepared.scenario, study.options, completed);
  study.options.progress = nullptr;  // the caller's, which may not outlive the run
  study.options.on_run = nullptr;
  study.options.cancel = nullptr;
  const QStudySummary& s = run.summary;
  if (!s.complete) return run;
  if (!request.out.empty()) {
    write_file_atomically(request.out, study_csv(prepared, s, utc_timestamp()));
    appender.reset();
    std::filesystem::remove(run.partial);
  }
  if (!request.best_q.empty() && s.facts.inside > s.facts.inside_unstable)
    write_file_atomically(request.best_q, study_best_q_text(prepared, s));
  if (!request.plot.empty()) {
    QStudyPlot plot;
    plot.title = study.name;
    plot.gamma_label = study.gamma_source == "given"
                           ? fmt::format("{:.4g}", study.gamma)
                           : fmt::format("γ_{{{}}} = {:.4g}", study.gamma_source, study.gamma);
    plot.nominal_error = s.nominal_error_l2;
    for (const QStudyRun& r : s.runs)
      plot.points.push_back({r.loop_norm, r.error_l2, r.error_l2 / r.error_l2_q0, r.stable()});
    plot_q_study(plot, request.plot);
  }
  return run;
}

std::string study_text(const StudyRequest& request, const StudyRun& run) {
  std::string text;
  const auto out = std::back_inserter(text);
  const StudyFile& study = run.prepared->file;
  const QStudySummary& s = run.summary;
  const QStudyFacts& f = s.facts;
  fmt::format_to(out, "dyra qstudy  {}\n", study.name);
  fmt::format_to(out, "  gamma         {:.10g} ({}); {} runs, {} threads, {:.1f} s\n", study.gamma, study.gamma_source,
                 s.runs.size(), s.threads, s.seconds);
  fmt::format_to(out, "  K0 (Q = 0)    error_l2 {:.6g} at the nominal payload {} kg\n", s.nominal_error_l2,
                 s.nominal_payload);
  fmt::format_to(out,
                 "  inside K_R    {} runs: {} unstable, {} worse than Q = 0 (worst +{:.3g} %), best improvement "
                 "{:.3g} %\n",
                 f.inside, f.inside_unstable, f.inside_worse, 100 * f.inside_worst_increase,
                 100 * f.inside_best_improvement);
  fmt::format_to(out, "  outside K_R   {} runs: {} unstable, {} better than Q = 0\n", f.outside, f.outside_unstable,
                 f.outside_better);
  fmt::format_to(out, "  instability   from loop norm {:.4g}\n", f.first_unstable_loop_norm);
  if (!request.out.empty()) fmt::format_to(out, "  wrote         {}\n", request.out);
  return text;
}

}  // namespace dyra
