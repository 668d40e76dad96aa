#pragma once
// Process-level parallelism over MPI (one process per rank, each with its own thread pool), with
// results identical to a single process. Without MPI (DYRA_WITH_MPI off, or a process not started
// by mpirun/srun) everything here runs as one rank.

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dyra/core/montecarlo.hpp"

namespace dyra {

class Cluster {
 public:
  // Starts MPI when this build has it and the process was launched by an MPI starter (mpirun,
  // mpiexec, srun with PMI/PMIx); otherwise the cluster is this one process. Call once, early.
  static void init(int* argc, char*** argv);
  static void finalize();
  static int rank();
  static int size();
  static bool distributed() { return size() > 1; }
  static bool compiled_with_mpi();
  // Rank 0's `bytes` on every rank (a no-op on one rank).
  static void broadcast(std::string& bytes);
  // Ends every rank with `code` (MPI_Abort), after printing `message` (if any) on this one.
  [[noreturn]] static void abort(const std::string& message, int code);
};

// Algorithm 1 with the samples split into contiguous ranges, one per rank; every rank must call it.
// Rank 0 returns the merged summary (equal to run_monte_carlo's in every result), the other ranks
// their own part.
MonteCarloSummary run_monte_carlo_distributed(const DualYoulaModel& model, const UncertaintyBounds& bounds,
                                              const MonteCarloOptions& options);

// Work items handed out dynamically. Every rank calls it with the same `todo` list (ascending).
//  - compute(item) runs on some rank (rank 0 included, in a thread beside the dispatcher) and returns
//    the item's result as bytes (any, NULs included); an empty result means "cancelled".
//  - deliver(item, bytes) runs on rank 0 only, in ascending item order.
// Returns false when `cancel` fired (the items delivered so far are complete and in order).
bool run_items_distributed(const std::vector<std::size_t>& todo, const std::function<std::string(std::size_t)>& compute,
                           const std::function<void(std::size_t, const std::string&)>& deliver,
                           const std::atomic<bool>* cancel);

// The byte form of a Monte Carlo summary part (doubles bit-exact), for the reduction.
std::vector<std::uint64_t> pack_summary(const MonteCarloSummary& summary);
MonteCarloSummary unpack_summary(const std::vector<std::uint64_t>& words, const MonteCarloSummary& shape);

}  // namespace dyra
