#pragma once
// Bounds on matrices of affine forms, X(e) = X_lin(e) + [-R, R] entrywise over the box's cube
// e in [-1, 1]^d: the spectral norm is convex and lambda_min (of a symmetric matrix) concave in the
// entries, and X_lin is affine in e, so their extremes over the cube are at its vertices; each
// vertex is a point matrix, verified as in interval_matrix.hpp with R and the vertex's rounding as
// its radius. First-order dependence on the box is then exact, where the interval hull of the
// entries loses it. Internal to the robot module.

#include <functional>
#include <limits>
#include <vector>

#include "robot/bounds/affine_arithmetic.hpp"
#include "robot/bounds/interval_matrix.hpp"
#include "robot/bounds/taylor_model.hpp"

namespace dyra::proven {

// The most noise symbols whose vertices are enumerated (2^12 verified decompositions); beyond it,
// the interval hull of the entries is bounded instead.
inline constexpr int kMaxVertexSymbols = 12;

// Calls f with X (row-major rows x cols) at each vertex of the cube over the symbols its entries
// use, each entry's remainder as its radius (beyond kMaxVertexSymbols symbols, once with the
// entries' interval hulls); f returns false to stop. A function of X convex in its entries takes
// its maximum over the box at a vertex.
void for_each_affine_vertex(const std::vector<Affine>& X, int rows, int cols,
                            const std::function<bool(const IntervalMatrix&)>& f);

// Upper bound of max ||X||_2 over the box, X row-major rows x cols.
double affine_spectral_norm_upper(const std::vector<Affine>& X, int rows, int cols);

// Calls f with second-order models X (row-major rows x cols) at each vertex of
// taylor_spectral_norm_upper's B(e) + [-rho, rho] below (beyond kMaxVertexSymbols symbols, once
// with the entries' ranges); f returns false to stop. A function convex in the entries (B's
// worst matrix) takes its maximum over the box at one of them, the mixed terms exact.
void for_each_taylor_vertex(const Taylor2* X, int rows, int cols, const std::function<bool(const IntervalMatrix&)>& f);

// Upper bound of max ||X||_2 over the box for second-order Taylor models X. X(e) lies within
// B(e) + [-rho, rho] entrywise, B the constant, linear and mixed terms (each e_k^2 taken as
// 1/2 +- 1/2 into rho with the remainder). B is affine in each e_k alone, so the norm of the worst
// matrix in B(e) + [-rho, rho] (convex in B) is convex in each e_k alone and its maximum lies at a
// vertex: the mixed terms stay exact there, where to_affine puts them into the remainder (a
// payload's range times a joint's, say). Beyond kMaxVertexSymbols symbols, the affine forms' bound.
// Once a vertex reaches `stop_above`, the rest are skipped and a value >= stop_above is returned.
double taylor_spectral_norm_upper(const Taylor2* X, int rows, int cols,
                                  double stop_above = std::numeric_limits<double>::infinity());  // row-major

// Lower bound of min lambda_min(M) over the box, M symmetric n x n.
double affine_min_eigenvalue_lower(const std::vector<Affine>& M, int n);

}  // namespace dyra::proven
