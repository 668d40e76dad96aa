#pragma once
// PNG plots of sweep CSVs through gnuplot: a line plot (log y, unstable points as x) for one axis,
// a heatmap (log colour scale, unstable cells marked) for two.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dyra/core/fwd.hpp"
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

// dyra simulate --plot: the joint errors and the inner-loop torques against time, one line per joint.
struct SimulationPlot {
  std::string title;
  Matrix series;  // SimulationSummary::series
  int dof = 0;
  // With a gain tank: rows t, ||s||, the tank level E (two more panels); empty otherwise.
  Matrix tank;
};
void plot_simulation(const SimulationPlot& data, const std::string& png);

// The Figure 9 study: (A) the error norm of every run against its loop norm ||Q||_inf gamma, log-log,
// with the K_R border (loop norm 1), the Q = 0 error and unstable runs as x on the top edge;
// (B) the lower-left region magnified, as the error relative to K0 at the same payload.
struct QStudyPlot {
  std::string title, gamma_label;
  struct Point {
    double loop_norm, error_l2, relative;
    bool stable;
  };
  std::vector<Point> points;
  double nominal_error = 0.0;
  double magnify_loop_norm = 5.0;  // panel B: loop norms up to this
};
void plot_q_study(const QStudyPlot& data, const std::string& png);

// dyra design with several rho: the held-out improvement over K0 against the norm allowed,
// ||Q||_inf <= rho / gamma (log x), with the certified border 1 / gamma of each gamma named.
struct DesignParetoPlot {
  std::string title;
  struct Point {
    double q_norm_limit, improvement;  // improvement as a fraction (0.1: 10 % less error than K0)
    bool certified;
  };
  std::vector<Point> points;
  struct Border {
    double gamma;
    std::string label;
  };
  std::vector<Border> borders;
  std::optional<std::pair<double, double>> compare;  // (||Q||_inf, improvement) of the comparison Q
};
void plot_design_pareto(const DesignParetoPlot& data, const std::string& png);

// "alpha_M" -> a gnuplot axis label with symbol and units.
std::string axis_label(const std::string& column);

}  // namespace dyra
