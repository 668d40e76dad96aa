// dyra's H-infinity norm on the hard regime (tests/random_systems.hpp: lightly_damped_system) against
// SLICOT AB13DD and the best gain the dense oracle attains.
//   build/bench/hinf_hard [--systems N] [--seed S] [--json FILE]
// Prints how often each is more than 1e-6 from the best gain the oracle attains, the worst relative shortfall
// of each, the cases where dyra is below 1e-6 and less accurate than AB13DD, and dyra's statuses.

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "dyra/core/hinf.hpp"
#include "random_systems.hpp"
#include "slicot_oracle.hpp"

int main(int argc, char** argv) {
  int count = 2000;
  std::uint64_t seed = 19;
  std::string json_path;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--systems") && i + 1 < argc)
      count = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc)
      seed = std::strtoull(argv[++i], nullptr, 10);
    else if (!std::strcmp(argv[i], "--json") && i + 1 < argc)
      json_path = argv[++i];
    else {
      std::fprintf(stderr, "usage: hinf_hard [--systems N] [--seed S] [--json FILE]\n");
      return 2;
    }
  }
  std::mt19937_64 rng(seed);
  dyra::HinfSolver solver;
  int below_dyra = 0, below_slicot = 0, worse_than_slicot = 0, unstable = 0, marginal = 0, failed = 0,
      slicot_failed = 0;
  double worst_dyra = 0.0, worst_slicot = 0.0, dyra_seconds = 0.0, honest_dyra = 0.0;
  nlohmann::json cases = nlohmann::json::array();
  for (int k = 0; k < count; ++k) {
    const dyra::StateSpace sys = dyra::oracle::lightly_damped_system(rng, k);
    const auto t0 = std::chrono::steady_clock::now();
    const dyra::HinfSummary ours = solver.norm(sys);
    dyra_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto theirs = dyra::oracle::slicot_hinf_norm(sys, 1e-10);
    if (theirs.info != 0) ++slicot_failed;
    if (ours.status == dyra::HinfStatus::kUnstable || ours.status == dyra::HinfStatus::kMarginal) {
      ++(ours.status == dyra::HinfStatus::kMarginal ? marginal : unstable);
      continue;
    }
    if (ours.status == dyra::HinfStatus::kFailed) ++failed;
    double best = dyra::oracle::best_attained_gain(sys, {ours.peak_frequency, theirs.frequency});
    // The reference is the oracle's gains only: dyra's and AB13DD's values are double evaluations,
    // which near a lightly damped pole of a non-normal A can be off by 1e-5 themselves.
    honest_dyra =
        std::max(honest_dyra, std::abs(ours.value - dyra::oracle::accurate_gain(sys, ours.peak_frequency)) / best);
    const double e_dyra = std::abs(best - ours.value) / best;
    const double e_slicot = theirs.info == 0 ? std::abs(best - theirs.value) / best : 1.0;
    worst_dyra = std::max(worst_dyra, e_dyra);
    worst_slicot = std::max(worst_slicot, e_slicot);
    below_dyra += e_dyra > 1e-6;
    below_slicot += e_slicot > 1e-6;
    if (e_dyra > 1e-6 && e_dyra > e_slicot) {
      ++worse_than_slicot;
      cases.push_back({{"index", k},
                       {"best", best},
                       {"dyra", ours.value},
                       {"ab13dd", theirs.value},
                       {"dyra_frequency", ours.peak_frequency},
                       {"ab13dd_frequency", theirs.frequency}});
    }
  }
  fmt::print("{} systems (seed {}): dyra unstable {}, marginal {}, failed {}; AB13DD failed {}\n", count, seed,
             unstable, marginal, failed, slicot_failed);
  fmt::print("  more than 1e-6 from the best gain the oracle attains: dyra {}, AB13DD (tol 1e-10) {}\n", below_dyra,
             below_slicot);
  fmt::print("  worst relative shortfall: dyra {:.3g}, AB13DD {:.3g}\n", worst_dyra, worst_slicot);
  fmt::print("  dyra more than 1e-6 below and less accurate than AB13DD: {}\n", worse_than_slicot);
  fmt::print("  dyra's value against the oracle's gain at dyra's own peak frequency: up to {:.3g} relative\n",
             honest_dyra);
  fmt::print("  dyra time {:.1f} us per system\n", 1e6 * dyra_seconds / count);
  if (!json_path.empty()) {
    nlohmann::json j = {{"systems", count},
                        {"seed", seed},
                        {"dyra_unstable", unstable},
                        {"dyra_failed", failed},
                        {"below_dyra", below_dyra},
                        {"below_ab13dd", below_slicot},
                        {"worst_dyra", worst_dyra},
                        {"worst_ab13dd", worst_slicot},
                        {"worse_than_ab13dd", worse_than_slicot},
                        {"cases", cases}};
    std::ofstream(json_path) << j.dump(1) << "\n";
  }
  return 0;
}
