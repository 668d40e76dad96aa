#pragma once
// Eigenvalues of a real Hamiltonian matrix H = [A G; Q -A^T] (G, Q symmetric) by Van Loan's
// square-reduced method: W = H^2 is skew-Hamiltonian; an orthogonal symplectic (PVL) reduction
// brings it to [A' G'; 0 A'^T] with A' upper Hessenberg, and eig(H) = +-sqrt(eig(A')).
// Half the order of a general eigensolver, at the price of accuracy ~ eps ||H||^2 / |lambda| for
// small eigenvalues; callers treat every small or near-axis eigenvalue as a candidate, so this costs
// time, never correctness.
//
// `States` (n, W is 2n x 2n) is a compile-time size for the common models (8, 10, 24, 30 states)
// or Eigen::Dynamic.

#include <Eigen/Eigenvalues>
#include <cmath>

#include "dyra/fwd.hpp"
#include "dyra/state_space.hpp"

namespace dyra {

template <int States>
class BasicSquareReducedHamiltonian {
 public:
  static constexpr int kDouble = States == Eigen::Dynamic ? Eigen::Dynamic : 2 * States;
  using Square = Eigen::Matrix<double, kDouble, kDouble>;
  using Half = Eigen::Matrix<double, States, States>;
  using HalfVector = Eigen::Matrix<double, States, 1>;
  using DoubleVector = Eigen::Matrix<double, kDouble, 1>;
  using Eigenvalues = Eigen::Matrix<Complex, States, 1>;

  // Computes the n eigenvalues mu of A' (those of H^2, each once) for a 2n x 2n Hamiltonian.
  // Returns false when the QR iteration fails.
  bool compute(ConstMatrixRef hamiltonian) {
    check_size("Hamiltonian", hamiltonian.rows(), hamiltonian.rows(), hamiltonian);
    prepare(hamiltonian.rows()).noalias() = hamiltonian * hamiltonian;
    return reduce();
  }

  // For callers that form W = H^2 themselves: fill the returned 2n x 2n matrix, then reduce().
  Square& prepare(Index size) {
    w_.resize(size, size);
    return w_;
  }

  bool reduce() {
    const Index n2 = w_.rows(), n = n2 / 2;
    squared_scale_ = w_.norm();
    householder_.resize(n);
    work_.resize(n);
    column_.resize(n2);
    for (Index j = 0; j + 1 < n; ++j) {
      const Index length = n - j - 1;
      // 1. Zero W(n + j + 2 : 2n, j) with diag(H, H) built from the lower part of column j.
      work_.head(length) = w_.col(j).segment(n + j + 1, length);
      double beta = make_householder(length);
      if (beta != 0.0) apply_householder(j + 1, length, beta);
      // 2. Zero W(n + j + 1, j) against W(j + 1, j) with a symplectic Givens rotation.
      const double xa = w_(j + 1, j), xb = w_(n + j + 1, j);
      const double r = std::hypot(xa, xb);
      if (xb != 0.0 && r > 0.0) apply_givens(j + 1, xa / r, xb / r);
      // 3. Zero W(j + 2 : n, j) with diag(H, H) built from the upper part of column j.
      work_.head(length) = w_.col(j).segment(j + 1, length);
      beta = make_householder(length);
      if (beta != 0.0) apply_householder(j + 1, length, beta);
    }
    // A' is upper Hessenberg already: run the QR iteration on it directly, no second reduction.
    block_ = w_.topLeftCorner(n, n);
    for (Index j = 0; j < n; ++j)
      for (Index i = j + 2; i < n; ++i) block_(i, j) = 0.0;
    if (identity_.rows() != n) identity_.setIdentity(n, n);
    schur_.computeFromHessenberg(block_, identity_, false);
    if (schur_.info() != Eigen::Success) return false;
    schur_eigenvalues(schur_.matrixT(), squared_);
    return true;
  }

  const Eigenvalues& squared_eigenvalues() const { return squared_; }
  // ||H^2||_F, the scale of the absolute error in the squared eigenvalues.
  double squared_scale() const { return squared_scale_; }
  // The reduced W: [A' G'; ~0 A'^T] with A' upper Hessenberg (for tests).
  const Square& reduced() const { return w_; }

 private:
  // Householder vector of work_(0 : m) into householder_, with (I - beta v v^T) x = alpha e_1.
  double make_householder(Index m) {
    double tail = 0.0;
    for (Index i = 1; i < m; ++i) tail += work_[i] * work_[i];
    householder_.head(m) = work_.head(m);
    if (tail == 0.0) return 0.0;
    const double norm = std::sqrt(work_[0] * work_[0] + tail);
    const double alpha = work_[0] > 0.0 ? -norm : norm;
    householder_[0] = work_[0] - alpha;
    return 2.0 / (householder_[0] * householder_[0] + tail);
  }

  // W <- P W P, P = diag(H, H), H = I - beta v v^T on indices first .. first + length - 1.
  void apply_householder(Index first, Index length, double beta) {
    const Index n2 = w_.rows(), n = n2 / 2;
    const auto v = householder_.head(length);
    for (Index half : {Index{0}, n}) {
      const Index r0 = half + first;
      for (Index c = 0; c < n2; ++c) {
        auto segment = w_.col(c).segment(r0, length);
        segment -= (beta * v.dot(segment)) * v;
      }
      auto cols = w_.middleCols(r0, length);
      column_.noalias() = cols * v;
      column_ *= beta;
      for (Index k = 0; k < length; ++k) cols.col(k) -= v[k] * column_;
    }
  }

  // Rotation in the plane (index, n + index), symplectic and orthogonal: W <- G W G^T.
  void apply_givens(Index index, double c, double s) {
    const Index n2 = w_.rows(), n = n2 / 2;
    const Index a = index, b = n + index;
    for (Index col = 0; col < n2; ++col) {
      const double xa = w_(a, col), xb = w_(b, col);
      w_(a, col) = c * xa + s * xb;
      w_(b, col) = -s * xa + c * xb;
    }
    for (Index row = 0; row < n2; ++row) {
      const double xa = w_(row, a), xb = w_(row, b);
      w_(row, a) = c * xa + s * xb;
      w_(row, b) = -s * xa + c * xb;
    }
  }

  Square w_;
  Half block_, identity_;
  HalfVector householder_, work_;
  DoubleVector column_;
  Eigen::RealSchur<Half> schur_;
  Eigenvalues squared_;
  double squared_scale_ = 0.0;
};

using SquareReducedHamiltonian = BasicSquareReducedHamiltonian<Eigen::Dynamic>;

}  // namespace dyra
