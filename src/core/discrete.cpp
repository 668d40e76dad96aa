#include "dyra/core/discrete.hpp"

#include <fmt/format.h>

#include <Eigen/LU>
#include <cmath>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

namespace dyra {

StateSpace zoh_discretize(const StateSpace& sys, double ts) {
  sys.validate();
  if (!(std::isfinite(ts) && ts > 0.0 && ts <= kMaxSamplingTime))
    throw std::invalid_argument(
        fmt::format("zoh_discretize: ts = {}: expected a sampling time in (0, {}] s", ts, kMaxSamplingTime));
  const Index n = sys.states(), m = sys.inputs();
  Matrix augmented = Matrix::Zero(n + m, n + m);
  augmented.topLeftCorner(n, n) = sys.A * ts;
  augmented.topRightCorner(n, m) = sys.B * ts;
  const Matrix e = augmented.exp();
  return StateSpace(e.topLeftCorner(n, n), e.topRightCorner(n, m), sys.C, sys.D);
}

double spectral_radius(ConstMatrixRef a) {
  if (a.rows() == 0) return 0.0;
  EigenvalueSolver solver(a.rows());
  if (!solver.compute(a)) return std::numeric_limits<double>::quiet_NaN();
  return solver.eigenvalues().cwiseAbs().maxCoeff();
}

bool is_schur_stable(ConstMatrixRef a, double margin) {
  const double rho = spectral_radius(a);
  return rho < 1.0 - margin;
}

StateSpace cayley_to_continuous(const StateSpace& d) {
  d.validate();
  const Index n = d.states();
  const Matrix shifted = d.A + Matrix::Identity(n, n);
  Eigen::PartialPivLU<Matrix> lu(shifted);
  if (n > 0 && !(std::abs(lu.determinant()) > 0.0 && 1.0 / lu.rcond() < 1e14))
    throw std::invalid_argument("cayley_to_continuous: A + I is singular (a pole at z = -1)");
  const Matrix inv = n > 0 ? lu.inverse() : Matrix(0, 0);
  const double r2 = std::sqrt(2.0);
  StateSpace c;
  c.A = inv * (d.A - Matrix::Identity(n, n));
  c.B = r2 * inv * d.B;
  c.C = r2 * d.C * inv;
  c.D = d.D - d.C * inv * d.B;
  return c;
}

HinfSummary discrete_hinf_norm(const StateSpace& sys, const HinfOptions& options) {
  sys.validate();
  HinfSummary s;
  s.options = options;
  const double rho = spectral_radius(sys.A);
  if (!(rho < 1.0 - options.stability_margin)) {
    s.status = HinfStatus::kUnstable;
    s.value = std::numeric_limits<double>::infinity();
    s.spectral_abscissa = rho;  // for a discrete system: the spectral radius
    return s;
  }
  s = hinf_norm(cayley_to_continuous(sys), options);
  // z = (1 + jw)/(1 - jw) = e^{j theta} with theta = 2 atan(w).
  s.peak_frequency = std::isinf(s.peak_frequency) ? M_PI : 2.0 * std::atan(s.peak_frequency);
  s.spectral_abscissa = rho;
  return s;
}

}  // namespace dyra
