// dyra's H-infinity norm against SLICOT AB13DD on the same random stable systems, side by side.
//   build/bench/compare_slicot [--systems-per-size N] [--json FILE]
// Prints, per state count, the max relative difference between the two at tolerance 1e-8, each one's
// max relative error against a tolerance-1e-13 reference, and the time per system of each.

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <vector>

#include "dyra/core/hinf.hpp"
#include "random_systems.hpp"
#include "slicot_oracle.hpp"

int main(int argc, char** argv) {
  int per_size = 2500;
  std::string json_path;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--systems-per-size") && i + 1 < argc)
      per_size = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--json") && i + 1 < argc)
      json_path = argv[++i];
    else {
      std::fprintf(stderr, "usage: compare_slicot [--systems-per-size N] [--json FILE]\n");
      return 2;
    }
  }
  using clock = std::chrono::steady_clock;
  nlohmann::json rows = nlohmann::json::array();
  fmt::print("{:>6} {:>8} {:>13} {:>13} {:>13} {:>12} {:>13} {:>8}\n", "states", "systems", "dyra-AB13DD", "dyra err",
             "AB13DD err", "dyra us/sys", "AB13DD us/sys", "speedup");
  int total = 0;
  for (int n : {8, 12, 24, 48}) {
    std::mt19937_64 rng(1000 + n);
    std::uniform_int_distribution<int> ports(1, 4);
    std::vector<dyra::StateSpace> systems;
    for (int k = 0; k < per_size; ++k)
      systems.push_back(dyra::oracle::random_stable_system(rng, n, ports(rng), ports(rng), k % 3 == 0));
    dyra::HinfSolver solver;  // default tolerance 1e-8
    std::vector<double> ours(systems.size()), theirs(systems.size());
    // The two alternate in blocks of systems, so that a slow spell of the machine (a shared core, a
    // frequency change) falls on both and the ratio stays the machine's-speed-free figure it claims.
    constexpr std::size_t kBlock = 20;
    clock::duration ours_time{}, theirs_time{};
    for (std::size_t first = 0; first < systems.size(); first += kBlock) {
      const std::size_t last = std::min(systems.size(), first + kBlock);
      auto t0 = clock::now();
      for (std::size_t k = first; k < last; ++k) ours[k] = solver.norm(systems[k]).value;
      auto t1 = clock::now();
      for (std::size_t k = first; k < last; ++k) {
        const auto r = dyra::oracle::slicot_hinf_norm(systems[k], 1e-8);  // same tolerance
        if (r.info != 0) {
          std::fprintf(stderr, "AB13DD failed (info %d) on system %zu of size %d\n", r.info, k, n);
          return 1;
        }
        theirs[k] = r.value;
      }
      auto t2 = clock::now();
      ours_time += t1 - t0;
      theirs_time += t2 - t1;
    }
    // Accuracy against a tight reference, untimed: the larger of AB13DD and dyra at tolerance 1e-13
    // (both return attained gains, so the larger is the better; AB13DD alone at 1e-13 was seen to
    // miss a peak that both find at 1e-8).
    dyra::HinfOptions tight;
    tight.tolerance = 1e-13;
    dyra::HinfSolver tight_solver(tight);
    double worst = 0.0, ours_err = 0.0, theirs_err = 0.0;
    for (std::size_t k = 0; k < systems.size(); ++k) {
      const double truth =
          std::max(dyra::oracle::slicot_hinf_norm(systems[k], 1e-13).value, tight_solver.norm(systems[k]).value);
      worst = std::max(worst, std::abs(ours[k] - theirs[k]) / theirs[k]);
      ours_err = std::max(ours_err, std::abs(ours[k] - truth) / truth);
      theirs_err = std::max(theirs_err, std::abs(theirs[k] - truth) / truth);
    }
    const double us_ours = std::chrono::duration<double, std::micro>(ours_time).count() / per_size;
    const double us_theirs = std::chrono::duration<double, std::micro>(theirs_time).count() / per_size;
    fmt::print("{:>6} {:>8} {:>13.3g} {:>13.3g} {:>13.3g} {:>12.1f} {:>13.1f} {:>7.2f}x\n", n, per_size, worst,
               ours_err, theirs_err, us_ours, us_theirs, us_theirs / us_ours);
    rows.push_back({{"states", n},
                    {"systems", per_size},
                    {"max_relative_difference", worst},
                    {"dyra_max_relative_error", ours_err},
                    {"ab13dd_max_relative_error", theirs_err},
                    {"dyra_us_per_system", us_ours},
                    {"ab13dd_us_per_system", us_theirs},
                    {"speedup", us_theirs / us_ours}});
    total += per_size;
  }
  fmt::print("{} systems in all\n", total);
  if (!json_path.empty()) std::ofstream(json_path) << rows.dump(2) << "\n";
  return 0;
}
