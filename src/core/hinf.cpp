#include "dyra/core/hinf.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/hessenberg_eigenvalues.hpp"
#include "core/skew_hamiltonian.hpp"

namespace dyra {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = std::numeric_limits<double>::epsilon();
// Poles with |Re| <= kLightDamping |lambda| (damping ratio below 1e-3) get a direct peak search.
constexpr double kLightDamping = 1e-3;
// Squared-Hamiltonian eigenvalues with |Re| <= kNearAxis |lambda| are probed as crossings.
constexpr double kNearAxis = 1e-3;
// The local climb from a new best gain: its first bracket x (1 -+ kClimbFirstStep) and its budget of
// gain evaluations (measured on the random corpus: 3e-2 and 20 need the fewest instructions per norm).
constexpr double kClimbFirstStep = 3e-2;
constexpr int kClimbEvaluations = 20;

// Whether eigenvalue i of a Hamiltonian matrix or pencil may be imaginary (a crossing). Its spectrum
// is symmetric about the axis: an eigenvalue off it has a mirror partner -conj(lambda). So besides
// those within the tolerance, an eigenvalue with no other eigenvalue nearer its mirror image than
// itself is imaginary, moved off the axis by rounding: ill-conditioned crossings of stiff systems
// can sit well beyond the rounding floor (27x on Fig. 8's stiff corner, unbalanced). A false
// candidate costs one gain evaluation.
bool maybe_imaginary(const Eigen::Ref<const ComplexVector>& eigenvalues, Index i, double tolerance, double floor) {
  const Complex lambda = eigenvalues[i];
  const double distance_to_mirror = 2.0 * std::abs(lambda.real());
  if (distance_to_mirror <= 2.0 * (tolerance * std::abs(lambda) + floor)) return true;
  const Complex mirror(-lambda.real(), lambda.imag());
  for (Index j = 0; j < eigenvalues.size(); ++j)
    if (j != i && std::abs(eigenvalues[j] - mirror) < distance_to_mirror) return false;
  return true;
}
}  // namespace

bool HinfOptions::IsValid(std::string* error) const {
  auto fail = [&](std::string message) {
    if (error) *error = std::move(message);
    return false;
  };
  if (!(tolerance > 0.0 && tolerance < 0.1))
    return fail(fmt::format("hinf.tolerance: expected 0 < value < 0.1, got {}", tolerance));
  if (!(stability_margin >= 0.0 && stability_margin < 1e-2))
    return fail(fmt::format("hinf.stability_margin: expected 0 <= value < 1e-2, got {}", stability_margin));
  if (!(imaginary_tolerance > 0.0 && imaginary_tolerance < 1e-2))
    return fail(fmt::format("hinf.imaginary_tolerance: expected 0 < value < 1e-2, got {}", imaginary_tolerance));
  if (max_iterations < 1) return fail(fmt::format("hinf.max_iterations: expected >= 1, got {}", max_iterations));
  return true;
}

bool HinfSolver::near_axis(const Complex& mu, double mu_floor) const {
  // mu = lambda^2 carries an absolute error ~ eps ||H^2|| = mu_floor. Two imaginary eigenvalues
  // closer than ~sqrt(mu_floor) (the two crossings of a level just below a peak) can merge under
  // that error into a complex quadruple with |Re lambda| ~ half their distance: seen at 1.3e-4 on a
  // peak at 0.677 rad/s of a strongly non-normal A. So an eigenvalue within that distance of the
  // axis is a candidate too; a false candidate costs a gain evaluation, a missed one accuracy.
  if (std::abs(mu) <= mu_floor) return true;
  const Complex lambda = std::sqrt(mu);
  const double magnitude = std::abs(lambda);
  return std::abs(lambda.real()) <=
         std::max(options_.imaginary_tolerance, kNearAxis) * magnitude + std::sqrt(mu_floor) + mu_floor / magnitude;
}

struct HinfSolver::SkewReductions {
  SkewHamiltonianReduction dynamic;
  BasicSkewHamiltonianReduction<8> order8;
  BasicSkewHamiltonianReduction<10> order10;
  BasicSkewHamiltonianReduction<24> order24;
  BasicSkewHamiltonianReduction<30> order30;
};

HinfSolver::HinfSolver(HinfOptions options) : options_(options), skew_(std::make_unique<SkewReductions>()) {
  candidates_.reserve(256);
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("HinfOptions: " + error);
}
HinfSolver::~HinfSolver() = default;
HinfSolver::HinfSolver(const HinfSolver&) = default;
HinfSolver& HinfSolver::operator=(const HinfSolver&) = default;
HinfSolver::HinfSolver(HinfSolver&&) noexcept = default;
HinfSolver& HinfSolver::operator=(HinfSolver&&) noexcept = default;

void HinfSolver::factor_hamiltonian(const StateSpace& sys, double gamma) {
  // H = [A_H, B S_g B^T; C^T S_q C, -A_H^T]: the Hamiltonian kept in factored form.
  const Index m = sys.inputs(), p = sys.outputs();
  a_h_ = sys.A;
  if (sys.D.isZero(0.0)) {
    s_g_.setIdentity(m, m);
    s_g_ *= 1.0 / gamma;
    s_q_.setIdentity(p, p);
    s_q_ *= -1.0 / gamma;
    return;
  }
  // R = D^T D - gamma^2 I is negative definite for gamma > sigma_max(D).
  scratch_.noalias() = sys.D.transpose() * sys.D;
  scratch_ *= -1.0;
  scratch_.diagonal().array() += gamma * gamma;  // -R
  ldlt_.compute(scratch_);
  r_inverse_.setIdentity(m, m);
  ldlt_.solveInPlace(r_inverse_);
  r_inverse_ *= -1.0;  // R^-1
  b_rinv_.noalias() = sys.B * r_inverse_;
  dtc_.noalias() = sys.D.transpose() * sys.C;
  a_h_.noalias() -= b_rinv_ * dtc_;
  s_g_ = r_inverse_;
  s_g_ *= -gamma;
  // C^T (D D^T - gamma^2 I)^-1 C = C^T (D R^-1 D^T - I) C / gamma^2, with no p x p solve.
  drinv_.noalias() = sys.D * r_inverse_;
  s_q_.noalias() = drinv_ * sys.D.transpose();
  s_q_.diagonal().array() -= 1.0;
  s_q_ *= 1.0 / gamma;
}

void HinfSolver::build_hamiltonian(const StateSpace& sys, double gamma) {
  factor_hamiltonian(sys, gamma);
  const Index n = sys.states();
  hamiltonian_.resize(2 * n, 2 * n);
  hamiltonian_.topLeftCorner(n, n) = a_h_;
  b_rinv_.noalias() = sys.B * s_g_;
  hamiltonian_.topRightCorner(n, n).noalias() = b_rinv_ * sys.B.transpose();
  sqc_.noalias() = s_q_ * sys.C;
  hamiltonian_.bottomLeftCorner(n, n).noalias() = sys.C.transpose() * sqc_;
  hamiltonian_.bottomRightCorner(n, n) = -a_h_.transpose();
}

void HinfSolver::squared_blocks(const StateSpace& sys, MatrixRef w11, MatrixRef w12, MatrixRef w21) {
  // W = H^2 = [A_H^2 + G Q, A_H G - G A_H^T; Q A_H - A_H^T Q, W11^T] from the factors, with the
  // low-rank G = B S_g B^T and Q = C^T S_q C: one n x n product plus O(n^2 (m + p)) work.
  w11.noalias() = a_h_ * a_h_;
  // G Q = B (S_g B^T C^T S_q) C.
  bc_.noalias() = sys.B.transpose() * sys.C.transpose();  // m x p
  sgbc_.noalias() = s_g_ * bc_;
  sgbcsq_.noalias() = sgbc_ * s_q_;  // m x p
  gq_.noalias() = sys.B * sgbcsq_;   // n x p
  w11.noalias() += gq_ * sys.C;
  // A_H G - G A_H^T = X - X^T with X = (A_H B) S_g B^T.
  ab_.noalias() = a_h_ * sys.B;  // n x m
  absg_.noalias() = ab_ * s_g_;
  square_.noalias() = absg_ * sys.B.transpose();
  w12 = square_ - square_.transpose();
  // Q A_H - A_H^T Q = Y - Y^T with Y = C^T S_q (C A_H).
  csq_.noalias() = sys.C.transpose() * s_q_;  // n x p
  ca_.noalias() = sys.C * a_h_;               // p x n
  square_.noalias() = csq_ * ca_;
  w21 = square_ - square_.transpose();
}

namespace {
// out += x y for an N-row x, column by column: each column of out gains the columns of x, scaled by
// y's entries, in k order. Fixed-length vector work with no product setup.
template <int N, class X, class Y, class Out>
void add_column_product(const X& x, const Y& y, Out& out) {
  using Column = Eigen::Matrix<double, N, 1>;
  for (Index j = 0; j < y.cols(); ++j) {
    Eigen::Map<Column> target(out.col(j).data());
    Column sum = target;
    for (Index k = 0; k < x.cols(); ++k) sum += Eigen::Map<const Column>(x.col(k).data()) * y(k, j);
    target = sum;
  }
}

// X <- X - X^T in place.
template <class Square>
void make_skew(Square& x) {
  for (Index j = 0; j < x.cols(); ++j) {
    x(j, j) = 0.0;
    for (Index i = 0; i < j; ++i) {
      const double d = x(i, j) - x(j, i);
      x(i, j) = d;
      x(j, i) = -d;
    }
  }
}
}  // namespace

template <int N>
void HinfSolver::fixed_squared_blocks(const StateSpace& sys, Eigen::Matrix<double, N, N>& w11,
                                      Eigen::Matrix<double, N, N>& w12, Eigen::Matrix<double, N, N>& w21) {
  // squared_blocks' factorization, product by product.
  using Column = Eigen::Matrix<double, N, 1>;
  const Index m = sys.inputs(), p = sys.outputs();
  bc_.noalias() = sys.B.transpose() * sys.C.transpose();  // m x p
  sgbc_.noalias() = s_g_ * bc_;
  sgbcsq_.noalias() = sgbc_ * s_q_;
  gq_.setZero(N, p);
  add_column_product<N>(sys.B, sgbcsq_, gq_);
  w11.setZero();
  add_column_product<N>(a_h_, a_h_, w11);
  add_column_product<N>(gq_, sys.C, w11);
  ab_.setZero(N, m);
  add_column_product<N>(a_h_, sys.B, ab_);
  absg_.setZero(N, m);
  add_column_product<N>(ab_, s_g_, absg_);
  w12.setZero();
  add_column_product<N>(absg_, sys.B.transpose(), w12);
  make_skew(w12);
  ct_ = sys.C.transpose();  // n x p
  csq_.setZero(N, p);
  add_column_product<N>(ct_, s_q_, csq_);
  ca_.resize(p, N);  // C A_H by dot products of contiguous columns
  for (Index j = 0; j < N; ++j)
    for (Index i = 0; i < p; ++i)
      ca_(i, j) = Eigen::Map<const Column>(ct_.col(i).data()).dot(Eigen::Map<const Column>(a_h_.col(j).data()));
  w21.setZero();
  add_column_product<N>(csq_, ca_, w21);
  make_skew(w21);
}

bool HinfSolver::imaginary_axis_frequencies(const StateSpace& sys, double gamma, std::vector<double>& out) {
  // w = 0 always bounds the first interval: sigma can exceed gamma on [0, w_1) with one crossing.
  out.assign(1, 0.0);
  const double d_ratio = response_.gain_at_infinity() / gamma;
  if (1.0 - d_ratio * d_ratio < kPencilThreshold) return pencil_axis_frequencies(sys, gamma, out);
  bool structured_ok = false;
  double mu_floor = 0.0;
  // A QR failure on the squared matrix falls through to the general solver below.
  if (options_.structured_hamiltonian) structured_ok = squared_eigenvalues(sys, gamma, squared_eigenvalues_, &mu_floor);
  if (structured_ok) {
    // mu = lambda^2 carries an absolute error ~ eps ||H^2||, so lambda one of ~eps ||H^2|| / |lambda|:
    // a small eigenvalue of a stiff or strongly non-normal H can sit that far off the axis. Such an
    // eigenvalue is a candidate (a false one costs a gain evaluation; a missed one, accuracy).
    for (const Complex& mu : squared_eigenvalues_) {
      if (!near_axis(mu, mu_floor)) continue;
      out.push_back(std::abs(std::sqrt(mu).imag()));
      // A candidate whose mu is known to worse than 1e-4 relative (a small eigenvalue beside a large
      // ||H||: stiff or strongly non-normal) has no reliable frequency: take the unsquared eigenvalues.
      if (std::abs(mu) < 1e4 * mu_floor) structured_ok = false;
    }
  }
  if (!options_.structured_hamiltonian || !structured_ok) {
    build_hamiltonian(sys, gamma);
    // B B^T / gamma at small gamma leaves H badly scaled: unbalanced, crossings of stiff systems came
    // out 1e-8 .. 7e-5 off the axis.
    balance(hamiltonian_);
    if (!hamiltonian_solver_.compute(hamiltonian_)) return false;
    const double scale = hamiltonian_.cwiseAbs().rowwise().sum().maxCoeff();
    const double floor = 100.0 * kEps * scale;
    const ComplexVector& ev = hamiltonian_solver_.eigenvalues();
    for (Index i = 0; i < ev.size(); ++i) {
      if (ev[i].imag() < 0.0) continue;  // eigenvalues come in conjugate pairs
      if (maybe_imaginary(ev, i, options_.imaginary_tolerance, floor)) out.push_back(ev[i].imag());
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return true;
}

bool HinfSolver::pencil_axis_frequencies(const StateSpace& sys, double gamma, std::vector<double>& out) {
  // The even pencil M - s N, z = (x, y, u, v): its finite eigenvalues are those of H(gamma), with no
  // R^-1 = (gamma^2 I - D^T D)^-1 formed.
  const Index n = sys.states(), m = sys.inputs(), p = sys.outputs();
  const Index size = 2 * n + m + p;
  pencil_m_.setZero(size, size);
  pencil_n_.setZero(size, size);
  pencil_m_.topLeftCorner(n, n) = sys.A;
  pencil_m_.block(0, 2 * n, n, m) = sys.B;
  pencil_m_.block(n, n, n, n) = -sys.A.transpose();
  pencil_m_.block(n, 2 * n + m, n, p) = -sys.C.transpose();
  pencil_m_.block(2 * n, 0, p, n) = sys.C;
  pencil_m_.block(2 * n, 2 * n, p, m) = sys.D;
  pencil_m_.block(2 * n, 2 * n + m, p, p) = -gamma * Matrix::Identity(p, p);
  pencil_m_.block(2 * n + p, n, m, n) = sys.B.transpose();
  pencil_m_.block(2 * n + p, 2 * n, m, m) = -gamma * Matrix::Identity(m, m);
  pencil_m_.block(2 * n + p, 2 * n + m, m, p) = sys.D.transpose();
  pencil_n_.topLeftCorner(2 * n, 2 * n).setIdentity();
  pencil_solver_.compute(pencil_m_, pencil_n_, false);
  if (pencil_solver_.info() != Eigen::Success) return false;
  const double floor = 100.0 * kEps * pencil_m_.cwiseAbs().rowwise().sum().maxCoeff();
  const auto alphas = pencil_solver_.alphas();
  const auto betas = pencil_solver_.betas();
  pencil_eigenvalues_.resize(alphas.size());
  Index finite = 0;
  for (Index i = 0; i < alphas.size(); ++i)
    if (std::abs(betas[i]) > kEps * std::abs(alphas[i])) pencil_eigenvalues_[finite++] = alphas[i] / betas[i];
  const auto finite_eigenvalues = pencil_eigenvalues_.head(finite);
  for (Index i = 0; i < finite; ++i) {
    if (finite_eigenvalues[i].imag() < 0.0) continue;
    if (maybe_imaginary(finite_eigenvalues, i, options_.imaginary_tolerance, floor))
      out.push_back(finite_eigenvalues[i].imag());
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return true;
}

double HinfSolver::best_over_candidates(const std::vector<double>& c, double* best_frequency) {
  double best = -kInf;
  auto consider = [&](double w) {
    const double g = response_.max_singular_value(w);
    if (g > best) {
      best = g;
      *best_frequency = w;
    }
  };
  for (std::size_t i = 0; i < c.size(); ++i) {
    consider(c[i]);
    if (i + 1 < c.size()) {
      const double lo = c[i], hi = c[i + 1];
      consider(lo > 0.0 ? std::sqrt(lo * hi) : 0.5 * hi);
    }
  }
  return best;
}

double HinfSolver::golden_section_peak(double lo, double hi, double* at) {
  constexpr double r = 0.6180339887498949;  // (sqrt 5 - 1) / 2
  double x1 = hi - r * (hi - lo), x2 = lo + r * (hi - lo);
  double f1 = response_.max_singular_value(x1), f2 = response_.max_singular_value(x2);
  for (int k = 0; k < 120 && hi - lo > 4.0 * kEps * hi; ++k) {
    if (f1 < f2) {
      lo = x1, x1 = x2, f1 = f2, x2 = lo + r * (hi - lo), f2 = response_.max_singular_value(x2);
    } else {
      hi = x2, x2 = x1, f2 = f1, x1 = hi - r * (hi - lo), f1 = response_.max_singular_value(x1);
    }
  }
  *at = f1 >= f2 ? x1 : x2;
  return std::max(f1, f2);
}

void HinfSolver::climb_to_local_peak(double* gamma, double* peak, int budget) {
  // Brent's minimization of g = -sigma_max, after bracketing: a < x < b with g(x) <= g(a), g(b),
  // stepping outwards by the golden ratio. Every value it keeps is an attained gain, so the norm's
  // contract does not depend on where it stops; a gain that is not finite counts as the worst.
  constexpr double golden = 0.3819660112501051;  // (3 - sqrt 5) / 2
  constexpr double relative_tolerance = 3e-8;    // ~sqrt(eps): sigma is flat to rounding within it
  int used = 0;
  auto g = [&](double w) {
    ++used;
    const double value = response_.max_singular_value(w);
    return std::isfinite(value) ? -value : kInf;
  };
  double x = *peak, gx = -*gamma;
  double step = kClimbFirstStep * x;
  double a = x - step, b = x + step;
  double ga = g(a), gb = g(b);
  bool bracketed = true;
  while (!(gx <= ga && gx <= gb)) {
    if (used >= budget) {
      bracketed = false;
      break;
    }
    step *= 1.618;
    if (ga < gx) {
      b = x, gb = gx, x = a, gx = ga;
      a = std::max(0.0, x - step);
      if (!(a < x)) {  // the best is at w = 0, where sigma is stationary (it is even in w)
        bracketed = false;
        break;
      }
      ga = g(a);
    } else {
      a = x, ga = gx, x = b, gx = gb;
      b = x + step;
      gb = g(b);
    }
  }
  double v = x, w = x, gv = gx, gw = gx, d = 0.0, e = 0.0;
  while (bracketed && used < budget) {
    const double middle = 0.5 * (a + b);
    const double tol1 = relative_tolerance * x, tol2 = 2.0 * tol1;
    if (std::abs(x - middle) <= tol2 - 0.5 * (b - a)) break;
    bool parabolic = false;
    if (std::abs(e) > tol1) {  // the parabola through (v, w, x), when its step is safe
      const double r = (x - w) * (gx - gv);
      double q = (x - v) * (gx - gw);
      double p = (x - v) * q - (x - w) * r;
      q = 2.0 * (q - r);
      if (q > 0.0) p = -p;
      q = std::abs(q);
      if (std::abs(p) < std::abs(0.5 * q * e) && p > q * (a - x) && p < q * (b - x)) {
        e = d;
        d = p / q;
        if (x + d - a < tol2 || b - (x + d) < tol2) d = x < middle ? tol1 : -tol1;
        parabolic = true;
      }
    }
    if (!parabolic) {
      e = (x < middle ? b : a) - x;
      d = golden * e;
    }
    const double u = std::abs(d) >= tol1 ? x + d : x + std::copysign(tol1, d);
    const double gu = g(u);
    if (gu <= gx) {
      (u < x ? b : a) = x;
      v = w, gv = gw, w = x, gw = gx, x = u, gx = gu;
    } else {
      (u < x ? a : b) = u;
      if (gu <= gw || w == x) {
        v = w, gv = gw, w = u, gw = gu;
      } else if (gu <= gv || v == x || v == w) {
        v = u, gv = gu;
      }
    }
  }
  if (-gx > *gamma) *gamma = -gx, *peak = x;
}

bool HinfSolver::polish_lightly_damped(const Eigen::Ref<const ComplexVector>& poles, double* gamma, double* peak) {
  // Near a resonance of damping zeta the two level-set crossings at (1 + tol) gamma lie
  // ~zeta w sqrt(2 tol') apart: for zeta << 1 the Hamiltonian's pair of imaginary eigenvalues is
  // nearly double, rounding pushes it off the axis, and the level-set test can stop below the peak
  // (seen 1e-6..2e-5 low for zeta = 1e-6..1e-4). The peak is within a few zeta w of the damped
  // frequency, where sigma_max is unimodal: search there directly.
  bool raised = false;
  for (Index i = 0; i < poles.size(); ++i) {
    const Complex l = poles[i];
    if (!(l.imag() > 0.0) || std::abs(l.real()) > kLightDamping * std::abs(l)) continue;
    const double half = 20.0 * std::abs(l.real()) + 1e-12 * l.imag();
    for (const double centre : {l.imag(), *peak}) {
      if (!(std::abs(centre - l.imag()) <= half)) continue;  // the peak only when it is this resonance
      double at = centre;
      const double g = golden_section_peak(std::max(0.0, centre - half), centre + half, &at);
      if (g > *gamma) *gamma = g, *peak = at, raised = true;
      if (centre == *peak) break;
    }
  }
  return raised;
}

HinfSummary HinfSolver::norm(const StateSpace& sys) {
  sys.validate();
  HinfSummary summary;
  summary.options = options_;
  if (sys.states() == 0) {
    summary.status = HinfStatus::kStable;
    summary.value = max_singular_value(ConstMatrixRef(sys.D));
    summary.peak_frequency = kInf;
    summary.spectral_abscissa = -kInf;
    return summary;
  }
  // Poles from the Hessenberg form the frequency response needs anyway: one reduction, not two,
  // and an eigenvalue-only QR on it (no Schur form is needed).
  response_.reset(sys);
  pole_hessenberg_ = response_.hessenberg();
  if (!hessenberg_eigenvalues(pole_hessenberg_, poles_)) {
    // The QR ran out of iterations: take the robust solver's eigenvalues instead.
    if (!pole_solver_.compute(sys.A)) {
      summary.status = HinfStatus::kFailed;
      return summary;
    }
    poles_ = pole_solver_.eigenvalues();
  }
  summary.spectral_abscissa = poles_.real().maxCoeff();
  if (!(summary.spectral_abscissa < -options_.stability_margin * sys.A.norm())) {
    summary.status = std::abs(summary.spectral_abscissa) < options_.stability_margin * sys.A.norm()
                         ? HinfStatus::kMarginal
                         : HinfStatus::kUnstable;
    summary.value = kInf;
    return summary;
  }
  return iterate(sys, poles_);
}

HinfSummary HinfSolver::norm_of_stable(const StateSpace& sys, const Eigen::Ref<const ComplexVector>& poles) {
  response_.reset(sys);
  return iterate(sys, poles);
}

HinfSummary HinfSolver::iterate(const StateSpace& sys, const Eigen::Ref<const ComplexVector>& poles) {
  HinfSummary summary;
  summary.options = options_;
  summary.spectral_abscissa = poles.size() ? poles.real().maxCoeff() : -kInf;

  // Start: the gain at infinity, at zero, and at every pole's natural and damped frequency.
  double gamma_lb = response_.gain_at_infinity();
  double peak = kInf;
  auto consider = [&](double w) {
    const double g = response_.max_singular_value(w);
    if (g > gamma_lb) {
      gamma_lb = g;
      peak = w;
    }
  };
  consider(0.0);
  // Bruinsma-Steinbuch's start: the pole with the largest |Im / (Re |lambda|)| (the most resonant),
  // else the largest |lambda|. Its damped frequency is tried too; the iteration does the rest.
  Index pick = -1;
  double best_score = -1.0;
  bool any_complex = false;
  for (Index i = 0; i < poles.size(); ++i) any_complex = any_complex || poles[i].imag() != 0.0;
  for (Index i = 0; i < poles.size(); ++i) {
    const double magnitude = std::abs(poles[i]);
    if (magnitude == 0.0) continue;
    const double score = any_complex ? std::abs(poles[i].imag() / (poles[i].real() * magnitude)) : magnitude;
    if (score > best_score) {
      best_score = score;
      pick = i;
    }
  }
  if (pick >= 0) {
    consider(std::abs(poles[pick]));
    if (poles[pick].imag() != 0.0) consider(std::abs(poles[pick].imag()));
  }
  // A start at (or just above) sigma_max(D) leaves R = gamma^2 I - D^T D near singular, and the
  // Hamiltonian test at that level can miss a finite peak that exceeds it only slightly. Then try
  // every pole's natural and damped frequency (n cheap evaluations) before iterating.
  if (gamma_lb <= response_.gain_at_infinity() * (1.0 + 1e-3)) {
    for (Index i = 0; i < poles.size(); ++i) {
      if (poles[i].imag() < 0.0) continue;  // its conjugate gives the same frequencies
      const double magnitude = std::abs(poles[i]);
      if (magnitude == 0.0) continue;
      bool repeated = false;  // a repeated pole (common in block-diagonal loops) adds nothing
      for (Index j = 0; j < i && !repeated; ++j) repeated = std::abs(poles[j] - poles[i]) <= 1e-12 * magnitude;
      if (repeated) continue;
      consider(magnitude);
      if (poles[i].imag() != 0.0 && poles[i].imag() != magnitude) consider(poles[i].imag());
    }
  }
  for (double w : start_frequencies_)
    if (w >= 0.0 && std::isfinite(w)) consider(w);
  if (gamma_lb == 0.0) {
    // sigma_max vanished at every start frequency: a zero transfer matrix unless B or C hides it.
    if (sys.B.isZero(0.0) || sys.C.isZero(0.0)) {
      summary.status = HinfStatus::kStable;
      summary.value = 0.0;
      summary.peak_frequency = 0.0;
      return summary;
    }
    gamma_lb = std::numeric_limits<double>::min();
  }

  // Each new best is first climbed to its local peak, so the level-set test that follows usually
  // proves it global: one Hamiltonian test where Bruinsma-Steinbuch's quadratic step needs two.
  if (std::isfinite(peak) && peak > 0.0) climb_to_local_peak(&gamma_lb, &peak, kClimbEvaluations);
  int polishes = 0;
  for (int iteration = 1; iteration <= options_.max_iterations; ++iteration) {
    summary.iterations = iteration;
    const double gamma = (1.0 + options_.tolerance) * gamma_lb;
    if (!imaginary_axis_frequencies(sys, gamma, candidates_)) {
      summary.status = HinfStatus::kFailed;
      summary.value = gamma_lb;
      summary.peak_frequency = peak;
      return summary;
    }
    double frequency = peak;
    const double best = candidates_.size() <= 1 ? -kInf : best_over_candidates(candidates_, &frequency);
    if (!(best > gamma)) {
      // Converged by the level-set test; a lightly damped peak can still hide above it. A polish that
      // gains more than the tolerance re-enters the iteration at the new level.
      const double before = gamma_lb;
      if (polishes++ < 2 && polish_lightly_damped(poles, &gamma_lb, &peak) &&
          gamma_lb > (1.0 + options_.tolerance) * before)
        continue;
      summary.status = HinfStatus::kStable;
      summary.value = gamma_lb;
      summary.peak_frequency = peak;
      return summary;
    }
    gamma_lb = best;
    peak = frequency;
    if (peak > 0.0) climb_to_local_peak(&gamma_lb, &peak, kClimbEvaluations);
  }
  summary.status = HinfStatus::kFailed;
  summary.value = gamma_lb;
  summary.peak_frequency = peak;
  return summary;
}

template <class Reduction>
bool HinfSolver::reduce_skew(Reduction& reduction, const StateSpace& sys, ComplexVector& mu, double* floor) {
  reduction.resize(sys.states());
  if constexpr (Reduction::kStates == Eigen::Dynamic)
    squared_blocks(sys, reduction.w11(), reduction.w12(), reduction.w21());
  else
    fixed_squared_blocks<Reduction::kStates>(sys, reduction.w11(), reduction.w12(), reduction.w21());
  if (!reduction.reduce()) return false;
  mu = reduction.eigenvalues();
  *floor = 1e3 * kEps * reduction.scale();
  return true;
}

bool HinfSolver::squared_eigenvalues(const StateSpace& sys, double gamma, ComplexVector& mu, double* floor) {
  factor_hamiltonian(sys, gamma);
  switch (sys.states()) {
    case 8:
      return reduce_skew(skew_->order8, sys, mu, floor);
    case 10:
      return reduce_skew(skew_->order10, sys, mu, floor);
    case 24:
      return reduce_skew(skew_->order24, sys, mu, floor);
    case 30:
      return reduce_skew(skew_->order30, sys, mu, floor);
    default:
      return reduce_skew(skew_->dynamic, sys, mu, floor);
  }
}

bool HinfSolver::build_reciprocal(const StateSpace& sys) {
  // sigma(G(1/jw)) = sigma(conj G(j/w)), and A^-1 is stable with A: the norm and the crossings (at
  // 1/w) are G's. The eigenvalues of the reciprocal's H(gamma) are 1/lambda.
  const Index n = sys.states();
  a_lu_.compute(sys.A);
  // A^-1 and A^-1 B from P A = L U by substitution in place (Eigen's inverse() and solve() allocate).
  const auto& to_row = a_lu_.permutationP().indices();
  const Matrix& lu = a_lu_.matrixLU();
  auto solve_in_place = [&](Matrix& x) {
    for (Index col = 0; col < x.cols(); ++col) {
      auto v = x.col(col);
      for (Index i = 1; i < n; ++i) v[i] -= lu.row(i).head(i).dot(v.head(i));
      for (Index i = n - 1; i >= 0; --i) v[i] = (v[i] - lu.row(i).tail(n - 1 - i).dot(v.tail(n - 1 - i))) / lu(i, i);
    }
  };
  reciprocal_.A.setZero(n, n);
  for (Index i = 0; i < n; ++i) reciprocal_.A(to_row[i], i) = 1.0;
  solve_in_place(reciprocal_.A);
  if (!reciprocal_.A.allFinite()) return false;
  reciprocal_.B.resize(n, sys.inputs());
  for (Index i = 0; i < n; ++i) reciprocal_.B.row(to_row[i]) = sys.B.row(i);
  solve_in_place(reciprocal_.B);
  reciprocal_.C.resize(sys.outputs(), n);
  reciprocal_.C.noalias() = -sys.C * reciprocal_.A;
  reciprocal_.D = sys.D;
  reciprocal_.D.noalias() += reciprocal_.C * sys.B;  // D - C A^-1 B = G(0)
  return reciprocal_.B.allFinite() && reciprocal_.C.allFinite() && reciprocal_.D.allFinite();
}

bool HinfSolver::split_certifies() const {
  // mu carries an absolute error ~ floor, so sys's list is trusted for |mu| >= 100 floor and the
  // reciprocal's (nu = 1/mu) for |nu| >= 100 floor'. Split the spectrum at S between the two ranges:
  // the fast part (|mu| >= S) from sys, the slow part (|nu| > 1/S) from the reciprocal. Every
  // eigenvalue is counted exactly once when the two parts hold n together and none lies near S.
  const double trust_direct = 100.0 * direct_floor_, trust_reciprocal = 100.0 * reciprocal_floor_;
  if (!(16.0 * trust_direct * trust_reciprocal <= 1.0)) return false;  // no overlap: stiff at both ends
  const double split = std::sqrt(trust_direct / trust_reciprocal);
  const Index n = direct_mu_.size();
  Index counted = 0;
  for (const Complex& mu : direct_mu_) {
    const double magnitude = std::abs(mu);
    if (magnitude > 0.5 * split && magnitude < 2.0 * split) return false;
    if (magnitude < split) continue;
    if (near_axis(mu, direct_floor_)) return false;
    ++counted;
  }
  for (const Complex& nu : reciprocal_mu_) {
    const double magnitude = std::abs(nu);
    if (magnitude > 0.5 / split && magnitude < 2.0 / split) return false;
    if (magnitude < 1.0 / split) continue;
    if (near_axis(nu, reciprocal_floor_)) return false;
    ++counted;
  }
  return counted == n && reciprocal_mu_.size() == n;
}

bool HinfSolver::certify_below(const StateSpace& sys, double gamma) {
  certificate_path_ = CertificatePath::kNone;
  if (!(gamma > 0.0)) return false;
  if (!sys.D.isZero(0.0) && !(max_singular_value(ConstMatrixRef(sys.D)) < gamma)) return false;
  if (squared_eigenvalues(sys, gamma, direct_mu_, &direct_floor_)) {
    bool any_near = false;
    for (const Complex& mu : direct_mu_) any_near = any_near || near_axis(mu, direct_floor_);
    if (!any_near) {
      certificate_path_ = CertificatePath::kSquared;
      return true;
    }
    // Squaring loses the small eigenvalues of stiff systems (a pole near 0 beside a fast one): the
    // reciprocal system has them large, to full relative accuracy. Its G(0) must clear gamma with
    // room, or R = gamma^2 I - D^T D leaves its H(gamma) ill-conditioned.
    if (build_reciprocal(sys)) {
      const double d_ratio = reciprocal_.D.norm() / gamma;  // ||.||_F >= sigma_max: conservative, no allocation
      if (1.0 - d_ratio * d_ratio >= kPencilThreshold &&
          squared_eigenvalues(reciprocal_, gamma, reciprocal_mu_, &reciprocal_floor_) && split_certifies()) {
        certificate_path_ = CertificatePath::kReciprocal;
        return true;
      }
    }
  }
  // Stiff at both ends, or a crossing-sized eigenvalue near the axis: settle it with the unsquared
  // Hamiltonian before anyone pays for a full norm.
  build_hamiltonian(sys, gamma);
  balance(hamiltonian_);
  if (!hamiltonian_solver_.compute(hamiltonian_)) return false;
  const double floor = 100.0 * kEps * hamiltonian_.cwiseAbs().rowwise().sum().maxCoeff();
  // The squared test's band: near a peak two crossings of an ill-conditioned H are a rounding error
  // apart and pass for a mirror pair, so only an eigenvalue clearly off the axis certifies.
  const ComplexVector& ev = hamiltonian_solver_.eigenvalues();
  const double band = std::max(options_.imaginary_tolerance, kNearAxis);
  for (Index i = 0; i < ev.size(); ++i)
    if (maybe_imaginary(ev, i, band, floor)) return false;
  certificate_path_ = CertificatePath::kUnsquared;
  return true;
}

bool HinfSolver::exceeds(const StateSpace& sys, double gamma) {
  sys.validate();
  if (sys.states() > 0 && !is_hurwitz(sys.A, options_.stability_margin)) return true;
  response_.reset(sys);
  if (gamma < response_.gain_at_infinity()) return true;
  if (sys.states() == 0) return false;
  if (!(gamma > 0.0)) return !(sys.B.isZero(0.0) || sys.C.isZero(0.0)) || response_.gain_at_infinity() > 0.0;
  if (!imaginary_axis_frequencies(sys, gamma, candidates_)) return true;  // cannot certify
  if (candidates_.size() <= 1 && response_.max_singular_value(0.0) <= gamma) return false;
  double frequency = 0.0;
  return best_over_candidates(candidates_, &frequency) > gamma;
}

HinfSummary hinf_norm(const StateSpace& sys, const HinfOptions& options) {
  HinfSolver solver(options);
  return solver.norm(sys);
}

bool exceeds(const StateSpace& sys, double gamma, const HinfOptions& options) {
  HinfSolver solver(options);
  return solver.exceeds(sys, gamma);
}

}  // namespace dyra
