#include "dyra/io/plot.hpp"

#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>

namespace dyra {

std::string axis_label(const std::string& column) {
  if (column == "alpha_M") return "{/Symbol a}_M  (bound on ||{/Symbol D}_M||_2, dimensionless)";
  if (column == "alpha_Psi") return "{/Symbol a}_{/Symbol Y}  (bound on ||{/Symbol D}_{/Symbol Y}||_2)";
  if (column == "Kp") return "K_p  (1/s^2)";
  if (column == "Kd") return "K_d  (1/s)";
  return column;
}

namespace {
// Cell edges around sorted distinct values: midpoints (geometric ones on a log axis).
std::map<double, std::pair<double, double>> cell_edges(std::vector<double> values, bool logarithmic) {
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  std::map<double, std::pair<double, double>> edges;
  auto mid = [&](double a, double b) { return logarithmic ? std::sqrt(a * b) : 0.5 * (a + b); };
  for (std::size_t i = 0; i < values.size(); ++i) {
    double lo, hi;
    if (values.size() == 1) {
      lo = logarithmic ? values[0] / 1.1 : values[0] - 0.5;
      hi = logarithmic ? values[0] * 1.1 : values[0] + 0.5;
    } else {
      lo = i > 0 ? mid(values[i - 1], values[i])
                 : (logarithmic ? values[0] * values[0] / mid(values[0], values[1])
                                : 2 * values[0] - mid(values[0], values[1]));
      hi = i + 1 < values.size() ? mid(values[i], values[i + 1])
                                 : (logarithmic ? values[i] * values[i] / mid(values[i - 1], values[i])
                                                : 2 * values[i] - mid(values[i - 1], values[i]));
    }
    edges[values[i]] = {lo, hi};
  }
  return edges;
}

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}
// Enhanced text would read "fig8_aid" as a subscript: escape the user's text.
std::string escape_enhanced(const std::string& text) {
  std::string out;
  for (char ch : text) {
    if (ch == '_' || ch == '^' || ch == '{' || ch == '}' || ch == '@' || ch == '&' || ch == '~') out += "\\";
    out += ch;
  }
  return out;
}

// Runs `script` (which writes tmp_png), removes the scratch `dir`, renames tmp_png onto png.
void run_gnuplot(const std::string& script, const std::filesystem::path& dir, const std::string& tmp_png,
                 const std::string& png) {
  const std::string script_path = (dir / "plot.gp").string();
  std::ofstream(script_path) << script;
  const std::string command = fmt::format("gnuplot {} 2>{}", quote(script_path), quote((dir / "gnuplot.err").string()));
  const int status = std::system(command.c_str());
  std::string err;
  {
    std::ifstream e(dir / "gnuplot.err");
    std::getline(e, err, '\0');
  }
  std::filesystem::remove_all(dir);
  if (status != 0 || !std::filesystem::exists(tmp_png)) {
    std::filesystem::remove(tmp_png);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127)
      throw std::runtime_error("plot: gnuplot not found; install gnuplot-nox (./run.sh does)");
    while (!err.empty() && std::isspace(static_cast<unsigned char>(err.back()))) err.pop_back();
    const std::string how = WIFEXITED(status)     ? fmt::format("exit status {}", WEXITSTATUS(status))
                            : WIFSIGNALED(status) ? fmt::format("killed by signal {}", WTERMSIG(status))
                                                  : fmt::format("status {}", status);
    throw std::runtime_error(fmt::format("plot: gnuplot failed ({}{}): {}", how,
                                         status == 0 ? ", but wrote no PNG" : "",
                                         err.empty() ? std::string("no message on its standard error") : err));
  }
  std::filesystem::rename(tmp_png, png);
}
}  // namespace

void plot_sweep(const SweepTable& t, const std::string& png, const PlotOptions& options) {
  if (t.coordinates.empty()) throw ConfigError("plot: the sweep CSV has no rows yet");
  if (t.axis_names.size() > 2)
    throw ConfigError(fmt::format("plot: {} axes; expected 1 (line plot) or 2 (heatmap)", t.axis_names.size()));
  const auto dir = std::filesystem::temp_directory_path() / fmt::format("dyra_plot_{}", ::getpid());
  std::filesystem::create_directories(dir);
  const std::string finite_path = (dir / "finite.dat").string(), unstable_path = (dir / "unstable.dat").string();
  const std::string missed_path = (dir / "missed.dat").string(), lower_path = (dir / "lower.dat").string();
  const std::string upper_path = (dir / "upper.dat").string(), nan_path = (dir / "nan.dat").string();
  std::ofstream finite(finite_path), unstable(unstable_path), missed(missed_path), lower(lower_path), upper(upper_path),
      not_evaluated(nan_path);
  // gamma_hat = NaN (no sample evaluated to a norm) is neither stable nor unstable: its own class.
  const std::string nan_title = "γ̂_S = NaN (not evaluated)";
  std::size_t n_upper = 0, n_nan = 0;
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  std::size_t n_unstable = 0, n_finite = 0, n_missed = 0, n_lower = 0;
  // Refinement found a destabilizing Delta where every sample was stable.
  auto missed_by_sampling = [&](std::size_t i) {
    return !t.destabilizing.empty() && t.destabilizing[i] && std::isfinite(t.gamma_hat[i]);
  };
  const std::string missed_title = "destabilizing Δ found by refinement, missed by sampling";
  for (double g : t.gamma_hat)
    if (std::isfinite(g) && g > 0) lo = std::min(lo, g), hi = std::max(hi, g);
  if (!(hi > 0)) lo = 1e-3, hi = 1.0;
  if (!(hi > lo)) lo /= 2.0, hi *= 2.0;  // one finite value: gnuplot refuses an empty colour range
  const std::string title = escape_enhanced(options.title.empty() ? t.title : options.title);
  const std::string tmp_png = png + fmt::format(".tmp.{}", ::getpid());
  std::string script = fmt::format(
      "set terminal pngcairo size {},{} enhanced font 'DejaVu Sans,12'\nset output {}\nset title {}\n"
      "set encoding utf8\nset grid\nset key outside top center horizontal\nset offsets graph 0.02, graph 0.02, 0, 0\n",
      options.width, options.height, quote(tmp_png), quote(title + " — worst-case ||S||_∞ (Algorithm 1)"));
  if (t.axis_names.size() == 1) {
    for (std::size_t i = 0; i < t.gamma_hat.size(); ++i) {
      const double x = t.coordinates[i][0], g = t.gamma_hat[i];
      if (!t.gamma_lower.empty() && std::isfinite(t.gamma_lower[i]) && t.gamma_lower[i] > 0) {
        lower << fmt::format("{:.17g} {:.17g}\n", x, t.gamma_lower[i]);
        ++n_lower;
      }
      if (!t.gamma_upper.empty() && std::isfinite(t.gamma_upper[i]) && t.gamma_upper[i] > 0) {
        upper << fmt::format("{:.17g} {:.17g}\n", x, t.gamma_upper[i]);
        ++n_upper;
      }
      if (missed_by_sampling(i)) {
        missed << fmt::format("{:.17g} {:.17g}\n", x, hi * 3.0);
        ++n_missed;
      }
      if (std::isfinite(g) && g > 0) {
        finite << fmt::format("{:.17g} {:.17g}\n", x, g);
        ++n_finite;
      } else if (std::isinf(g)) {
        unstable << fmt::format("{:.17g} {:.17g}\n", x, hi * 3.0);
        ++n_unstable;
      } else if (std::isnan(g)) {
        not_evaluated << fmt::format("{:.17g} {:.17g}\n", x, lo / 2.0);
        ++n_nan;
      }
    }
    script += fmt::format("set xlabel {}\nset ylabel {}\nset logscale y\n", quote(axis_label(t.axis_names[0])),
                          quote("γ̂_S  (largest sampled ||S(Δ)||_∞)"));
    if (t.axis_log[0]) script += "set logscale x\n";
    script += fmt::format("set yrange [{:.6g}:{:.6g}]\n", lo / 3.0, hi * 10.0);
    std::vector<std::string> parts;
    if (n_finite)
      parts.push_back(
          fmt::format("{} using 1:2 with linespoints lw 2 pt 7 ps 0.6 title {}", quote(finite_path), quote("γ̂_S")));
    if (n_lower)
      parts.push_back(fmt::format("{} using 1:2 with linespoints lw 2 dt 2 pt 6 ps 0.6 lc rgb '#1b9e77' title {}",
                                  quote(lower_path), quote("γ_{lower} (refined witness)")));
    if (n_upper)
      parts.push_back(fmt::format("{} using 1:2 with linespoints lw 2 dt 4 pt 4 ps 0.6 lc rgb '#d95f02' title {}",
                                  quote(upper_path), quote("γ_{upper} (certified, time-varying Δ too)")));
    if (n_unstable)
      parts.push_back(fmt::format("{} using 1:2 with points pt 2 ps 1.5 lw 2 lc rgb 'red' title {}",
                                  quote(unstable_path), quote("unstable S (x)")));
    if (n_missed)
      parts.push_back(fmt::format("{} using 1:2 with points pt 9 ps 1.5 lc rgb '#7b3294' title {}", quote(missed_path),
                                  quote(missed_title)));
    if (n_nan)
      parts.push_back(fmt::format("{} using 1:2 with points pt 1 ps 1.5 lw 2 lc rgb '#808080' title {}",
                                  quote(nan_path), quote(nan_title + ", bottom edge")));
    script += "plot " + fmt::format("{}", fmt::join(parts, ", ")) + "\n";
  } else {
    std::vector<double> xs, ys;
    for (const auto& c : t.coordinates) xs.push_back(c[0]), ys.push_back(c[1]);
    // The slower axis goes on y, the faster on x, as the grid is stored.
    const auto ex = cell_edges(ys, t.axis_log[1]), ey = cell_edges(xs, t.axis_log[0]);
    for (std::size_t i = 0; i < t.gamma_hat.size(); ++i) {
      const double x = t.coordinates[i][1], y = t.coordinates[i][0], g = t.gamma_hat[i];
      const auto [x0, x1] = ex.at(x);
      const auto [y0, y1] = ey.at(y);
      const std::string cell = fmt::format("{:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}", x, y, x0, x1, y0, y1);
      if (missed_by_sampling(i)) {
        missed << cell << "\n";
        ++n_missed;
      }
      if (std::isfinite(g)) {
        finite << cell << fmt::format(" {:.17g}\n", std::max(g, lo));
        ++n_finite;
      } else if (std::isnan(g)) {
        not_evaluated << cell << "\n";
        ++n_nan;
      } else {
        unstable << cell << "\n";
        ++n_unstable;
      }
    }
    // The certified region's outline: every edge between a certified cell and one that is not (or
    // the grid's border).
    if (!t.gamma_upper.empty()) {
      std::map<std::pair<double, double>, bool> certified_cell;
      for (std::size_t i = 0; i < t.gamma_upper.size(); ++i)
        certified_cell[{t.coordinates[i][1], t.coordinates[i][0]}] = std::isfinite(t.gamma_upper[i]);
      std::vector<double> xs_sorted, ys_sorted;
      for (const auto& [x, edge] : ex) xs_sorted.push_back(x);
      for (const auto& [y, edge] : ey) ys_sorted.push_back(y);
      auto is_certified = [&](std::size_t ix, std::size_t iy) {
        auto it = certified_cell.find({xs_sorted[ix], ys_sorted[iy]});
        return it != certified_cell.end() && it->second;
      };
      for (std::size_t ix = 0; ix < xs_sorted.size(); ++ix) {
        for (std::size_t iy = 0; iy < ys_sorted.size(); ++iy) {
          if (!is_certified(ix, iy)) continue;
          const auto [x0, x1] = ex.at(xs_sorted[ix]);
          const auto [y0, y1] = ey.at(ys_sorted[iy]);
          auto segment = [&](double ax, double ay, double bx, double by) {
            upper << fmt::format("{:.17g} {:.17g}\n{:.17g} {:.17g}\n\n", ax, ay, bx, by);
            ++n_upper;
          };
          if (ix == 0 || !is_certified(ix - 1, iy)) segment(x0, y0, x0, y1);
          if (ix + 1 == xs_sorted.size() || !is_certified(ix + 1, iy)) segment(x1, y0, x1, y1);
          if (iy == 0 || !is_certified(ix, iy - 1)) segment(x0, y0, x1, y0);
          if (iy + 1 == ys_sorted.size() || !is_certified(ix, iy + 1)) segment(x0, y1, x1, y1);
        }
      }
    }
    script +=
        fmt::format("set xlabel {}\nset ylabel {}\nset cblabel {}\nset logscale cb\nset palette rgb 33,13,10\n",
                    quote(axis_label(t.axis_names[1])), quote(axis_label(t.axis_names[0])), quote("γ̂_S (log scale)"));
    if (t.axis_log[1]) script += "set logscale x\n";
    if (t.axis_log[0]) script += "set logscale y\n";
    const auto& fx = ex.begin()->second;
    const auto& lx = ex.rbegin()->second;
    const auto& fy = ey.begin()->second;
    const auto& ly = ey.rbegin()->second;
    script += fmt::format("set xrange [{:.17g}:{:.17g}]\nset yrange [{:.17g}:{:.17g}]\nset cbrange [{:.6g}:{:.6g}]\n",
                          fx.first, lx.second, fy.first, ly.second, lo, hi);
    std::vector<std::string> parts;
    if (n_finite)
      parts.push_back(fmt::format("{} using 1:2:3:4:5:6:7 with boxxyerror fs solid 1.0 noborder lc palette notitle",
                                  quote(finite_path)));
    if (n_unstable) {
      parts.push_back(fmt::format("{} using 1:2:3:4:5:6 with boxxyerror fs solid 1.0 noborder lc rgb '#d0d0d0' notitle",
                                  quote(unstable_path)));
      parts.push_back(fmt::format("{} using 1:2 with points pt 2 ps 0.7 lc rgb 'black' title {}", quote(unstable_path),
                                  quote("unstable S (x)")));
    }
    if (n_nan) {
      parts.push_back(
          fmt::format("{} using 1:2:3:4:5:6 with boxxyerror fs pattern 4 lc rgb '#808080' notitle", quote(nan_path)));
      parts.push_back(fmt::format("{} using 1:2 with points pt 1 ps 0.7 lc rgb '#404040' title {}", quote(nan_path),
                                  quote(nan_title)));
    }
    if (n_missed)
      parts.push_back(fmt::format("{} using 1:2 with points pt 9 ps 0.9 lc rgb '#7b3294' title {}", quote(missed_path),
                                  quote(missed_title)));
    if (n_upper)
      parts.push_back(fmt::format("{} using 1:2 with lines lw 2.5 lc rgb '#00a0ff' title {}", quote(upper_path),
                                  quote("certified robust (γ_{upper} < ∞)")));
    script += "plot " + fmt::format("{}", fmt::join(parts, ", ")) + "\n";
  }
  finite.close();
  unstable.close();
  missed.close();
  lower.close();
  upper.close();
  not_evaluated.close();
  run_gnuplot(script, dir, tmp_png, png);
}

void plot_affine_bound(const AffineBoundPlot& data, const std::string& png) {
  if (data.envelope.empty()) throw ConfigError("plot: no points to draw");
  const auto dir = std::filesystem::temp_directory_path() / fmt::format("dyra_bound_plot_{}", ::getpid());
  std::filesystem::create_directories(dir);
  const std::string points_path = (dir / "envelope.dat").string();
  {
    std::ofstream points(points_path);
    for (const auto& [x, h] : data.envelope) points << fmt::format("{:.17g} {:.17g}\n", x, h);
  }
  double x_max = 0.0;
  for (const auto& [x, h] : data.envelope) x_max = std::max(x_max, x);
  const std::string tmp_png = png + ".tmp.png";
  std::string script = fmt::format(
      "set terminal pngcairo size 1000,700 enhanced font 'Sans,11'\nset output {}\nset title {}\n"
      "set xlabel {}\nset ylabel {}\nset key top left\nset grid\nset xrange [0:{:.17g}]\nset yrange [0:*]\n",
      quote(tmp_png), quote(escape_enhanced(data.title)), quote(data.x_label), quote(data.y_label), x_max * 1.02);
  std::vector<std::string> parts;
  parts.push_back(fmt::format("{} using 1:2 with points pt 7 ps 0.5 lc rgb '#404040' title {}", quote(points_path),
                              quote("largest value found per ||x|| bin")));
  const char* colours[] = {"#d7191c", "#2c7bb6", "#fdae61", "#1a9641"};
  for (std::size_t i = 0; i < data.lines.size(); ++i) {
    const AffineBoundPlot::Line& line = data.lines[i];
    parts.push_back(fmt::format("{:.17g} + {:.17g} * x with lines lw 2 lc rgb '{}' title {}", line.alpha0, line.alpha1,
                                colours[i % 4], quote(line.label)));
  }
  script += "plot " + fmt::format("{}", fmt::join(parts, ", ")) + "\n";
  run_gnuplot(script, dir, tmp_png, png);
}

void plot_simulation(const SimulationPlot& data, const std::string& png) {
  const Matrix& m = data.series;
  const int n = data.dof;
  if (m.rows() < 2 || m.cols() != 1 + 5 * n) throw ConfigError("plot: the simulation has fewer than two samples");
  const auto dir = std::filesystem::temp_directory_path() / fmt::format("dyra_sim_plot_{}", ::getpid());
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "series.dat").string();
  {
    std::ofstream out(path);
    for (Index i = 0; i < m.rows(); ++i) {
      for (Index j = 0; j < m.cols(); ++j) out << fmt::format("{:.10g} ", m(i, j));
      out << "\n";
    }
  }
  const bool tank = data.tank.rows() > 0;
  const std::string tank_path = (dir / "tank.dat").string();
  if (tank) {
    std::ofstream out(tank_path);
    for (Index i = 0; i < data.tank.rows(); ++i)
      out << fmt::format("{:.10g} {:.10g} {:.10g}\n", data.tank(i, 0), data.tank(i, 1), data.tank(i, 2));
  }
  const std::string tmp_png = png + fmt::format(".tmp.{}.png", ::getpid());
  std::string script = fmt::format(
      "set terminal pngcairo size 1100,{} enhanced font 'Sans,11'\nset output {}\nset encoding utf8\n"
      "set multiplot layout {},1 title {}\nset grid\nset key outside right\nset xlabel 't (s)'\n",
      tank ? 1500 : 900, quote(tmp_png), tank ? 4 : 2, quote(escape_enhanced(data.title)));
  auto panel = [&](const char* ylabel, int first_column) {
    std::vector<std::string> parts;
    for (int j = 0; j < n; ++j)
      parts.push_back(
          fmt::format("{} using 1:{} with lines lw 1.5 title 'joint {}'", quote(path), first_column + j + 1, j + 1));
    return fmt::format("set ylabel {}\nplot {}\n", quote(ylabel), fmt::join(parts, ", "));
  };
  script += panel("tracking error q_d - q (rad)", 1 + 3 * n);
  script += panel("inner-loop torque {/Symbol t} (N m)", 1 + 4 * n);
  if (tank) {
    script += fmt::format(
        "set ylabel 'Youla output ||s||'\nplot {} using 1:2 with steps lw 1.5 title 's = {{/Symbol s}} ŝ'\n",
        quote(tank_path));
    script += fmt::format("set ylabel 'tank level E'\nplot {} using 1:3 with lines lw 1.5 title 'E(t_k)'\n",
                          quote(tank_path));
  }
  script += "unset multiplot\n";
  run_gnuplot(script, dir, tmp_png, png);
}

void plot_design_pareto(const DesignParetoPlot& data, const std::string& png) {
  if (data.points.empty()) throw ConfigError("plot: no designs to draw");
  const auto dir = std::filesystem::temp_directory_path() / fmt::format("dyra_design_plot_{}", ::getpid());
  std::filesystem::create_directories(dir);
  const std::string certified_path = (dir / "certified.dat").string(), other_path = (dir / "other.dat").string();
  const std::string all_path = (dir / "all.dat").string();
  double x_min = std::numeric_limits<double>::infinity(), x_max = 0.0;
  std::size_t certified = 0, other = 0;
  {
    std::ofstream c(certified_path), o(other_path), a(all_path);
    for (const auto& p : data.points) {
      (p.certified ? c : o) << fmt::format("{:.10g} {:.10g}\n", p.q_norm_limit, 100 * p.improvement);
      a << fmt::format("{:.10g} {:.10g}\n", p.q_norm_limit, 100 * p.improvement);
      ++(p.certified ? certified : other);
      x_min = std::min(x_min, p.q_norm_limit);
      x_max = std::max(x_max, p.q_norm_limit);
    }
  }
  for (const auto& b : data.borders) x_min = std::min(x_min, 1 / b.gamma), x_max = std::max(x_max, 1 / b.gamma);
  const std::string tmp_png = png + fmt::format(".tmp.{}.png", ::getpid());
  std::string script = fmt::format(
      "set terminal pngcairo size 1100,700 enhanced font 'Sans,11'\nset output {}\nset encoding utf8\n"
      "set title {}\nset grid\nset logscale x\nset key top left box opaque\n"
      "set xlabel 'norm allowed ||Q||_∞ ≤ ρ / γ'\nset ylabel 'held-out tracking error, improvement over K_0 (%)'\n"
      "set xrange [{:.10g}:{:.10g}]\n",
      quote(tmp_png), quote(escape_enhanced(data.title)), x_min / 2, x_max * 8);
  const char* colours[] = {"#d7191c", "#2c7bb6", "#1a9641", "#7b3294"};
  for (std::size_t i = 0; i < data.borders.size(); ++i) {
    const double x = 1 / data.borders[i].gamma;
    script += fmt::format(
        "set arrow {} from {:.10g},graph 0 to {:.10g},graph 1 nohead dt 2 lw 2 lc rgb '{}'\n"
        "set label {} {} at {:.10g},graph {:.3f} left offset 0.5,0 tc rgb '{}'\n",
        i + 1, x, x, colours[i % 4], i + 1, quote(escape_enhanced("1/γ: " + data.borders[i].label)), x,
        0.95 - 0.05 * static_cast<double>(i), colours[i % 4]);
  }
  std::vector<std::string> parts;
  parts.push_back(fmt::format("{} using 1:2 with lines lw 1.5 lc rgb '#808080' notitle", quote(all_path)));
  if (certified)
    parts.push_back(fmt::format("{} using 1:2 with points pt 7 ps 1.2 lc rgb '#2c7bb6' title 'designed Q, certified'",
                                quote(certified_path)));
  if (other)
    parts.push_back(
        fmt::format("{} using 1:2 with points pt 6 ps 1.2 lc rgb '#fdae61' title 'designed Q, not certified by this γ'",
                    quote(other_path)));
  if (data.compare) {
    const std::string compare_path = (dir / "compare.dat").string();
    std::ofstream(compare_path) << fmt::format("{:.10g} {:.10g}\n", data.compare->first, 100 * data.compare->second);
    parts.push_back(fmt::format(
        "{} using 1:2 with points pt 9 ps 1.6 lc rgb '#000000' title 'best random Q (Figure 9)'", quote(compare_path)));
  }
  script += "plot " + fmt::format("{}", fmt::join(parts, ", ")) + "\n";
  run_gnuplot(script, dir, tmp_png, png);
}

void plot_q_study(const QStudyPlot& data, const std::string& png) {
  if (data.points.empty()) throw ConfigError("plot: the study has no runs");
  const auto dir = std::filesystem::temp_directory_path() / fmt::format("dyra_study_plot_{}", ::getpid());
  std::filesystem::create_directories(dir);
  double x_min = std::numeric_limits<double>::infinity(), x_max = 0.0, y_min = x_min, y_max = 0.0;
  for (const auto& p : data.points) {
    x_min = std::min(x_min, p.loop_norm);
    x_max = std::max(x_max, p.loop_norm);
    if (p.stable && std::isfinite(p.error_l2) && p.error_l2 > 0) {
      y_min = std::min(y_min, p.error_l2);
      y_max = std::max(y_max, p.error_l2);
    }
  }
  if (!(y_max > 0)) y_min = data.nominal_error / 2, y_max = data.nominal_error * 2;
  y_min = std::min(y_min, data.nominal_error);
  y_max = std::max(y_max, data.nominal_error);
  const double top = y_max * 3.0;  // unstable runs are drawn on this edge
  const std::string inside_path = (dir / "inside.dat").string(), outside_path = (dir / "outside.dat").string();
  const std::string unstable_path = (dir / "unstable.dat").string(), relative_path = (dir / "relative.dat").string();
  std::size_t n_inside = 0, n_outside = 0, n_unstable = 0, n_relative = 0;
  double r_min = 1.0, r_max = 1.0;
  {
    std::ofstream inside(inside_path), outside(outside_path), unstable(unstable_path), relative(relative_path);
    for (const auto& p : data.points) {
      if (!p.stable) {
        unstable << fmt::format("{:.10g} {:.10g}\n", p.loop_norm, top), ++n_unstable;
        continue;
      }
      (p.loop_norm < 1.0 ? inside : outside) << fmt::format("{:.10g} {:.10g}\n", p.loop_norm, p.error_l2);
      ++(p.loop_norm < 1.0 ? n_inside : n_outside);
      if (p.loop_norm <= data.magnify_loop_norm && std::isfinite(p.relative)) {
        relative << fmt::format("{:.10g} {:.10g} {}\n", p.loop_norm, p.relative, p.loop_norm < 1.0 ? 1 : 2);
        ++n_relative;
        r_min = std::min(r_min, p.relative);
        r_max = std::max(r_max, p.relative);
      }
    }
  }
  r_max = std::min(r_max, 3.0);
  const std::string tmp_png = png + fmt::format(".tmp.{}.png", ::getpid());
  std::string script = fmt::format(
      "set terminal pngcairo size 1500,650 enhanced font 'Sans,11'\nset output {}\nset encoding utf8\n"
      "set multiplot layout 1,2 title {}\nset grid\nset logscale xy\nset key top left box opaque\n"
      "set xlabel {}\n",
      quote(tmp_png), quote(escape_enhanced(data.title)), quote("loop norm ||Q||_∞ · " + data.gamma_label));
  script += fmt::format(
      "set title 'A: every run'\nset ylabel 'tracking error ||e||_{{L2}} (rad s^{{1/2}})'\n"
      "set xrange [{:.10g}:{:.10g}]\nset yrange [{:.10g}:{:.10g}]\n",
      x_min / 1.5, x_max * 1.5, y_min / 1.5, top * 1.5);
  script += fmt::format(
      "set arrow 1 from 1,graph 0 to 1,graph 1 nohead dt 2 lw 2 lc rgb '#808080'\n"
      "set label 1 'K_R border' at 1,graph 0.95 right offset -0.5,0 tc rgb '#606060'\n");
  std::vector<std::string> parts;
  parts.push_back(fmt::format("{:.10g} with lines dt 2 lw 2 lc rgb '#000000' title 'K(Q = 0), nominal payload'",
                              data.nominal_error));
  if (n_inside)
    parts.push_back(fmt::format("{} using 1:2 with points pt 7 ps 0.6 lc rgb '#2c7bb6' title 'stable, in K_R'",
                                quote(inside_path)));
  if (n_outside)
    parts.push_back(fmt::format("{} using 1:2 with points pt 7 ps 0.6 lc rgb '#fdae61' title 'stable, outside K_R'",
                                quote(outside_path)));
  if (n_unstable)
    parts.push_back(fmt::format("{} using 1:2 with points pt 2 ps 1.0 lc rgb '#d7191c' title 'unstable (x, top edge)'",
                                quote(unstable_path)));
  script += "plot " + fmt::format("{}", fmt::join(parts, ", ")) + "\n";
  script += "unset arrow 1\nunset label 1\nunset logscale y\n";
  script += fmt::format(
      "set title 'B: loop norm <= {}, error relative to K0 at the same payload'\n"
      "set ylabel '||e||_{{L2}} / ||e_{{Q=0}}||_{{L2}}'\nset xrange [{:.10g}:{:.10g}]\n"
      "set yrange [{:.10g}:{:.10g}]\n",
      data.magnify_loop_norm, x_min / 1.5, data.magnify_loop_norm * 1.2, std::max(0.0, r_min - 0.02), r_max + 0.02);
  script += "set arrow 1 from 1,graph 0 to 1,graph 1 nohead dt 2 lw 2 lc rgb '#808080'\n";
  parts.clear();
  parts.push_back("1 with lines dt 2 lw 2 lc rgb '#000000' title 'K(Q = 0)'");
  if (n_relative)
    parts.push_back(
        fmt::format("{} using 1:2:($3 == 1 ? 0x2c7bb6 : 0xfdae61) with points pt 7 ps 0.6 lc rgb variable "
                    "title 'stable runs (blue: in K_R)'",
                    quote(relative_path)));
  script += "plot " + fmt::format("{}", fmt::join(parts, ", ")) + "\n";
  script += "unset multiplot\n";
  run_gnuplot(script, dir, tmp_png, png);
}

}  // namespace dyra
