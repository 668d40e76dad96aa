#pragma once
// Eigenvalues of a real skew-Hamiltonian matrix W = [W11 W12; W21 W11^T] (W12, W21 skew-symmetric),
// such as W = H^2 for a Hamiltonian H, by the PVL reduction (Van Loan) kept on the three blocks that
// define W. Orthogonal symplectic similarities preserve the structure, so W11^T is never stored or
// updated, a skew block takes a rank-2 update per Householder reflector, and the reduced columns
// (W21 is zeroed column by column, W11 brought to Hessenberg form) are skipped: about 17 n^3 flops
// against 32 n^3 for the same reduction on the full 2n x 2n matrix.
// The result is W11 upper Hessenberg with W21 = 0; its eigenvalues are W's, each once, by the
// eigenvalue-only double-shift QR (hessenberg_eigenvalues.hpp).
//
// `States` (n) is a compile-time size for the common models (8, 10, 24, 30 states) or Eigen::Dynamic.

#include <Eigen/Core>
#include <cmath>

#include "core/hessenberg_eigenvalues.hpp"
#include "dyra/core/fwd.hpp"
#include "dyra/core/state_space.hpp"

namespace dyra {

template <int States>
class BasicSkewHamiltonianReduction {
 public:
  using Half = Eigen::Matrix<double, States, States>;
  using HalfVector = Eigen::Matrix<double, States, 1>;
  using Eigenvalues = Eigen::Matrix<Complex, States, 1>;
  static constexpr int kStates = States;

  // Sizes the blocks for n states; fill w11(), w12() and w21(), then call reduce().
  void resize(Index n) {
    w11_.resize(n, n);
    w12_.resize(n, n);
    w21_.resize(n, n);
    householder_.resize(n);
    product_.resize(n);
    hessenberg_.resize(n, n);
    eigenvalues_.resize(n);
  }
  Half& w11() { return w11_; }
  Half& w12() { return w12_; }
  Half& w21() { return w21_; }

  // Reduces W and computes the n eigenvalues of W11. False when the QR iteration fails.
  bool reduce() {
    const Index n = w11_.rows();
    scale_ = std::sqrt(2.0 * w11_.squaredNorm() + w12_.squaredNorm() + w21_.squaredNorm());
    for (Index j = 0; j + 1 < n; ++j) {
      const Index first = j + 1, length = n - first;
      // 1. Zero W21(j + 2 : n, j) with diag(P, P), P built from W21(j + 1 : n, j).
      double beta = make_householder(w21_.col(j).segment(first, length));
      if (beta != 0.0) apply_householder(j, first, length, beta);
      // 2. Zero W21(j + 1, j) against W11(j + 1, j) with a symplectic Givens rotation.
      const double xa = w11_(first, j), xb = w21_(first, j);
      const double r = std::hypot(xa, xb);
      if (xb != 0.0 && r > 0.0) apply_givens(first, xa / r, xb / r);
      // 3. Zero W11(j + 2 : n, j) with diag(P, P), P built from W11(j + 1 : n, j).
      beta = make_householder(w11_.col(j).segment(first, length));
      if (beta != 0.0) apply_householder(j, first, length, beta);
    }
    for (Index j = 0; j < n; ++j)
      for (Index i = j + 2; i < n; ++i) w11_(i, j) = 0.0;
    hessenberg_ = w11_;
    return hessenberg_eigenvalues(hessenberg_, eigenvalues_);
  }

  const Eigenvalues& eigenvalues() const { return eigenvalues_; }
  // ||W||_F before the reduction: the scale of the eigenvalues' absolute rounding error.
  double scale() const { return scale_; }
  // After reduce(): W11 upper Hessenberg, W12 skew, W21 zero up to rounding (for tests).
  const Half& reduced_w11() const { return w11_; }
  const Half& reduced_w12() const { return w12_; }
  const Half& reduced_w21() const { return w21_; }

 private:
  // Householder vector of x into householder_, with (I - beta v v^T) x = alpha e_1; beta = 0 when x
  // is already a multiple of e_1.
  template <class Segment>
  double make_householder(const Segment& x) {
    const Index m = x.size();
    const double tail = x.tail(m - 1).squaredNorm();
    householder_.head(m) = x;
    if (tail == 0.0) return 0.0;
    const double norm = std::sqrt(x[0] * x[0] + tail);
    const double alpha = x[0] > 0.0 ? -norm : norm;
    householder_[0] = x[0] - alpha;
    return 2.0 / (householder_[0] * householder_[0] + tail);
  }

  // W <- diag(P, P) W diag(P, P), P = I - beta v v^T on indices first .. first + length - 1, at step
  // `step`: W11's columns before `step` and W21's rows and columns before it are zero there already.
  void apply_householder(Index step, Index first, Index length, double beta) {
    if constexpr (States != Eigen::Dynamic) {
      apply_padded_householder(step, first, length, beta);
    } else {
      const Index n = w11_.rows();
      const auto v = householder_.head(length);
      // W11: P from the left on the columns that are not reduced yet, then from the right on all rows.
      for (Index c = step; c < n; ++c) {
        auto segment = w11_.col(c).segment(first, length);
        segment -= (beta * v.dot(segment)) * v;
      }
      auto y = product_.head(n);
      y.noalias() = w11_.middleCols(first, length) * v;
      y *= beta;
      for (Index k = 0; k < length; ++k) w11_.col(first + k) -= v[k] * y;
      skew_update(w12_, 0, first, length, beta);
      skew_update(w21_, step, first, length, beta);
    }
  }

  // X <- P X P for skew X on its active trailing block from `from`: X + v x^T - x v^T, x = beta X v
  // (v^T X v = 0 removes the fourth term). Both triangles are kept, as columns are cheap to walk.
  void skew_update(Half& x, Index from, Index first, Index length, double beta) {
    const Index n = x.rows(), active = n - from;
    const auto v = householder_.head(length);
    auto xv = product_.segment(from, active);
    xv.noalias() = x.block(from, first, active, length) * v;
    xv *= beta;
    for (Index c = from; c < n; ++c) x.col(c).segment(first, length) += xv[c - from] * v;
    for (Index k = 0; k < length; ++k) x.col(first + k).segment(from, active) -= v[k] * xv;
  }

  // apply_householder at a compile-time size: v padded with zeros to length n, so that every column
  // operation has the fixed length n (unrolled, vectorized, no loop setup). x - 0 * y is exactly x,
  // so the padding changes no entry outside the reflector's rows; only the order of a dot product's
  // terms differs from the dynamic path.
  void apply_padded_householder(Index step, Index first, Index length, double beta) {
    HalfVector v = HalfVector::Zero();
    v.segment(first, length) = householder_.head(length);
    for (Index c = step; c < States; ++c) w11_.col(c) -= (beta * v.dot(w11_.col(c))) * v;
    HalfVector y = HalfVector::Zero();
    for (Index k = first; k < first + length; ++k) y += w11_.col(k) * v[k];
    y *= beta;
    for (Index k = first; k < first + length; ++k) w11_.col(k) -= v[k] * y;
    padded_skew_update(w12_, 0, v, first, length, beta);
    padded_skew_update(w21_, step, v, first, length, beta);
  }

  // skew_update with the padded v; the rows of x v before `from` are dropped, as the dynamic path
  // never forms them.
  void padded_skew_update(Half& x, Index from, const HalfVector& v, Index first, Index length, double beta) {
    HalfVector xv = HalfVector::Zero();
    for (Index k = first; k < first + length; ++k) xv += x.col(k) * v[k];
    xv *= beta;
    for (Index r = 0; r < from; ++r) xv[r] = 0.0;
    for (Index c = from; c < States; ++c) x.col(c) += xv[c] * v;
    for (Index k = first; k < first + length; ++k) x.col(k) -= v[k] * xv;
  }

  // The rotation in the plane (a, n + a), G = [c s; -s c] there: W <- G W G^T, on the blocks.
  void apply_givens(Index a, double c, double s) {
    const Index n = w11_.rows();
    for (Index k = 0; k < n; ++k) {
      if (k == a) continue;
      const double w11_ak = w11_(a, k), w11_ka = w11_(k, a), w12_ak = w12_(a, k), w21_ak = w21_(a, k);
      w11_(a, k) = c * w11_ak + s * w21_ak;
      w11_(k, a) = c * w11_ka + s * w12_(k, a);
      const double new_w12 = c * w12_ak + s * w11_ka;
      w12_(a, k) = new_w12;
      w12_(k, a) = -new_w12;
      const double new_w21 = c * w21_ak - s * w11_ak;
      w21_(a, k) = new_w21;
      w21_(k, a) = -new_w21;
    }
  }

  Half w11_, w12_, w21_, hessenberg_;  // hessenberg_: W11's copy the QR iteration destroys
  HalfVector householder_, product_;
  Eigenvalues eigenvalues_;
  double scale_ = 0.0;
};

using SkewHamiltonianReduction = BasicSkewHamiltonianReduction<Eigen::Dynamic>;

}  // namespace dyra
