// dyra qstudy: the Figure 9 study (random stable Q over loop-norm thresholds, nonlinear closed-loop
// simulations), its tidy CSV, the plot, the paper's facts counted, and the best Q inside K_R as a file.

#include <fmt/format.h>

#include <chrono>

#include "common.hpp"
#include "dyra/io/study_setup.hpp"
#include "interrupt.hpp"

namespace dyra::cli {

int run_study(const StudyRequest& request, const ProgressFlags& flags) {
  const bool show = show_progress(flags.progress, flags.quiet, flags.json);
  const auto start = std::chrono::steady_clock::now();
  const auto progress = [&](std::size_t done, std::size_t total) {
    if (!show) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "\r  %zu/%zu runs  elapsed %.0f s  ETA %.0f s   ", done, total, elapsed,
                 elapsed / done * (total - done));
    std::fflush(stderr);
  };
  const InterruptFlag interrupt;
  const StudyRun run = run_study_request(request, OptionSpelling::kFlag, progress, interrupt.cancel());
  if (show) std::fprintf(stderr, "\n");
  const QStudySummary& s = run.summary;
  if (!s.complete) {
    const std::size_t total = run.prepared->file.options.runs();
    if (run.partial.empty())
      std::fprintf(stderr,
                   "dyra qstudy: interrupted after %zu of %zu runs; nothing written (without --out there is "
                   "no checkpoint)\n",
                   s.runs.size(), total);
    else
      std::fprintf(stderr, "dyra qstudy: interrupted after %zu of %zu runs, kept in %s; continue with --resume\n",
                   s.runs.size(), total, run.partial.c_str());
    return 130;
  }
  if (flags.json)
    print_json(report_of(study_report(*run.prepared, s)));
  else
    fmt::print("{}", study_text(request, run));
  return 0;
}

}  // namespace dyra::cli
