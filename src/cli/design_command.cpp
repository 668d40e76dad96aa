// dyra design: the best Q found inside the certified set for the nonlinear loop's tracking error,
// held-out payloads compared with K0 and a random Q, the Q file, and with several rho the Pareto
// table and plot.

#include <fmt/format.h>

#include <chrono>
#include <cstdio>

#include "common.hpp"
#include "dyra/io/design_setup.hpp"
#include "interrupt.hpp"

namespace dyra::cli {

int run_design(const DesignRequest& request, const ProgressFlags& flags) {
  const bool show = show_progress(flags.progress, flags.quiet, flags.json);
  auto start = std::chrono::steady_clock::now();
  std::size_t current = 0;
  const auto progress = [&](const PreparedDesign& prepared, std::size_t k, int done, int budget, double best) {
    if (!show) return;
    if (k != current) {
      std::fprintf(stderr, "\n");
      current = k;
      start = std::chrono::steady_clock::now();
    }
    const std::vector<double>& rho = prepared.file.rho;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "\r  rho %g (%zu/%zu): %d/%d evaluations  best %.6f  elapsed %.0f s  ETA %.0f s   ", rho[k],
                 k + 1, rho.size(), done, budget, best, elapsed, elapsed / done * (budget - done));
    std::fflush(stderr);
  };
  const InterruptFlag interrupt;
  const DesignRun run = run_design_request(request, OptionSpelling::kFlag, progress, interrupt.cancel());
  if (show) std::fprintf(stderr, "\n");
  if (!run.sweep.complete) {
    const QDesignSummary& last = run.sweep.designs.back();
    if (run.partial.empty())
      std::fprintf(stderr,
                   "dyra design: interrupted at rho %g after %d evaluations; nothing written (without --out or "
                   "--out-q there is no checkpoint)\n",
                   last.rho, last.evaluations);
    else
      std::fprintf(stderr,
                   "dyra design: interrupted at rho %g after %d evaluations, kept in %s; continue with --resume\n",
                   last.rho, last.evaluations, run.partial.c_str());
    return 130;
  }
  if (flags.json)
    print_json(design_sweep_report(*run.prepared, run.sweep));
  else
    fmt::print("{}", design_text(request, run));
  std::fflush(stdout);
  check_design_q_written(request, run, OptionSpelling::kFlag);
  return 0;
}

}  // namespace dyra::cli
