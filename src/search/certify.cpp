#include "dyra/search/certify.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "search/local_search.hpp"

namespace dyra {

namespace {
constexpr double kLogScalingLimit = 60.0;  // |log d| <= 60: beyond it a block is numerically gone

// An uncertainty block with a non-zero bound: its w columns and z rows in T_Delta.
struct ActiveBlock {
  std::size_t which = 0;  // its index in the structure
  Index w0 = 0, nw = 0, z0 = 0, nz = 0;
  double alpha = 0.0;
};

std::vector<ActiveBlock> active_blocks(const UncertaintyStructure& s, const UncertaintyBounds& bounds) {
  std::vector<ActiveBlock> blocks;
  Index w0 = 0, z0 = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const UncertaintyBlock& b = s.blocks[k];
    if (b.rows > 0 && b.cols > 0 && bounds.radius[k] > 0.0)
      blocks.push_back({k, w0, b.rows, z0, b.cols, bounds.radius[k]});
    w0 += b.rows;
    z0 += b.cols;
  }
  return blocks;
}

// Writes D_out T_gamma D_in^-1 for the active blocks with scalings d (one per active block).
void build_scaled(const StateSpace& t, const std::vector<ActiveBlock>& blocks, Index nz_total, Index nw_total,
                  double gamma, const double* d, StateSpace& out) {
  const Index nx = t.states();
  const Index nu = t.inputs() - nw_total, ny = t.outputs() - nz_total;
  const bool performance = std::isfinite(gamma);
  Index inputs = performance ? nu : 0, outputs = performance ? ny : 0;
  for (const ActiveBlock& b : blocks) inputs += b.nw, outputs += b.nz;
  out.A = t.A;
  out.B.resize(nx, inputs);
  out.C.resize(outputs, nx);
  out.D.resize(outputs, inputs);
  Index col = 0, row = 0;
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    const ActiveBlock& b = blocks[k];
    out.B.middleCols(col, b.nw) = t.B.middleCols(b.w0, b.nw) / d[k];
    col += b.nw;
  }
  if (performance) out.B.middleCols(col, nu) = t.B.rightCols(nu);
  // Each output row group, with its column scalings.
  auto fill_row = [&](Index dst, Index src, Index rows, double row_scale) {
    out.C.middleRows(dst, rows) = row_scale * t.C.middleRows(src, rows);
    Index c = 0;
    for (std::size_t k = 0; k < blocks.size(); ++k) {
      const ActiveBlock& b = blocks[k];
      out.D.block(dst, c, rows, b.nw) = (row_scale / d[k]) * t.D.block(src, b.w0, rows, b.nw);
      c += b.nw;
    }
    if (performance) out.D.block(dst, c, rows, nu) = row_scale * t.D.block(src, nw_total, rows, nu);
  };
  for (std::size_t k = 0; k < blocks.size(); ++k) {
    const ActiveBlock& b = blocks[k];
    fill_row(row, b.z0, b.nz, d[k] * b.alpha);
    row += b.nz;
  }
  if (performance) fill_row(row, nz_total, ny, 1.0 / gamma);
}

// The scaled norm as a function of (gamma, d), with T_Delta's poles computed once.
class ScaledNorm {
 public:
  ScaledNorm(const DualYoulaModel& model, const UncertaintyBounds& bounds, const HinfOptions& options)
      : channel_(model.uncertainty_channel()),
        blocks_(active_blocks(model.uncertainty(), bounds)),
        nz_(model.plant().uncertainty_outputs()),
        nw_(model.plant().uncertainty_inputs()),
        solver_(options) {
    EigenvalueSolver eigen(channel_.states());
    if (!eigen.compute(channel_.A)) throw std::runtime_error("certify: eigenvalues of T_Delta did not converge");
    poles_ = eigen.eigenvalues();
  }

  const std::vector<ActiveBlock>& blocks() const { return blocks_; }
  std::uint64_t evaluations() const { return evaluations_; }

  double operator()(double gamma, const double* d) {
    build_scaled(channel_, blocks_, nz_, nw_, gamma, d, scaled_);
    ++evaluations_;
    const HinfSummary s = solver_.norm_of_stable(scaled_, poles_);
    // Neighbouring scalings peak at nearly the same frequencies: start the next norm there.
    if (std::isfinite(s.peak_frequency)) {
      if (recent_peaks_.size() >= 3) recent_peaks_.erase(recent_peaks_.begin());
      recent_peaks_.push_back(s.peak_frequency);
      solver_.set_start_frequencies(recent_peaks_);
    }
    // A norm that did not converge is a lower bound only: never certify with it.
    return s.status == HinfStatus::kStable ? s.value : std::numeric_limits<double>::infinity();
  }

 private:
  StateSpace channel_;
  std::vector<ActiveBlock> blocks_;
  Index nz_, nw_;
  HinfSolver solver_;
  ComplexVector poles_;
  StateSpace scaled_;
  std::vector<double> recent_peaks_;
  std::uint64_t evaluations_ = 0;
};

struct ScalingSearch {
  double value = std::numeric_limits<double>::infinity();
  std::vector<double> log_d;  // one per active block
};

// Minimizes the scaled norm over log d of the blocks from `first_free` on (earlier ones stay at
// `start`), by Nelder-Mead: the function is convex in log d but not smooth, and has 1 or 2
// variables.
ScalingSearch minimize_scalings(ScaledNorm& norm, double gamma, std::vector<double> start, std::size_t first_free,
                                const CertifyOptions& options) {
  ScalingSearch best;
  best.log_d = start;
  std::vector<double> d(start.size());
  auto evaluate = [&](const std::vector<double>& log_d) {
    for (std::size_t k = 0; k < log_d.size(); ++k) d[k] = std::exp(log_d[k]);
    const double v = norm(gamma, d.data());
    if (v < best.value) best.value = v, best.log_d = log_d;
    return v;
  };
  const std::size_t free = start.size() - first_free;
  if (free == 0) {
    evaluate(start);
    return best;
  }
  struct Data {
    decltype(evaluate)* f;
    std::vector<double>* x;
    std::size_t first;
  } data{&evaluate, &start, first_free};
  nlopt::opt opt(nlopt::LN_NELDERMEAD, static_cast<unsigned>(free));
  const nlopt::func objective = [](unsigned n, const double* y, double*, void* raw) {
    Data& dd = *static_cast<Data*>(raw);
    std::vector<double> x = *dd.x;
    for (unsigned i = 0; i < n; ++i) x[dd.first + i] = y[i];
    return (*dd.f)(x);
  };
  opt.set_lower_bounds(-kLogScalingLimit);
  opt.set_upper_bounds(kLogScalingLimit);
  opt.set_xtol_abs(options.scaling_tolerance);
  opt.set_maxeval(options.max_scaling_evaluations);
  opt.set_initial_step(1.0);
  std::vector<double> y(start.begin() + static_cast<std::ptrdiff_t>(first_free), start.end());
  for (double& v : y) v = std::clamp(v, -kLogScalingLimit, kLogScalingLimit);
  double value = 0.0;
  // `evaluate` records the best scalings seen, whichever way the search ends.
  (void)detail::run_local_search(opt, /*maximize=*/false, objective, &data, y, value);
  return best;
}

std::vector<double> report_scalings(const std::vector<ActiveBlock>& blocks, const std::vector<double>& log_d,
                                    std::size_t structure_size) {
  std::vector<double> out(structure_size, 0.0);
  for (std::size_t k = 0; k < blocks.size(); ++k) out[blocks[k].which] = std::exp(log_d[k]);
  return out;
}
}  // namespace

bool CertifyOptions::IsValid(std::string* error) const {
  auto fail = [&](std::string message) {
    if (error) *error = std::move(message);
    return false;
  };
  if (!(relative_tolerance > 0.0 && relative_tolerance < 1.0))
    return fail(fmt::format("relative_tolerance: expected in (0, 1), got {}", relative_tolerance));
  if (!(certificate_margin >= 0.0 && certificate_margin < 0.1))
    return fail(fmt::format("certificate_margin: expected in [0, 0.1), got {}", certificate_margin));
  if (!(hinf.tolerance < certificate_margin || certificate_margin == 0.0))
    return fail(
        fmt::format("hinf.tolerance {} must be below certificate_margin {}", hinf.tolerance, certificate_margin));
  if (!(scaling_tolerance > 0.0))
    return fail(fmt::format("scaling_tolerance: expected > 0, got {}", scaling_tolerance));
  if (max_scaling_evaluations < 1)
    return fail(fmt::format("max_scaling_evaluations: expected >= 1, got {}", max_scaling_evaluations));
  return hinf.IsValid(error);
}

StateSpace scaled_channel(const DualYoulaModel& model, const UncertaintyBounds& bounds, double gamma,
                          const std::vector<double>& scalings) {
  check_bounds(model.uncertainty(), bounds);
  if (scalings.size() != model.uncertainty().size())
    throw std::invalid_argument(fmt::format("scalings: expected {}, one per uncertainty block, got {}",
                                            model.uncertainty().size(), scalings.size()));
  const std::vector<ActiveBlock> blocks = active_blocks(model.uncertainty(), bounds);
  std::vector<double> d;
  for (const ActiveBlock& b : blocks) {
    const double v = scalings[b.which];
    if (!(v > 0.0 && std::isfinite(v)))
      throw std::invalid_argument(fmt::format("scalings: expected positive numbers, got {}", v));
    d.push_back(v);
  }
  if (!(gamma > 0.0)) throw std::invalid_argument(fmt::format("gamma: expected > 0, got {}", gamma));
  StateSpace out;
  build_scaled(model.uncertainty_channel(), blocks, model.plant().uncertainty_outputs(),
               model.plant().uncertainty_inputs(), gamma, d.data(), out);
  return out;
}

CertifySummary certify_upper_bound(const DualYoulaModel& model, const UncertaintyBounds& bounds,
                                   const CertifyOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("CertifyOptions: " + error);
  check_bounds(model.uncertainty(), bounds);
  const auto start_time = std::chrono::steady_clock::now();
  CertifySummary summary;
  summary.options = options;
  ScaledNorm norm(model, bounds, options.hinf);
  const std::vector<ActiveBlock>& blocks = norm.blocks();
  const double threshold = 1.0 - options.certificate_margin;
  auto finish = [&] {
    summary.evaluations = norm.evaluations();
    summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
    return summary;
  };
  if (blocks.empty()) {
    // No uncertainty: S = 0 identically.
    summary.status = CertifyStatus::kCertified;
    summary.gamma_upper = 0.0;
    summary.q_bound = std::numeric_limits<double>::infinity();
    summary.robust_stability_value = 0.0;
    summary.hinf_scaled = 0.0;
    summary.scalings = {0.0, 0.0};
    return finish();
  }

  // Robust stability (gamma -> inf): only ratios of the d's matter, so the first stays at 1.
  const ScalingSearch rs = minimize_scalings(norm, std::numeric_limits<double>::infinity(),
                                             std::vector<double>(blocks.size(), 0.0), 1, options);
  summary.robust_stability_value = rs.value;
  summary.robust_stability_scalings = report_scalings(blocks, rs.log_d, model.uncertainty().size());
  if (!(rs.value < threshold)) {
    summary.status = CertifyStatus::kNoCertificate;
    summary.gamma_upper = std::numeric_limits<double>::infinity();
    summary.q_bound = 0.0;
    return finish();
  }
  if (options.robust_stability_only) return finish();  // status stays "not run" for gamma_upper

  // g(gamma) = min_d ||D T_gamma D^-1|| - threshold is continuous and decreasing in gamma (the r rows
  // shrink). Bracket it, then close the bracket by the Illinois variant of regula falsi in log gamma:
  // each step is a full scaling minimization, but far fewer steps than bisection need.
  std::vector<double> warm = rs.log_d;
  ScalingSearch certificate;
  double hi = std::numeric_limits<double>::infinity(), lo = 0.0, g_hi = 0.0, g_lo = 0.0;
  auto g = [&](double gamma) {
    const ScalingSearch s = minimize_scalings(norm, gamma, warm, 0, options);
    ++summary.bisection_steps;
    warm = s.log_d;
    if (s.value < threshold) certificate = s;
    return s.value - threshold;
  };
  double gamma = 1.0;
  double value = g(gamma);
  if (value < 0.0) {
    hi = gamma, g_hi = value;
    for (int k = 0; k < 400; ++k) {
      gamma /= 4.0;
      value = g(gamma);
      if (value >= 0.0) {
        lo = gamma, g_lo = value;
        break;
      }
      hi = gamma, g_hi = value;
    }
  } else {
    lo = gamma, g_lo = value;
    for (int k = 0; k < 400; ++k) {
      gamma *= 4.0;
      value = g(gamma);
      if (value < 0.0) {
        hi = gamma, g_hi = value;
        break;
      }
      lo = gamma, g_lo = value;
    }
  }
  if (!std::isfinite(hi) || !(lo > 0.0)) {
    // Robust stability certified, yet no finite gamma (or no lower end): only at the scaling limits.
    summary.status = CertifyStatus::kNoCertificate;
    summary.gamma_upper = std::numeric_limits<double>::infinity();
    summary.q_bound = 0.0;
    return finish();
  }
  const double width = std::log1p(options.relative_tolerance);
  int side = 0;  // which end moved last: -1 lo, +1 hi
  double certified_hi = hi;
  ScalingSearch certified_certificate = certificate;
  for (int step = 0; step < 200 && std::log(hi) - std::log(lo) > width; ++step) {
    const double u_lo = std::log(lo), u_hi = std::log(hi);
    double u = (step % 4 == 3) ? 0.5 * (u_lo + u_hi) : u_lo + (u_hi - u_lo) * g_lo / (g_lo - g_hi);
    // Keep the trial strictly inside, at least a tenth of the tolerance from either end.
    u = std::clamp(u, u_lo + 0.1 * width, u_hi - 0.1 * width);
    const double trial = std::exp(u);
    const double gt = g(trial);
    if (gt < 0.0) {
      hi = trial, g_hi = gt;
      certified_hi = trial;
      certified_certificate = certificate;
      if (side == 1) g_lo *= 0.5;
      side = 1;
    } else {
      lo = trial, g_lo = gt;
      if (side == -1) g_hi *= 0.5;
      side = -1;
    }
  }
  hi = certified_hi;
  certificate = certified_certificate;
  summary.status = CertifyStatus::kCertified;
  summary.gamma_upper = hi;
  summary.q_bound = 1.0 / hi;
  summary.gamma_uncertified = lo;
  summary.scalings = report_scalings(blocks, certificate.log_d, model.uncertainty().size());
  summary.hinf_scaled = certificate.value;
  return finish();
}

double regularized_incomplete_beta(double x, double a, double b) {
  if (!(a > 0.0 && b > 0.0)) throw std::invalid_argument(fmt::format("incomplete beta: a = {}, b = {}", a, b));
  if (!(x >= 0.0 && x <= 1.0)) throw std::invalid_argument(fmt::format("incomplete beta: x = {}", x));
  if (x == 0.0 || x == 1.0) return x;
  // Continued fraction (modified Lentz), on the side where it converges quickly.
  if (x > (a + 1.0) / (a + b + 2.0)) return 1.0 - regularized_incomplete_beta(1.0 - x, b, a);
  const double front =
      std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x)) / a;
  constexpr double tiny = 1e-300, eps = 1e-16;
  double c = 1.0, d = 1.0 - (a + b) * x / (a + 1.0);
  if (std::abs(d) < tiny) d = tiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m < 100000; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((a - 1.0 + m2) * (a + m2));
    d = 1.0 + aa * d;
    if (std::abs(d) < tiny) d = tiny;
    c = 1.0 + aa / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (a + b + m) * x / ((a + m2) * (a + 1.0 + m2));
    d = 1.0 + aa * d;
    if (std::abs(d) < tiny) d = tiny;
    c = 1.0 + aa / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double step = d * c;
    h *= step;
    if (std::abs(step - 1.0) < eps) break;
  }
  return front * h;
}

ProportionInterval clopper_pearson(std::uint64_t k, std::uint64_t n, double alpha) {
  if (n == 0 || k > n) throw std::invalid_argument(fmt::format("clopper_pearson: k = {}, n = {}", k, n));
  if (!(alpha > 0.0 && alpha < 1.0)) throw std::invalid_argument(fmt::format("clopper_pearson: alpha = {}", alpha));
  // Bisection on x for I_x(a, b) = target (increasing in x).
  auto inverse = [](double target, double a, double b) {
    double lo = 0.0, hi = 1.0;
    for (int i = 0; i < 200 && hi - lo > 1e-17; ++i) {
      const double mid = 0.5 * (lo + hi);
      (regularized_incomplete_beta(mid, a, b) < target ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  };
  const double kk = static_cast<double>(k), nn = static_cast<double>(n);
  ProportionInterval ci;
  ci.lower = k == 0 ? 0.0 : inverse(alpha / 2.0, kk, nn - kk + 1.0);
  ci.upper = k == n ? 1.0 : inverse(1.0 - alpha / 2.0, kk + 1.0, nn - kk);
  return ci;
}

}  // namespace dyra
