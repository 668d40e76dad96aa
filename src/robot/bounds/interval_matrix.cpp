#include "robot/bounds/interval_matrix.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <limits>

namespace dyra::proven {

namespace {

using boost::numeric::square;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Per-thread scratch, grown on first use and then reused (no allocation per box).
struct Scratch {
  Eigen::MatrixXd mid, rad, R, estimate, centre, Xc, part, gram;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> gram_eigen;
  IntervalMatrix A, L, residual;
  std::vector<Interval> x;
  void size(int r, int c) {
    if (mid.rows() != r || mid.cols() != c) {
      mid.resize(r, c);
      rad.resize(r, c);
    }
  }
};

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

void reshape(IntervalMatrix& m, int r, int c) {
  m.rows = r;
  m.cols = c;
  if (m.a.size() < static_cast<std::size_t>(r) * c) m.a.resize(static_cast<std::size_t>(r) * c);
}

// mid and rad with [A] inside mid +- rad (upward rounding: rad covers both ends).
void midpoint_radius(const IntervalMatrix& A, Eigen::MatrixXd& mid, Eigen::MatrixXd& rad) {
  mid.resize(A.rows, A.cols);
  rad.resize(A.rows, A.cols);
  for (int i = 0; i < A.rows; ++i)
    for (int j = 0; j < A.cols; ++j) {
      const double lo = A(i, j).lower(), hi = A(i, j).upper();
      const double m = 0.5 * lo + 0.5 * hi;
      mid(i, j) = m;
      rad(i, j) = std::max(sub_up(hi, m), sub_up(m, lo));
    }
}

// sqrt(||B||_1 ||B||_inf) >= ||B||_2 for B >= 0 entrywise, rounded up.
double nonnegative_norm_upper(const Eigen::MatrixXd& B) {
  double one = 0.0, inf = 0.0;
  for (int j = 0; j < B.cols(); ++j) {
    double s = 0.0;
    for (int i = 0; i < B.rows(); ++i) s = add_up(s, B(i, j));
    one = std::max(one, s);
  }
  for (int i = 0; i < B.rows(); ++i) {
    double s = 0.0;
    for (int j = 0; j < B.cols(); ++j) s = add_up(s, B(i, j));
    inf = std::max(inf, s);
  }
  return sqrt_up(mul_up(one, inf));
}

// Interval Cholesky of a symmetric interval matrix: true only when every pivot is proven > 0, so
// that every symmetric matrix inside is positive definite.
bool proven_positive_definite(const IntervalMatrix& S, IntervalMatrix& L) {
  const int n = S.rows;
  reshape(L, n, n);
  for (int j = 0; j < n; ++j) {
    Interval d = S(j, j);
    for (int k = 0; k < j; ++k) d -= square(L(j, k));
    if (!(d.lower() > 0.0)) return false;
    L(j, j) = boost::numeric::sqrt(d);
    for (int i = j + 1; i < n; ++i) {
      Interval v = S(i, j);
      for (int k = 0; k < j; ++k) v -= L(i, k) * L(j, k);
      L(i, j) = v / L(j, j);
    }
  }
  return true;
}

// Verified upper bound of ||A||_2 for a point matrix: s with s^2 I - A^T A proven definite, from
// the estimate sqrt(lambda_max(A^T A)) (a symmetric eigenproblem of A's column count, where an SVD
// of a tall matrix costs a QR first); the Frobenius norm if that fails. A^T A is formed in double:
// each entry is a dot product of length m = rows, within gamma_m (|A|^T |A|)_ij of the exact one
// (gamma_m = m u / (1 - m u), any order of summation, fused or not), so ||G - A^T A||_2 <=
// gamma_m ||A||_F^2 =: e, and (s^2 - e) I - G definite proves s^2 I - A^T A definite.
double point_norm_upper(const Eigen::MatrixXd& A) {
  Scratch& s = scratch();
  if (A.size() == 0) return 0.0;
  double frobenius2 = 0.0;
  for (Eigen::Index k = 0; k < A.size(); ++k) frobenius2 = add_up(frobenius2, mul_up(A.data()[k], A.data()[k]));
  const double frobenius = sqrt_up(frobenius2);
  if (A.rows() == 1 || A.cols() == 1) return frobenius;  // a vector: its 2-norm
  const int n = static_cast<int>(A.cols());
  s.gram.noalias() = A.transpose() * A;
  s.gram_eigen.compute(s.gram, Eigen::EigenvaluesOnly);
  const double sigma = std::sqrt(std::max(0.0, s.gram_eigen.eigenvalues()(n - 1)));
  if (!(sigma > 0.0)) return frobenius;  // A = 0 exactly, or an estimate too small to verify
  const double mu = static_cast<double>(A.rows()) * 0x1p-53;
  const double gamma_m = div_up(mu, sub_down(1.0, mu));
  // Underflow: each of the n^2 m products may lose up to 2^-1075 besides its relative error.
  const double e = add_up(mul_up(gamma_m, frobenius2), static_cast<double>(A.rows()) * 0x1p-1000);
  for (double slack : {1e-15, 1e-12, 1e-9, 1e-6}) {
    const double bound = sigma * (1.0 + slack);
    if (bound >= frobenius) break;
    const Interval diagonal = square(Interval(bound)) - e;
    reshape(s.A, n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) s.A(i, j) = i == j ? diagonal - s.gram(i, j) : Interval(-s.gram(i, j));
    if (proven_positive_definite(s.A, s.L)) return bound;
  }
  return frobenius;
}

}  // namespace

double spectral_norm_upper(const IntervalMatrix& A) {
  Scratch& s = scratch();
  midpoint_radius(A, s.mid, s.rad);
  const double r = nonnegative_norm_upper(s.rad);
  return add_up(point_norm_upper(s.mid), r);
}

double min_eigenvalue_lower(const IntervalMatrix& M) {
  Scratch& s = scratch();
  midpoint_radius(M, s.mid, s.rad);
  const int n = M.rows;
  const double r = nonnegative_norm_upper(s.rad);
  const double lambda = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(s.mid, Eigen::EigenvaluesOnly).eigenvalues()(0);
  if (!(lambda > 0.0)) return -kInf;
  for (double slack : {1e-15, 1e-12, 1e-9, 1e-6, 1e-3}) {
    const double sigma = lambda * (1.0 - slack);  // a candidate: the Cholesky below proves it
    reshape(s.A, n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) s.A(i, j) = i == j ? Interval(s.mid(i, j)) - sigma : Interval(s.mid(i, j));
    if (proven_positive_definite(s.A, s.L)) return sub_down(sigma, r);
  }
  return -kInf;
}

namespace {

// R ~ mid(M)^-1 (any approximation) and delta >= ||I - R M||_2 over [M].
double preconditioner(const IntervalMatrix& M, Eigen::MatrixXd& R) {
  Scratch& s = scratch();
  const int n = M.rows;
  midpoint_radius(M, s.mid, s.rad);
  R = s.mid.inverse();
  if (!R.allFinite()) return kInf;
  // |I - R M| entrywise, upward.
  Eigen::MatrixXd& mag = s.estimate;
  mag.resize(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      Interval v(i == j ? 1.0 : 0.0);
      for (int k = 0; k < n; ++k) v -= R(i, k) * M(k, j);
      mag(i, j) = magnitude(v);
    }
  return nonnegative_norm_upper(mag);
}

}  // namespace

double residual_solve_norm_upper(const IntervalMatrix& M, const IntervalMatrix& E, const std::vector<int>* rows,
                                 double lambda) {
  if (!(lambda > 0.0)) return kInf;
  Scratch& s = scratch();
  const int n = M.rows, m = E.cols;
  s.centre.resize(n, n);
  s.Xc.resize(n, m);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) s.centre(i, j) = median(M(i, j));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) s.Xc(i, j) = median(E(i, j));
  s.centre.llt().solveInPlace(s.Xc);
  if (!s.Xc.allFinite()) return kInf;
  // E - M X_c over the box, enclosed.
  reshape(s.residual, n, m);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      Interval v = E(i, j);
      for (int k = 0; k < n; ++k) v -= M(i, k) * s.Xc(k, j);
      s.residual(i, j) = v;
    }
  const double r = spectral_norm_upper(s.residual);
  double centre = 0.0;
  if (rows) {
    s.part.resize(static_cast<Eigen::Index>(rows->size()), m);
    for (std::size_t a = 0; a < rows->size(); ++a) s.part.row(static_cast<Eigen::Index>(a)) = s.Xc.row((*rows)[a]);
    centre = point_norm_upper(s.part);
  } else {
    centre = point_norm_upper(s.Xc);
  }
  return add_up(centre, div_up(r, lambda));
}

double solve_norm_upper(const IntervalMatrix& M, const IntervalMatrix& E, double lambda_floor) {
  Scratch& s = scratch();
  const double delta = preconditioner(M, s.R);
  if (!(delta < 1.0)) {
    const double lambda = std::max(min_eigenvalue_lower(M), lambda_floor);
    if (!(lambda > 0.0)) return kInf;
    return std::min(div_up(spectral_norm_upper(E), lambda), residual_solve_norm_upper(M, E, nullptr, lambda));
  }
  IntervalMatrix RE(M.rows, E.cols);
  for (int i = 0; i < M.rows; ++i)
    for (int j = 0; j < E.cols; ++j) {
      Interval v(0.0);
      for (int k = 0; k < M.rows; ++k) v += s.R(i, k) * E(k, j);
      RE(i, j) = v;
    }
  const double nu = spectral_norm_upper(RE);
  return div_up(nu, sub_down(1.0, delta));
}

double vector_norm_upper(const IntervalMatrix& e, const std::vector<int>& rows) {
  double sum = 0.0;
  for (int r : rows) {
    const double m = magnitude(e(r, 0));
    sum = add_up(sum, mul_up(m, m));
  }
  return sqrt_up(sum);
}

double solve_vector_norm_upper(const IntervalMatrix& M, const IntervalMatrix& e, const std::vector<int>& rows,
                               double lambda_floor) {
  Scratch& s = scratch();
  const int n = M.rows;
  std::vector<int> all(n);
  for (int i = 0; i < n; ++i) all[i] = i;
  const double delta = preconditioner(M, s.R);
  if (!(delta < 1.0)) {
    const double lambda = std::max(min_eigenvalue_lower(M), lambda_floor);
    if (!(lambda > 0.0)) return kInf;
    return std::min(div_up(vector_norm_upper(e, all), lambda), residual_solve_norm_upper(M, e, &rows, lambda));
  }
  // x = R e + (I - R M) x: ||P x|| <= ||P R e|| + ||P (I - R M)|| ||R e|| / (1 - delta).
  IntervalMatrix Re(n, 1);
  for (int i = 0; i < n; ++i) {
    Interval v(0.0);
    for (int k = 0; k < n; ++k) v += s.R(i, k) * e(k, 0);
    Re(i, 0) = v;
  }
  const double re_all = vector_norm_upper(Re, all), re_rows = vector_norm_upper(Re, rows);
  Eigen::MatrixXd rows_mag(rows.size(), n);
  for (std::size_t a = 0; a < rows.size(); ++a)
    for (int j = 0; j < n; ++j) rows_mag(a, j) = s.estimate(rows[a], j);
  const double delta_rows = nonnegative_norm_upper(rows_mag);
  const double krawczyk = add_up(re_rows, mul_up(delta_rows, div_up(re_all, sub_down(1.0, delta))));
  // On a wide box delta nears 1; ||M^-1 e|| <= ||e|| / lambda_min(M) does not blow up there.
  const double lambda = std::max(min_eigenvalue_lower(M), lambda_floor);
  if (!(lambda > 0.0)) return krawczyk;
  return std::min(krawczyk, div_up(vector_norm_upper(e, all), lambda));
}

}  // namespace dyra::proven
