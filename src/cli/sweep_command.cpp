// dyra sweep: the config's [[sweep.axis]] grid into a tidy CSV (resumable, distributed), with progress.

#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "common.hpp"
#include "dyra/core/dual_youla.hpp"
#include "dyra/core/hinf.hpp"
#include "dyra/core/montecarlo.hpp"
#include "dyra/core/version.hpp"
#include "dyra/io/config.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/delta_file.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/io/plot.hpp"
#include "dyra/io/sweep_csv.hpp"
#include "dyra/io/sweep_file.hpp"
#include "dyra/mpi/distributed.hpp"
#include "dyra/search/bracket.hpp"
#include "interrupt.hpp"

namespace dyra::cli {

int run_sweep(const CommonOptions& common, const SamplingRequest& options, const SweepCliOptions& cli) {
  const dyra::Config config = load(common, &options);
  dyra::SweepFileOptions sweep;
  sweep.out = cli.out.empty() ? "sweep.csv" : cli.out;
  sweep.resume = cli.resume;
  const InterruptFlag interrupt;
  sweep.cancel = interrupt.cancel();
  // The directory and "never onto an input" only: an existing output is --resume's to decide.
  dyra::check_output_path("--out", sweep.out, /*force=*/true, {common.config});
  const bool show = dyra::Cluster::rank() == 0 && show_progress(cli.progress, cli.quiet, false);
  if (show)
    sweep.on_point = [](const dyra::SweepPointResult&, const dyra::SweepProgress& p) {
      const double eta = p.elapsed_seconds / p.finished * (p.todo - p.finished);
      std::fprintf(stderr, "\r  %zu/%zu points  %.0f samples/s  elapsed %s  ETA %s   ", p.finished, p.todo,
                   p.samples / std::max(p.elapsed_seconds, 1e-9), duration_text(p.elapsed_seconds).c_str(),
                   duration_text(eta).c_str());
      std::fflush(stderr);
    };
  const dyra::SweepFileSummary s = dyra::run_sweep_file(config, sweep);
  if (dyra::Cluster::rank() != 0) return s.complete ? 0 : 130;
  if (show) std::fprintf(stderr, "\n");
  if (!s.complete) {
    std::fprintf(stderr,
                 "dyra sweep: interrupted after %zu new points; %s is complete up to them. Resume with --resume.\n",
                 s.new_points, sweep.out.c_str());
    return 130;
  }
  if (!cli.quiet)
    fmt::print("dyra sweep: {} points in {} ({} new{})\n", s.points, sweep.out, s.new_points,
               s.ranks > 1 ? fmt::format(", {} ranks", s.ranks) : "");
  return 0;
}

}  // namespace dyra::cli
