#include "dyra/hamiltonian.hpp"

#include <cmath>

namespace dyra {

namespace {
// Householder vector v (length m) and beta with (I - beta v v^T) x = alpha e_1. Returns beta
// (0 when x is already a multiple of e_1).
double make_householder(const double* x, Index m, double* v) {
  double tail = 0.0;
  for (Index i = 1; i < m; ++i) tail += x[i] * x[i];
  for (Index i = 0; i < m; ++i) v[i] = x[i];
  if (tail == 0.0) return 0.0;
  const double norm = std::sqrt(x[0] * x[0] + tail);
  const double alpha = x[0] > 0.0 ? -norm : norm;
  v[0] = x[0] - alpha;
  return 2.0 / (v[0] * v[0] + tail);
}
}  // namespace

void SquareReducedHamiltonian::apply_symplectic_householder(Index first, Index length, const double* v, double beta) {
  // W <- P W P with P = diag(H, H), H = I - beta v v^T acting on indices first .. first + length - 1,
  // as rank-one updates (gemv + ger) on contiguous column blocks.
  Matrix& w = squared_matrix_;
  const Index n2 = w.rows(), n = n2 / 2;
  const Eigen::Map<const Vector> vec(v, length);
  for (Index half : {Index{0}, n}) {
    const Index r0 = half + first;
    for (Index c = 0; c < n2; ++c) {
      auto segment = w.col(c).segment(r0, length);
      segment -= (beta * vec.dot(segment)) * vec;
    }
    auto cols = w.middleCols(r0, length);
    col_work2_.noalias() = cols * vec;
    col_work2_ *= beta;
    for (Index k = 0; k < length; ++k) cols.col(k) -= vec[k] * col_work2_;
  }
}

void SquareReducedHamiltonian::apply_symplectic_givens(Index index, double c, double s) {
  // Rotation in the plane (index, n + index): symplectic and orthogonal. W <- G W G^T.
  Matrix& w = squared_matrix_;
  const Index n2 = w.rows(), n = n2 / 2;
  const Index a = index, b = n + index;
  for (Index col = 0; col < n2; ++col) {
    const double xa = w(a, col), xb = w(b, col);
    w(a, col) = c * xa + s * xb;
    w(b, col) = -s * xa + c * xb;
  }
  for (Index row = 0; row < n2; ++row) {
    const double xa = w(row, a), xb = w(row, b);
    w(row, a) = c * xa + s * xb;
    w(row, b) = -s * xa + c * xb;
  }
}

bool SquareReducedHamiltonian::compute(ConstMatrixRef h) {
  check_size("Hamiltonian", h.rows(), h.rows(), h);
  prepare(h.rows()).noalias() = h * h;
  return reduce();
}

Matrix& SquareReducedHamiltonian::prepare(Index size) {
  squared_matrix_.resize(size, size);
  return squared_matrix_;
}

bool SquareReducedHamiltonian::reduce() {
  const Index n2 = squared_matrix_.rows(), n = n2 / 2;
  squared_scale_ = squared_matrix_.norm();
  householder_.resize(n);
  col_work_.resize(n);
  row_work_.resize(n2);
  col_work2_.resize(n2);
  Matrix& w = squared_matrix_;
  for (Index j = 0; j + 1 < n; ++j) {
    const Index length = n - j - 1;
    // 1. Zero W(n + j + 2 : 2n, j) with diag(H, H) built from the lower part of column j.
    col_work_.head(length) = w.col(j).segment(n + j + 1, length);
    double beta = make_householder(col_work_.data(), length, householder_.data());
    if (beta != 0.0) apply_symplectic_householder(j + 1, length, householder_.data(), beta);
    // 2. Zero W(n + j + 1, j) against W(j + 1, j) with a symplectic Givens rotation.
    const double xa = w(j + 1, j), xb = w(n + j + 1, j);
    const double r = std::hypot(xa, xb);
    if (xb != 0.0 && r > 0.0) apply_symplectic_givens(j + 1, xa / r, xb / r);
    // 3. Zero W(j + 2 : n, j) with diag(H, H) built from the upper part of column j.
    col_work_.head(length) = w.col(j).segment(j + 1, length);
    beta = make_householder(col_work_.data(), length, householder_.data());
    if (beta != 0.0) apply_symplectic_householder(j + 1, length, householder_.data(), beta);
  }
  // A' is upper Hessenberg already: run the QR iteration on it directly, no second reduction.
  block_ = w.topLeftCorner(n, n);
  for (Index j = 0; j < n; ++j)
    for (Index i = j + 2; i < n; ++i) block_(i, j) = 0.0;
  if (identity_.rows() != n) identity_.setIdentity(n, n);
  schur_.computeFromHessenberg(block_, identity_, false);
  if (schur_.info() != Eigen::Success) return false;
  const Matrix& t = schur_.matrixT();
  squared_.resize(n);
  for (Index i = 0; i < n;) {
    if (i + 1 < n && t(i + 1, i) != 0.0) {
      const double a = t(i, i), b = t(i, i + 1), c = t(i + 1, i), d = t(i + 1, i + 1);
      const double half = 0.5 * (a - d);
      const Complex root = std::sqrt(Complex(half * half + b * c, 0.0));
      squared_[i] = 0.5 * (a + d) + root;
      squared_[i + 1] = 0.5 * (a + d) - root;
      i += 2;
    } else {
      squared_[i] = t(i, i);
      i += 1;
    }
  }
  return true;
}

}  // namespace dyra
