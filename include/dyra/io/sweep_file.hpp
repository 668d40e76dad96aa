#pragma once
// A sweep over a config's [[sweep.axis]] grid into a tidy CSV, in one call: resumable (an
// interrupted or killed run continues where its file ends), and spread over MPI ranks when the
// process was started by mpirun/srun, with the same bytes out for any rank or thread count.
// Every rank calls it; rank 0 owns the file.

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include "dyra/io/config.hpp"
#include "dyra/search/sweep.hpp"

namespace dyra {

struct SweepProgress {
  std::size_t finished = 0, todo = 0;  // new points done, of those this run computes
  std::uint64_t samples = 0;           // samples checked by them
  double elapsed_seconds = 0.0;
};

struct SweepFileOptions {
  std::string out;                            // the CSV (required)
  bool resume = false;                        // continue an existing `out` (same config and grid)
  const std::atomic<bool>* cancel = nullptr;  // set to stop after the current point's sample
  // On rank 0, after each new point is written, in grid order: the point and the progress so far.
  std::function<void(const SweepPointResult&, const SweepProgress&)> on_point;
};

struct SweepFileSummary {
  bool complete = false;         // false: cancelled; `out` is complete up to the points written
  std::size_t points = 0;        // in the grid
  std::size_t already_done = 0;  // found in the file on resume
  std::size_t new_points = 0;    // written by this run
  int ranks = 1;
  double seconds = 0.0;
};

// Throws ConfigError for a config without axes, a point whose model is invalid (before anything is
// written), an existing `out` without `resume`, and a file to resume that is not this sweep's. Under
// MPI a failure of the writing rank ends every rank (Cluster::abort, exit status 2).
SweepFileSummary run_sweep_file(const Config& config, const SweepFileOptions& options);

// The byte form of one point's result (every packed field, doubles bit-exact), as the ranks send it.
std::vector<std::uint64_t> pack_sweep_point(const SweepPointResult& result);
SweepPointResult unpack_sweep_point(const std::vector<std::uint64_t>& words);

}  // namespace dyra
