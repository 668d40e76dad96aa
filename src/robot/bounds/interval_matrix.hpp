#pragma once
// Sound bounds on interval matrices for the proven bounds: midpoint-radius form, an upper bound of
// the spectral norm, a lower bound of the smallest eigenvalue of a symmetric one, and a norm bound
// of M^-1 E for every M and E in their intervals. Each returns a double that is >= (or <=) the exact
// quantity: its own arithmetic rounds outward (interval.hpp). Internal to the robot module.

#include <Eigen/Core>
#include <vector>

#include "robot/bounds/interval.hpp"

namespace dyra::proven {

// An r x c interval matrix, row-major.
struct IntervalMatrix {
  int rows = 0, cols = 0;
  std::vector<Interval> a;
  IntervalMatrix() = default;
  IntervalMatrix(int r, int c) : rows(r), cols(c), a(static_cast<std::size_t>(r) * c) {}
  Interval& operator()(int i, int j) { return a[static_cast<std::size_t>(i) * cols + j]; }
  const Interval& operator()(int i, int j) const { return a[static_cast<std::size_t>(i) * cols + j]; }
};

// Upper bound of max ||A||_2 over A in the interval matrix: ||mid||_2 (verified) + ||rad||_2 (by
// sqrt(||rad||_1 ||rad||_inf)).
double spectral_norm_upper(const IntervalMatrix& A);

// Lower bound of min lambda_min(M) over symmetric M in the interval matrix: a verified lower bound
// of lambda_min(mid) (Cholesky of mid - sigma I in interval arithmetic) minus ||rad||_2 (Weyl).
// -inf when no positive lower bound could be verified and the midpoint is not definite.
double min_eigenvalue_lower(const IntervalMatrix& M);

// Upper bound of ||M^-1 E||_2 over M, E in their intervals (M symmetric positive definite), by
// X = R E + (I - R M) X with R ~ mid(M)^-1: ||X|| <= ||R E|| / (1 - ||I - R M||). +inf when
// ||I - R M|| is not verified below 1.
// Where ||I - R M|| is not below 1 and lambda_floor (or M's own bound) gives lambda_min(M) > 0, the
// residual bound below instead.
double solve_norm_upper(const IntervalMatrix& M, const IntervalMatrix& E, double lambda_floor = 0.0);

// Upper bound of ||P M^-1 E||_2 over M, E in their intervals, from a point X_c = mid(M)^-1 mid(E):
// M^-1 E = X_c + M^-1 (E - M X_c), so it is at most ||P X_c|| + ||E - M X_c||_2 / lambda for any
// lambda <= lambda_min(M) (the residual enclosed over the box). P: the rows `rows` (nullptr: all).
// +inf for lambda <= 0.
double residual_solve_norm_upper(const IntervalMatrix& M, const IntervalMatrix& E, const std::vector<int>* rows,
                                 double lambda);

// Upper bound of the Euclidean norm of the rows `rows` of the vector M^-1 e (e an n x 1 interval
// matrix), the same way, or by ||e|| / lambda with lambda the better of lambda_min(M)'s bound and
// `lambda_floor` (a proven lower bound of lambda_min(M) known otherwise; 0: none).
double solve_vector_norm_upper(const IntervalMatrix& M, const IntervalMatrix& e, const std::vector<int>& rows,
                               double lambda_floor = 0.0);

// Upper bound of the Euclidean norm of the rows `rows` of an interval vector.
double vector_norm_upper(const IntervalMatrix& e, const std::vector<int>& rows);

}  // namespace dyra::proven
