#pragma once
// PNG plots of sweep CSVs through gnuplot: a line plot (log y, unstable points as x) for one axis,
// a heatmap (log colour scale, unstable cells marked) for two.

#include <string>
#include <utility>
#include <vector>

#include "dyra/io/sweep_csv.hpp"

namespace dyra {

struct PlotOptions {
  std::string title;  // default: the config's name and path from the CSV header
  int width = 1000, height = 750;
};

// Writes `png` (atomically). Throws ConfigError for a table it cannot draw (no rows, more than two
// axes) and std::runtime_error when gnuplot is missing or fails.
void plot_sweep(const SweepTable& table, const std::string& png, const PlotOptions& options = {});

// dyra bounds --plot: the largest ||n_tilde|| (or ||M^-1 n_tilde||) found per ||x|| bin and the
// affine bounds alpha0 + alpha1 ||x||.
struct AffineBoundPlot {
  struct Line {
    double alpha0, alpha1;
    std::string label;
  };
  std::string title, x_label, y_label;
  std::vector<std::pair<double, double>> envelope;
  std::vector<Line> lines;
};
void plot_affine_bound(const AffineBoundPlot& data, const std::string& png);

// "alpha_M" -> a gnuplot axis label with symbol and units.
std::string axis_label(const std::string& column);

}  // namespace dyra
