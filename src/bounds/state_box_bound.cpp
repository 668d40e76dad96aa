#include "bounds/state_box_bound.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace dyra::proven::box {

// The majorant's bound on a state box: with w = P M^-1 n_tilde, U_lo >= ||w|| on the box's face
// rho = rho_lo and S >= ||dw/drho|| over the box, so ||w|| <= U_lo + S (rho - rho_lo) on it.
//  - S: dw/drho = P M^-1 (F_err d + 2 rho c_tilde(q, d)) in affine arithmetic over the box (the
//    Coulomb error does not move with rho > 0).
//  - U_lo: the tighter of two enclosures of s = ||w||^2 on the face, in affine arithmetic, and in
//    mean-value form s(c) + sum_k ds/dx_k(face) (x_k - c_k) (c the face's centre, the derivatives
//    by forward differentiation through the dynamics and the solve). The Coulomb error enters both
//    as a constant interval K (its hull over the box): each form holds for every fixed k in K.
//  - The bisection: the coordinate whose derivative bound times width moves s most (in units of
//    ||w||), or the speed when S (rho_hi - rho_lo) is larger. Measured on the elbow: this choice
//    converges where the affine form's own coefficients (which vanish at a maximum) stall.
// False when M's enclosure is too wide to solve with.
bool state_box_bound(const Problem& pb, const Layout& layout, int rho_index, Box& box, Workspace& w, double* u_lo,
                     double* slope) {
  const int n = pb.n;
  const int dims = static_cast<int>(box.lo.size());
  const double rho_lo = box.lo[rho_index];
  Evaluation<Affine>& ev = w.affine;
  Affine rho_a;
  Affine p_a = decode_variables(pb, layout, box, ev, w.affine_direction.data(), &rho_a);
  masses(pb, p_a, ev);
  smooth_n_tilde(pb, p_a, ev, w.affine_direction.data(), rho_a);
  for (int i = 0; i < n; ++i) ev.slope[i] = pb.viscous_error[i] * w.affine_direction[i] + (2.0 * rho_a) * ev.cor[i];
  if (!preconditioned_solve(n, ev.M.data(), ev.slope.data(), w.affine_solve, w.affine_x.data())) return false;
  Affine slope2(0.0);
  for (int r : pb.rows) slope2 += square(w.affine_x[r]);
  *slope = sqrt_up(std::max(0.0, upper_bound(range(slope2))));
  for (int i = 0; i < n; ++i) w.coulomb[i] = coulomb_error(pb, i, range(w.affine_direction[i]), rho_lo == 0.0);

  // The face in affine arithmetic (ev.M, free of the speed, stays).
  p_a = decode_variables(pb, layout, box, ev, w.affine_direction.data(), &rho_a);
  rho_a = Affine(rho_lo);
  smooth_n_tilde(pb, p_a, ev, w.affine_direction.data(), rho_a);
  for (int i = 0; i < n; ++i) ev.n_tilde[i] += Affine(w.coulomb[i]);
  double s_upper = kInf;
  if (preconditioned_solve(n, ev.M.data(), ev.n_tilde.data(), w.affine_solve, w.affine_x.data())) {
    Affine s(0.0);
    for (int r : pb.rows) s += square(w.affine_x[r]);
    s_upper = upper_bound(range(s));
  }

  // The face in mean-value form: the derivatives over it, the value at its centre.
  Dual rho_d;
  const Dual p_d = decode_dual(pb, layout, box, w.dual, w.dual_direction.data(), &rho_d);
  rho_d = Dual(Interval(rho_lo));
  masses(pb, p_d, w.dual);
  smooth_n_tilde(pb, p_d, w.dual, w.dual_direction.data(), rho_d);
  for (int i = 0; i < n; ++i) w.dual.n_tilde[i] = w.dual.n_tilde[i] + Dual(w.coulomb[i]);
  if (!preconditioned_solve(n, w.dual.M.data(), w.dual.n_tilde.data(), w.dual_solve, w.dual_x.data())) return false;
  Dual s_face(0.0);
  for (int r : pb.rows) s_face = s_face + square(w.dual_x[r]);
  Box& c = w.centre_box;
  c = box;
  w.centre_coordinates.resize(dims);
  for (int k = 0; k < dims; ++k) {
    const double mid = k == rho_index ? rho_lo : 0.5 * (box.lo[k] + box.hi[k]);
    c.lo[k] = c.hi[k] = mid;
    w.centre_coordinates[k] = mid;
  }
  Interval rho_c;
  const Interval p_c = decode(pb, layout, c, w.point, &rho_c, w.point_direction.data());
  masses(pb, p_c, w.point);
  smooth_n_tilde(pb, p_c, w.point, w.point_direction.data(), rho_c);
  for (int i = 0; i < n; ++i) w.point.n_tilde[i] += w.coulomb[i];
  if (!preconditioned_solve(n, w.point.M.data(), w.point.n_tilde.data(), w.point_solve, w.point_x.data())) return false;
  Interval s_mean(0.0);
  for (int r : pb.rows) s_mean += square(w.point_x[r]);
  const double norm_centre = std::max(std::sqrt(s_mean.upper()), 1e-300);
  for (int k = 0; k < dims; ++k)
    if (k != rho_index) s_mean += s_face.d[k] * (Interval(box.lo[k], box.hi[k]) - w.centre_coordinates[k]);
  s_mean = boost::numeric::intersect(s_mean, s_face.v);
  s_upper = std::min(s_upper, upper_bound(s_mean));
  *u_lo = sqrt_up(std::max(0.0, s_upper));

  double best = *slope * (box.hi[rho_index] - rho_lo);
  box.split = rho_index;
  for (int k = 0; k < dims; ++k) {
    if (k == rho_index) continue;
    const double smear = magnitude(s_face.d[k]) * (box.hi[k] - box.lo[k]) / (2.0 * norm_centre);
    if (smear > best) {
      best = smear;
      box.split = k;
    }
  }
  return std::isfinite(*u_lo) && std::isfinite(*slope);
}

// The coordinate M moves most with over the box (its affine forms' coefficients summed over the
// entries), or -1 (the widest) when the remainders outweigh every coefficient: wide joint boxes
// put sin and cos into their remainders entirely.
int most_sensitive(const std::vector<Affine>& M) {
  std::array<double, kMaxAffineSymbols> weight{};
  double remainder = 0.0;
  for (const Affine& m : M) {
    remainder += m.r;
    for (int k = 0; k < m.slots; ++k) weight[k] += std::abs(m.a[k]);
  }
  const auto best = std::max_element(weight.begin(), weight.end());
  return *best > remainder ? static_cast<int>(best - weight.begin()) : -1;
}

}  // namespace dyra::proven::box
