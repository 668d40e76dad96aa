#pragma once
// x = M^-1 b for a symmetric positive definite M given as intervals, affine forms or Taylor models:
// Gaussian elimination on R M x = R b with R ~ mid(M)^-1, which makes the system near the identity,
// so the elimination does not blow up; the forms' dependence on the box's coordinates goes through.
// Internal to the robot module.

#include <Eigen/Core>
#include <Eigen/LU>
#include <vector>

#include "robot/bounds/interval.hpp"

namespace dyra::proven {

inline const Interval& value_of(const Interval& x) { return x; }

template <class T>
struct SolveScratch {
  Eigen::MatrixXd mid, R;
  std::vector<T> A, y, inverse;  // inverse: the pivots' (models with inverse())
  void size(int n, int m) {
    if (mid.rows() != n) {
      mid.resize(n, n);
      R.resize(n, n);
      A.resize(static_cast<std::size_t>(n) * n);
    }
    if (y.size() < static_cast<std::size_t>(n) * m) y.resize(static_cast<std::size_t>(n) * m);
  }
};

// X = M^-1 B for m right-hand sides at once (the elimination done once), M row-major n x n, B and
// X row-major n x m. False when a pivot is not proven > 0 (the box is too wide for M's enclosure).
template <class T>
bool preconditioned_solve(int n, const T* M, const T* b, SolveScratch<T>& s, T* x, int m = 1) {
  s.size(n, m);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) s.mid(i, j) = median(value_of(M[i * n + j]));
  s.R = s.mid.inverse();
  if (!s.R.allFinite()) return false;
  for (int i = 0; i < n; ++i) {
    for (int c = 0; c < m; ++c) {
      T yi(0.0);
      for (int k = 0; k < n; ++k) yi = yi + s.R(i, k) * b[k * m + c];
      s.y[i * m + c] = yi;
    }
    for (int j = 0; j < n; ++j) {
      T a(0.0);
      for (int k = 0; k < n; ++k) a = a + s.R(i, k) * M[k * n + j];
      s.A[i * n + j] = a;
    }
  }
  // Models whose x / y is x inverse(y) take each pivot's inverse once (the same bits).
  constexpr bool reciprocal = requires(const T& y) { inverse(y); };
  if constexpr (reciprocal) s.inverse.resize(n);
  auto over = [&](const T& x, int k) {
    if constexpr (reciprocal)
      return x * s.inverse[k];
    else
      return x / s.A[k * n + k];
  };
  for (int k = 0; k < n; ++k) {
    const T& pivot = s.A[k * n + k];
    if (!(value_of(pivot).lower() > 0.0)) return false;
    if constexpr (reciprocal) s.inverse[k] = inverse(pivot);
    for (int i = k + 1; i < n; ++i) {
      const T l = over(s.A[i * n + k], k);
      for (int j = k + 1; j < n; ++j) s.A[i * n + j] = s.A[i * n + j] - l * s.A[k * n + j];
      for (int c = 0; c < m; ++c) s.y[i * m + c] = s.y[i * m + c] - l * s.y[k * m + c];
    }
  }
  for (int i = n - 1; i >= 0; --i)
    for (int c = 0; c < m; ++c) {
      T v = s.y[i * m + c];
      for (int j = i + 1; j < n; ++j) v = v - s.A[i * n + j] * x[j * m + c];
      x[i * m + c] = over(v, i);
    }
  return true;
}

}  // namespace dyra::proven
