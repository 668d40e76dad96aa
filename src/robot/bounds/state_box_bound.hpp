#pragma once
// One box of the proven majorant, evaluated: the workspace every scalar type needs, and the bound
// of ||P M^-1 n_tilde|| over a box of (joints, the direction's face coordinates, payload) for every
// speed in [0, v_max] at once. Internal to the robot module (src/robot/bounds/proven_bounds.cpp drives the
// searches).

#include <Eigen/Cholesky>
#include <algorithm>
#include <vector>

#include "robot/bounds/affine_arithmetic.hpp"
#include "robot/bounds/box_dynamics.hpp"
#include "robot/bounds/joint_box_bound.hpp"
#include "robot/bounds/preconditioned_solve.hpp"
#include "robot/bounds/taylor_model.hpp"

namespace dyra::proven::box {

// Per-thread scratch of one box's evaluation, sized once for the chain.
struct Workspace {
  Evaluation<Interval> box;
  Evaluation<double> centre;
  std::vector<Interval> direction, coulomb;
  std::vector<double> centre_direction;
  Evaluation<Affine> affine;  // the mass bounds' M, enclosed from the Taylor models
  std::vector<Affine> affine_X, affine_point;
  Matrix point_M, point_X;  // a point solve at the box's centre (the residual bound)
  Eigen::LLT<Matrix> point_llt;
  // The speed profile w(rho) = A + rho B + rho^2 C over the box (A0: A at rho = 0, no Coulomb).
  Evaluation<Taylor2> taylor;
  std::vector<Taylor2> taylor_direction, A, A0, B, C;
  // Right-hand sides and solutions of one Taylor solve, row-major n x up to max(n, 4) columns.
  std::vector<Taylor2> rhs, columns;
  SolveScratch<Taylor2> taylor_solve;
  std::vector<double> a, a0, b, c;         // the profile at the box's centre
  std::vector<double> parent_x, parent_u;  // the parent's points, kept where they are tighter
  Eigen::LLT<Matrix> centre_llt;
  Vector centre_rhs, centre_x;
  JointBoxWorkspace joint_box;
  explicit Workspace(int n)
      : box(n),
        centre(n),
        direction(n),
        coulomb(n),
        centre_direction(n),
        affine(n),
        affine_X(static_cast<std::size_t>(n) * n),
        affine_point(static_cast<std::size_t>(n) * n),
        point_M(n, n),
        point_X(n, n),
        point_llt(n),
        taylor(n),
        taylor_direction(n),
        A(n),
        A0(n),
        B(n),
        C(n),
        rhs(static_cast<std::size_t>(n) * std::max(n, 4)),
        columns(static_cast<std::size_t>(n) * std::max(n, 4)),
        a(n),
        a0(n),
        b(n),
        c(n),
        centre_llt(n),
        centre_rhs(n),
        centre_x(n),
        joint_box(n) {}
};

// Bounds ||P M^-1 n_tilde|| over the box for every speed: n_tilde = a + rho b + rho^2 c with
// a = g_tilde + Coulomb error, b = viscous error . d, c = c_tilde(q, d) (q' = rho d, |d| = 1), so
// w = M^-1 n_tilde = A + rho B + rho^2 C with A, B, C affine forms over the box, solved once. On a
// speed interval [rho_a, rho_b], rho as one more symbol makes ||w||^2 <= s(rho), affine in rho, and
// sqrt's tangent at the interval's middle bounds ||w|| by a line through (rho_a, u_a), (rho_b, u_b).
// Intervals are halved where they miss the line; a box whose bound misses it at a single speed
// needs splitting itself. Fills box.bound_x/bound_u (points every majorant above the line through
// consecutive pairs must pass), box.complete, box.split, box.excess and box.samples (the exact
// ||w|| at the box's centre over a grid of speeds, for the lower end). Widths are relative to `scale`.
void evaluate_state_box(const Problem& pb, const Layout& layout, const SpeedLine& line,
                        const std::vector<double>& scale, Box& box, Workspace& w);

// The coordinate the affine M moves most with, or -1 (the widest) when its remainders dominate.
int most_sensitive(const std::vector<Affine>& M);

// The coordinate to split where M's Taylor solve fails: the one of the first `dims` M varies most
// with relative to its own diagonal, or -1 when its remainders dominate (state_box_bound.cpp).
int relative_variation_split(const std::vector<Taylor2>& M, int n, int dims);

}  // namespace dyra::proven::box
