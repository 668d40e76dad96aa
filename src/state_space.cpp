#include "dyra/state_space.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace dyra {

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
  rhs_.resize(n, sys.inputs());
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
  rhs_.real() = b_tilde_;
  rhs_.imag().setZero();
  // Gaussian elimination with partial pivoting; only the subdiagonal needs eliminating.
  for (Index k = 0; k + 1 < n; ++k) {
    if (std::abs(lu_(k + 1, k)) > std::abs(lu_(k, k))) {
      for (Index j = k; j < n; ++j) std::swap(lu_(k, j), lu_(k + 1, j));
      rhs_.row(k).swap(rhs_.row(k + 1));
    }
    if (lu_(k, k) == Complex(0.0, 0.0)) return false;
    const Complex factor = lu_(k + 1, k) * (1.0 / lu_(k, k));
    lu_(k + 1, k) = 0.0;
    for (Index j = k + 1; j < n; ++j) lu_(k + 1, j) -= factor * lu_(k, j);
    rhs_.row(k + 1) -= factor * rhs_.row(k);
  }
  // Singular to working precision: a pivot negligible against the matrix scale.
  const double scale = std::max(std::abs(omega), hessenberg_.cwiseAbs().maxCoeff());
  for (Index k = 0; k < n; ++k)
    if (std::abs(lu_(k, k)) <= std::numeric_limits<double>::epsilon() * scale * 1e-3) return false;
  for (Index k = n - 1; k >= 0; --k) {
    for (Index j = k + 1; j < n; ++j) rhs_.row(k) -= lu_(k, j) * rhs_.row(j);
    rhs_.row(k) *= 1.0 / lu_(k, k);
  }
  out.noalias() = c_tilde_ * rhs_;
  out += d_;
  return true;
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
