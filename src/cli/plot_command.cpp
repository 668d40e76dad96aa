// dyra plot: the PNG of a sweep CSV.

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
#include "dyra/mpi/distributed.hpp"
#include "dyra/search/bracket.hpp"

namespace dyra::cli {

int run_plot(const std::string& csv, const std::string& png, const std::string& title, bool force) {
  dyra::check_output_path("--out", png, force, {csv});
  const dyra::SweepTable table = dyra::read_sweep_table(csv);
  dyra::PlotOptions options;
  options.title = title;
  dyra::plot_sweep(table, png, options);
  fmt::print("dyra plot: wrote {} ({} points)\n", png, table.gamma_hat.size());
  return 0;
}

}  // namespace dyra::cli
