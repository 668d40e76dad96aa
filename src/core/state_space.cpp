#include "dyra/core/state_space.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace dyra {

namespace {
constexpr double kInfinity = std::numeric_limits<double>::infinity();
// A pivot below this fraction of the matrix scale triggers iterative refinement of G(jw).
constexpr double kRefinePivot = 1e-6;
// Squared moduli inside this range are exact to a rounding: no overflow, no loss to underflow.
constexpr double kSquaredMin = 1e-290, kSquaredMax = 1e290;

// |z|^2 as re^2 + im^2 (libstdc++'s std::norm squares std::abs, a hypot).
double squared_modulus(const Complex& z) { return z.real() * z.real() + z.imag() * z.imag(); }

// |a| > |b| without hypot where the squares are safe: the pivot choice of every evaluation.
bool larger_modulus(const Complex& a, const Complex& b) {
  const double sa = squared_modulus(a), sb = squared_modulus(b);
  if (sa > kSquaredMin && sa < kSquaredMax && sb > kSquaredMin && sb < kSquaredMax) return sa > sb;
  return std::abs(a) > std::abs(b);
}
}  // namespace

void check_size(const char* what, Index expected_rows, Index expected_cols, Index rows, Index cols) {
  if (rows != expected_rows || cols != expected_cols) {
    throw std::invalid_argument(
        fmt::format("{}: expected {}x{}, got {}x{}", what, expected_rows, expected_cols, rows, cols));
  }
}

namespace {
// sigma_max through the smaller Gram matrix: its largest eigenvalue is accurate to a few ulps
// relative, which is all the H-infinity iteration needs (small singular values are not used).
template <typename M>
double gram_max_singular_value(const M& m) {
  if (m.size() == 0) return 0.0;
  if (m.cols() == 1) return m.col(0).norm();
  if (m.rows() == 1) return m.row(0).norm();
  using Scalar = typename M::Scalar;
  using Gram = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  Gram gram = m.cols() <= m.rows() ? Gram(m.adjoint() * m) : Gram(m * m.adjoint());
  if (gram.rows() == 2) {
    // Closed form for 2x2 Hermitian: (t + sqrt(t^2 - 4 det)) / 2, written without cancellation.
    const double a = std::real(gram(0, 0)), d = std::real(gram(1, 1));
    const double b2 = std::norm(gram(0, 1));
    const double half_diff = 0.5 * (a - d);
    return std::sqrt(0.5 * (a + d) + std::sqrt(half_diff * half_diff + b2));
  }
  Eigen::SelfAdjointEigenSolver<Gram> solver(gram, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, solver.eigenvalues().maxCoeff()));
}

// The Gram matrix squares the entries, so sigma_max outside about [1e-150, 1e150] over- or underflows
// there: such a matrix is scaled by its largest entry first (a rare path, which may allocate).
template <typename M, typename Unscaled>
double range_safe(const M& m, double value, Unscaled unscaled) {
  if (value >= 1e-150 && value <= 1e150) return value;
  if (m.hasNaN()) return std::numeric_limits<double>::quiet_NaN();
  const double scale = m.cwiseAbs().maxCoeff();
  if (scale == 0.0 || std::isinf(scale)) return scale;
  using Plain = typename M::PlainObject;
  const Plain scaled = m / scale;
  return scale * unscaled(scaled);
}
}  // namespace

double max_singular_value(const Eigen::Ref<const ComplexMatrix>& m) {
  auto unscaled = [](const auto& x) { return gram_max_singular_value(x); };
  return range_safe(m, unscaled(m), unscaled);
}
double max_singular_value(ConstMatrixRef m) {
  auto unscaled = [](const auto& x) { return gram_max_singular_value(x); };
  return range_safe(m, unscaled(m), unscaled);
}

StateSpace::StateSpace(Matrix a, Matrix b, Matrix c, Matrix d)
    : A(std::move(a)), B(std::move(b)), C(std::move(c)), D(std::move(d)) {
  validate();
}

void StateSpace::validate() const {
  const Index n = A.rows();
  check_size("StateSpace A", n, n, A);
  check_size("StateSpace B", n, B.cols(), B);
  check_size("StateSpace C", C.rows(), n, C);
  check_size("StateSpace D", C.rows(), B.cols(), D);
}

EigenvalueSolver::EigenvalueSolver(Index size)
    : real_(size), complex_(size), transposed_(size, size), complex_matrix_(size, size), values_(size) {}

bool EigenvalueSolver::compute(ConstMatrixRef a) {
  const Index n = a.rows();
  attempts_ = 1;
  real_.setMaxIterations(40 * n);
  real_.compute(a, false);
  if (real_.info() == Eigen::Success) {
    values_ = real_.eigenvalues();
    return true;
  }
  attempts_ = 2;
  real_.setMaxIterations(4000 * n);
  real_.compute(a, false);
  if (real_.info() == Eigen::Success) {
    values_ = real_.eigenvalues();
    return true;
  }
  attempts_ = 3;
  transposed_ = a.transpose();
  real_.compute(transposed_, false);
  if (real_.info() == Eigen::Success) {
    values_ = real_.eigenvalues();
    return true;
  }
  attempts_ = 4;
  complex_matrix_.real() = a;
  complex_matrix_.imag().setZero();
  complex_.compute(complex_matrix_, false);
  if (complex_.info() != Eigen::Success) return false;
  values_ = complex_.eigenvalues();
  return true;
}

void balance(MatrixRef a) {
  constexpr double kRadix = 2.0;
  const double small = std::numeric_limits<double>::min() / std::numeric_limits<double>::epsilon();
  const double large = 1.0 / small;
  const Index n = a.rows();
  bool changed = true;
  for (int sweep = 0; changed && sweep < 100; ++sweep) {
    changed = false;
    for (Index i = 0; i < n; ++i) {
      double c = 0.0, r = 0.0;
      for (Index k = 0; k < n; ++k)
        if (k != i) c += a(k, i) * a(k, i), r += a(i, k) * a(i, k);
      c = std::sqrt(c);
      r = std::sqrt(r);
      if (c == 0.0 || r == 0.0 || !std::isfinite(c + r)) continue;
      const double before = c + r;
      double f = 1.0;
      while (c < r / kRadix && std::max(f, c) < large / kRadix && r > small * kRadix) {
        f *= kRadix;
        c *= kRadix;
        r /= kRadix;
      }
      while (c / kRadix >= r && r < large / kRadix && std::min(f, c) > small * kRadix) {
        f /= kRadix;
        c /= kRadix;
        r *= kRadix;
      }
      if (c + r >= 0.95 * before) continue;
      changed = true;
      a.row(i) /= f;
      a.col(i) *= f;
    }
  }
}

double spectral_abscissa(ConstMatrixRef a) {
  if (a.rows() == 0) return -std::numeric_limits<double>::infinity();
  EigenvalueSolver solver(a.rows());
  if (!solver.compute(a)) return std::numeric_limits<double>::quiet_NaN();
  return solver.eigenvalues().real().maxCoeff();
}

void FrequencyResponse::reset(const StateSpace& sys) {
  sys.validate();
  const Index n = sys.states();
  if (n > 0) {
    decomposition_.compute(sys.A);
    hessenberg_ = decomposition_.matrixH();
    // Zero the part below the subdiagonal exactly; the LU below relies on it.
    for (Index j = 0; j < n; ++j)
      for (Index i = j + 2; i < n; ++i) hessenberg_(i, j) = 0.0;
    q_.resize(n, n);
    decomposition_.matrixQ().evalTo(q_, q_workspace_);
    b_tilde_.noalias() = q_.transpose() * sys.B;
    c_tilde_.resize(sys.outputs(), n);
    c_tilde_.real().noalias() = sys.C * q_;
    c_tilde_.imag().setZero();
  } else {
    hessenberg_.resize(0, 0);
    b_tilde_.resize(0, sys.inputs());
    c_tilde_.resize(sys.outputs(), 0);
  }
  d_ = sys.D.cast<Complex>();
  lu_.resize(n, n);
  pivot_inverse_.resize(n);
  rhs_.resize(n, sys.inputs());
  a_ = sys.A;
  b_ = sys.B;
  swapped_.assign(static_cast<std::size_t>(n), 0);
  x_.resize(n, sys.inputs());
  residual_.resize(n, sys.inputs());
  correction_.resize(n, sys.inputs());
  response_.resize(sys.outputs(), sys.inputs());
  gain_at_infinity_ = sys.D.isZero(0.0) ? 0.0 : dyra::max_singular_value(d_, gram_, gram_solver_);
}

namespace {
double unscaled_max_singular_value(const ComplexMatrix& m, ComplexMatrix& gram,
                                   Eigen::SelfAdjointEigenSolver<ComplexMatrix>& solver) {
  if (m.size() == 0) return 0.0;
  if (m.cols() == 1) return m.col(0).norm();
  if (m.rows() == 1) return m.row(0).norm();
  const bool tall = m.cols() <= m.rows();
  if ((tall ? m.cols() : m.rows()) == 2) {
    // 2x2 Gram matrix [a b; b* d]: lambda_max = (a + d)/2 + sqrt(((a - d)/2)^2 + |b|^2).
    double a, d, b2;
    if (tall) {
      a = m.col(0).squaredNorm();
      d = m.col(1).squaredNorm();
      b2 = std::norm(m.col(0).dot(m.col(1)));
    } else {
      a = m.row(0).squaredNorm();
      d = m.row(1).squaredNorm();
      b2 = std::norm(m.row(0).conjugate().dot(m.row(1).conjugate()));
    }
    const double half_diff = 0.5 * (a - d);
    return std::sqrt(0.5 * (a + d) + std::sqrt(half_diff * half_diff + b2));
  }
  if (tall) {
    gram.noalias() = m.adjoint() * m;
  } else {
    gram.noalias() = m * m.adjoint();
  }
  solver.compute(gram, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, solver.eigenvalues().maxCoeff()));
}
}  // namespace

double max_singular_value(const ComplexMatrix& m, ComplexMatrix& gram,
                          Eigen::SelfAdjointEigenSolver<ComplexMatrix>& solver) {
  return range_safe(m, unscaled_max_singular_value(m, gram, solver),
                    [&](const ComplexMatrix& x) { return unscaled_max_singular_value(x, gram, solver); });
}

bool FrequencyResponse::evaluate(double omega, ComplexMatrix& out) {
  const Index n = hessenberg_.rows();
  const Index m = b_tilde_.cols();
  out.resize(c_tilde_.rows(), m);
  if (n == 0) {
    out = d_;
    return true;
  }
  // lu = jw I - H, upper Hessenberg.
  for (Index j = 0; j < n; ++j) {
    const Index last = std::min(n - 1, j + 1);
    for (Index i = 0; i <= last; ++i) lu_(i, j) = Complex(-hessenberg_(i, j), 0.0);
    lu_(j, j) += Complex(0.0, omega);
  }
  // Gaussian elimination with partial pivoting; only the subdiagonal needs eliminating. The
  // multipliers stay in the subdiagonal and the swaps in swapped_, for the refinement below.
  for (Index k = 0; k + 1 < n; ++k) {
    swapped_[k] = larger_modulus(lu_(k + 1, k), lu_(k, k));
    if (swapped_[k])
      for (Index j = k; j < n; ++j) std::swap(lu_(k, j), lu_(k + 1, j));
    if (lu_(k, k) == Complex(0.0, 0.0)) return false;
    pivot_inverse_[k] = 1.0 / lu_(k, k);  // row k is final: the solves reuse it
    const Complex factor = lu_(k + 1, k) * pivot_inverse_[k];
    lu_(k + 1, k) = factor;
    for (Index j = k + 1; j < n; ++j) lu_(k + 1, j) -= factor * lu_(k, j);
  }
  // Singular to working precision: a pivot negligible against the matrix scale.
  const double scale = std::max(std::abs(omega), hessenberg_.cwiseAbs().maxCoeff());
  double smallest_squared = kInfinity;
  for (Index k = 0; k < n; ++k) smallest_squared = std::min(smallest_squared, squared_modulus(lu_(k, k)));
  double smallest = std::sqrt(smallest_squared);
  if (!(smallest_squared > kSquaredMin && smallest_squared < kSquaredMax)) {
    smallest = kInfinity;
    for (Index k = 0; k < n; ++k) smallest = std::min(smallest, std::abs(lu_(k, k)));
  }
  if (smallest <= std::numeric_limits<double>::epsilon() * scale * 1e-3) return false;
  pivot_inverse_[n - 1] = 1.0 / lu_(n - 1, n - 1);
  rhs_.real() = b_tilde_;
  rhs_.imag().setZero();
  hessenberg_solve(rhs_);
  // Near a lightly damped pole the solve's error eps ||A|| ||(jw I - A)^-1|| can reach 1e-5 relative
  // on a non-normal A (and the Hessenberg form itself is exact only to eps ||A||). When a pivot says
  // the system is that ill-conditioned, refine against the original A with residuals in long double.
  if (smallest < kRefinePivot * scale) {
    for (int step = 0; step < 2; ++step) {
      x_.noalias() = q_ * rhs_;  // X = Q Y in the original coordinates
      for (Index i = 0; i < n; ++i)
        for (Index c = 0; c < m; ++c) {
          // r = B - (jw I - A) X = B - jw X + A X.
          long double re = static_cast<long double>(b_(i, c)) + static_cast<long double>(omega) * x_(i, c).imag();
          long double im = -static_cast<long double>(omega) * x_(i, c).real();
          for (Index k = 0; k < n; ++k) {
            const long double a = a_(i, k);
            re += a * x_(k, c).real();
            im += a * x_(k, c).imag();
          }
          residual_(i, c) = Complex(static_cast<double>(re), static_cast<double>(im));
        }
      correction_.noalias() = q_.transpose() * residual_;
      hessenberg_solve(correction_);
      rhs_ += correction_;
    }
  }
  out.noalias() = c_tilde_ * rhs_;
  out += d_;
  return true;
}

void FrequencyResponse::hessenberg_solve(ComplexMatrix& y) const {
  // Column by column in scalars: with 1 to 4 inputs, a row expression costs more to set up than
  // its arithmetic. The same operations in the same order as row operations would do.
  const Index n = hessenberg_.rows();
  for (Index c = 0; c < y.cols(); ++c) {
    Complex* x = y.col(c).data();
    for (Index k = 0; k + 1 < n; ++k) {
      if (swapped_[k]) std::swap(x[k], x[k + 1]);
      x[k + 1] -= lu_(k + 1, k) * x[k];
    }
    for (Index k = n - 1; k >= 0; --k) {
      Complex sum = x[k];
      for (Index j = k + 1; j < n; ++j) sum -= lu_(k, j) * x[j];
      x[k] = sum * pivot_inverse_[k];
    }
  }
}

double FrequencyResponse::max_singular_value(double omega) {
  if (!evaluate(omega, response_)) return std::numeric_limits<double>::infinity();
  return dyra::max_singular_value(response_, gram_, gram_solver_);
}

}  // namespace dyra

namespace dyra {
bool is_hurwitz(ConstMatrixRef a, double relative_margin, double* abscissa) {
  const double value = spectral_abscissa(a);
  if (abscissa) *abscissa = value;
  if (a.rows() == 0) return true;
  return value < -relative_margin * a.norm();
}

std::string hurwitz_failure(ConstMatrixRef a, double relative_margin, double abscissa) {
  if (std::isnan(abscissa)) return "eigenvalues not computable (non-finite entries or no convergence)";
  return fmt::format("spectral abscissa {:.6g}; expected < -{:g} ||A||_F = {:.6g}", abscissa, relative_margin,
                     -relative_margin * a.norm());
}
}  // namespace dyra
