#pragma once
// The tightest affine majorant ||n_tilde|| <= alpha0 + alpha1 ||x|| of (10) (or of ||M^-1 n_tilde||),
// by cutting planes over the workspace. Internal to the robot module.

#include <utility>
#include <vector>

#include "dyra/robot/bounds.hpp"
#include "robot/bounds/robot_evaluator.hpp"

namespace dyra::bounds_detail {

struct Point {
  double x, h;
  int state;   // index into the state list
  double rho;  // radius as a fraction of v_max
};

// min ||(a0, a1)|| subject to a0 + a1 x_i >= h_i, a0, a1 >= 0 (closed form on the upper hull).
std::pair<double, double> min_norm_affine(const std::vector<Point>& points);

// The tightest affine majorant of ||n_tilde|| (or of ||M^-1 n_tilde|| when `through_inverse`) by
// cutting planes: solve the min-norm majorant of the points so far, search for the state that
// violates it most, add that state, repeat. `outside` receives max ||n_tilde|| off the psi rows.
AffineBound tightest_affine(Evaluator& eval, const Decoder& decoder, const BoundsOptions& used, bool through_inverse,
                            double* outside);

}  // namespace dyra::bounds_detail
