// dyra table: Algorithm 1 (and with --bracket the bracket) for several configs, as a table and a CSV.

#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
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
#include "dyra/io/table_csv.hpp"
#include "dyra/mpi/distributed.hpp"
#include "dyra/search/bracket.hpp"

namespace dyra::cli {

// One row per config: Algorithm 1, and with `bracket` also gamma_lower, gamma_upper and the certified
// ||Q|| bound (dyra::bracket_gamma). Algorithm 1's columns are the same either way.
int run_table(const std::vector<std::string>& configs, const std::vector<std::string>& overrides,
              const SamplingRequest& options, bool bracket, const std::string& out, bool force) {
  dyra::check_output_path("--out", out, force, configs);
  std::vector<TableEntry> entries;
  auto gamma_text = [](double g) { return std::isinf(g) ? std::string("inf") : fmt::format("{:.6g}", g); };
  if (bracket)
    fmt::print("{:<6} {:>8} {:>8} {:>12} {:>12} {:>12} {:>9} {:>12} {:>12} {:>8}\n", "inner", "alpha_M", "alpha_Psi",
               "gamma_lower", "gamma_hat", "gamma_upper", "unstable", "||Q||< cert", "||Q||< p,d", "seconds");
  else
    fmt::print("{:<6} {:>8} {:>8} {:>14} {:>9} {:>14} {:>8}\n", "inner", "alpha_M", "alpha_Psi", "gamma_hat",
               "unstable", "||Q||_inf <", "seconds");
  std::fflush(stdout);
  for (const std::string& path : configs) {
    CommonOptions common{path, overrides, false};
    const dyra::Config config = load(common, &options);
    config.require_manipulator("dyra table (its columns are alpha_M and alpha_Psi)");
    const dyra::DualYoulaModel model = config.make_model();
    dyra::BracketSummary b;
    dyra::MonteCarloSummary s;
    double seconds = 0.0;
    if (bracket) {
      dyra::BracketOptions bracket_options;
      bracket_options.monte_carlo = config.monte_carlo;
      bracket_options.refine.threads = options.threads;
      b = dyra::bracket_gamma(model, config.bounds, bracket_options);
      s = b.refine.monte_carlo;
      seconds = b.seconds;
      fmt::print("{:<6} {:>8} {:>8} {:>12} {:>12} {:>12} {:>9} {:>12} {:>12} {:>8.2f}\n", label(config),
                 s.bounds.alpha_M(), s.bounds.alpha_Psi(), gamma_text(b.gamma_lower), gamma_text(s.gamma_hat),
                 gamma_text(b.gamma_upper), s.unstable, fmt::format("{:.6g}", b.q_bound_certified),
                 fmt::format("{:.6g}", s.q_bound), seconds);
    } else {
      s = dyra::run_monte_carlo(model, config.bounds, config.monte_carlo);
      seconds = s.seconds;
      fmt::print("{:<6} {:>8} {:>8} {:>14} {:>9} {:>14} {:>8.2f}\n", label(config), s.bounds.alpha_M(),
                 s.bounds.alpha_Psi(), gamma_text(s.gamma_hat), s.unstable, fmt::format("{:.6g}", s.q_bound), seconds);
    }
    std::fflush(stdout);
    entries.push_back({config, s, bracket, b, seconds});
  }
  if (!out.empty()) dyra::write_file_atomically(out, table_csv(entries, dyra::utc_timestamp()));
  return 0;
}

}  // namespace dyra::cli
