#pragma once
// One box of the proven majorant over the joints (and payload) alone, for every direction of q' at
// once: the Christoffel-tensor bound, so a joint box needs no split over directions where it holds.
// Internal to the robot module (src/robot/bounds/state_box_bound.cpp hands it the boxes tagged -1).
//
// With q' = rho d, |d| = 1: n_tilde = a(q, sign d) + rho F d + rho^2 c_tilde(q, d), and
// c_tilde(q, d) = Gamma(q) m(d) with m(d) the monomials d_j^2 and sqrt(2) d_j d_k (j < k), whose
// norm is |d|^2 = 1. For A = P M^-1 a, B = P M^-1 F, Y = P M^-1 Gamma and every d,
//   ||P M^-1 n_tilde|| <= sqrt(|A|^2 + 2 rho^2 |Y^T A| + rho^4 g^2) + rho |B|   (u(rho)),
// as |A + rho^2 Y m|^2 = |A|^2 + 2 rho^2 A'Y m + rho^4 |Y m|^2, with g >= |Y m(d)| the smaller of
// |Y| and |[S_1 ... S_r]|, S_i the symmetric slice with (Y m(d))_i = d' S_i d: for unit u,
// u'Y m(d) = d' [S_1 ... S_r] (u (x) d) and |u (x) d| = 1. u is convex in rho (|Y^T A| >= 0
// makes the root a norm nondecreasing in rho^2), so a line above u at 0 and v_max is above it on
// [0, v_max]. Each of the three norms is convex in (A, B, Y), affine in each box coordinate alone
// but for the squares' terms (taken as 1/2 +- 1/2): their maximum is at a vertex of the box's cube
// (for_each_taylor_vertex, affine_matrix.hpp).
//
// A payload's n_tilde alone is (p_hat - p) R(q, q'), R a unit point mass's torques: then
// ||P M^-1 n_tilde|| <= sup |p_hat - p| ||P M^-1 R|| over the box, the factor kept out of the
// models, whose products with it would fold R's cubic terms and remainders into theirs.

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <vector>

#include "robot/bounds/affine_arithmetic.hpp"
#include "robot/bounds/box_dynamics.hpp"
#include "robot/bounds/interval_matrix.hpp"
#include "robot/bounds/preconditioned_solve.hpp"
#include "robot/bounds/taylor_model.hpp"

namespace dyra::proven::box {

// Per-thread scratch of one joint box, sized once for the chain.
struct JointBoxWorkspace {
  Box joints;     // the box's joint and payload coordinates
  Layout layout;  // theirs
  Evaluation<Taylor2> taylor;
  Evaluation<Interval> box;
  Evaluation<double> centre;
  SolveScratch<Taylor2> solve;
  std::vector<Taylor2> rhs, x;  // n x columns: a at rest, a moving, F, Gamma's columns
  std::vector<Taylor2> Px;      // the rows of P M^-1 [rhs]
  std::vector<Affine> W;        // and as affine forms (where to split)
  IntervalMatrix Yt, Ft, B;     // one vertex's Y^T, Y's slices stacked (rows n x n) and B
  std::vector<double> centre_values;
  Matrix centre_rhs, centre_x, centre_rows, centre_gram, centre_slices;
  Vector centre_ya;
  Eigen::SelfAdjointEigenSolver<Matrix> centre_eigen;
  Eigen::LLT<Matrix> centre_llt;
  explicit JointBoxWorkspace(int n) : taylor(n), box(n), centre(n), centre_llt(n) {}
};

// Bounds ||P M^-1 n_tilde|| over the box's joints and payload for every direction and speed:
// fills box.bound_x/bound_u (0 at rest, 0 in motion, v_max), box.complete and box.excess against
// the line, and box.split, or box.fan_out = 2n where the bound at the box's centre already misses
// (1 + tol / 2) times the line: there only directions split into faces can help.
void evaluate_joint_box(const Problem& pb, const Layout& layout, const SpeedLine& line,
                        const std::vector<double>& scale, Box& box, JointBoxWorkspace& w);

}  // namespace dyra::proven::box
