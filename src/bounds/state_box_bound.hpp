#pragma once
// One box of the proven bounds, evaluated: the workspace every scalar type needs (plain intervals,
// interval derivatives, affine forms, the double centre), the majorant's bound on a state box, and
// the coordinate a mass box is bisected along. Internal to the robot module
// (src/bounds/proven_bounds.cpp drives the searches).

#include <vector>

#include "bounds/affine_arithmetic.hpp"
#include "bounds/box_dynamics.hpp"
#include "bounds/preconditioned_solve.hpp"

namespace dyra::proven::box {

// Per-thread scratch of one box's evaluation, sized once for the chain.
struct Workspace {
  Evaluation<Interval> box, point;
  Evaluation<Dual> dual;
  Evaluation<double> centre;
  std::vector<Interval> direction, point_direction;
  std::vector<Dual> dual_direction;
  std::vector<double> centre_direction, centre_coordinates;
  Box centre_box;
  SolveScratch<Dual> dual_solve;
  SolveScratch<Interval> point_solve;
  std::vector<Dual> dual_x;
  std::vector<Interval> point_x, coulomb;
  Evaluation<Affine> affine;
  std::vector<Affine> affine_direction, affine_x, affine_column, affine_X;
  SolveScratch<Affine> affine_solve;
  explicit Workspace(int n)
      : box(n),
        point(n),
        dual(n),
        centre(n),
        direction(n),
        point_direction(n),
        dual_direction(n),
        centre_direction(n),
        dual_x(n),
        point_x(n),
        coulomb(n),
        affine(n),
        affine_direction(n),
        affine_x(n),
        affine_column(n),
        affine_X(static_cast<std::size_t>(n) * n) {}
};

// The majorant's bound on the state box `box` (speed coordinate rho_index): u_lo >= ||P M^-1 n_tilde||
// on its face rho = rho_lo and slope >= ||d/drho P M^-1 n_tilde|| over it; sets box.split. False
// when M's enclosure is too wide to solve with.
bool state_box_bound(const Problem& pb, const Layout& layout, int rho_index, Box& box, Workspace& w, double* u_lo,
                     double* slope);

// The coordinate the affine M moves most with, or -1 (the widest) when its remainders dominate.
int most_sensitive(const std::vector<Affine>& M);

}  // namespace dyra::proven::box
