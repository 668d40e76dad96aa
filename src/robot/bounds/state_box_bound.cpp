#include "robot/bounds/state_box_bound.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <tuple>

#include "robot/bounds/affine_matrix.hpp"
#include "robot/bounds/golden_section.hpp"

namespace dyra::proven::box {
namespace {

constexpr int kMaxSpeedDepth = 24;  // the narrowest speed interval: v_max / 2^24
constexpr int kCentreSpeeds = 16;   // the centre's grid of speeds (then a golden-section refinement)

// Upper ends of the bound of ||w|| at the ends of [rho_a, rho_b] (rho_a == rho_b: one speed).
struct PieceBound {
  double u_a = kInf, u_b = kInf;
};

PieceBound piece_bound(const Problem& pb, int slot, double rho_a, double rho_b, Workspace& w, bool at_rest = false) {
  const Taylor2 rho = rho_a == rho_b ? Taylor2(rho_a) : Taylor2::variable(Interval(rho_a, rho_b), slot, slot + 1);
  const Taylor2 rho2 = square(rho);
  const std::vector<Taylor2>& A = at_rest ? w.A0 : w.A;
  Taylor2 s(0.0);
  for (int r : pb.rows) s += square(A[r] + rho * w.B[r] + rho2 * w.C[r]);
  // s <= base + a_rho e_rho: the other symbols' range, and the terms in e_rho^2 and e_k e_rho by
  // their magnitudes. sqrt's tangent at base (any t >= sqrt(base) gives sqrt(x) <= t + (x - base)
  // / (2t)) turns it into a line in rho.
  double base = add_up(s.c, centred_range(s, 1u << slot).upper());
  double a_rho = 0.0;
  if (s.slots > slot) {
    a_rho = s.a[slot];
    base = add_up(base, std::max(0.0, s.q[pair_index(slot, slot)]));
    for (int k = 0; k < slot; ++k) base = add_up(base, std::abs(s.q[pair_index(k, slot)]));
  }
  PieceBound p;
  if (!(base >= 0.0) || !std::isfinite(base)) return p;
  if (base == 0.0) return {0.0, 0.0};
  const Interval t(sqrt_up(base));
  const Interval lean = Interval(a_rho) / (2.0 * t);
  p.u_a = std::max(0.0, upper_bound(t - lean));
  p.u_b = std::max(0.0, upper_bound(t + lean));
  return p;
}

struct SpeedSearch {
  const Problem& pb;
  const SpeedLine& line;
  Box& box;
  Workspace& w;
  int slot;
  bool stopped = false;
  double excess = -kInf;  // the largest bound above the line, where the box failed
  double failed_at = 0.0;

  void emit(double rho_a, double rho_b, const PieceBound& p) {
    box.bound_x.push_back(rho_a);
    box.bound_u.push_back(p.u_a);
    box.bound_x.push_back(rho_b);
    box.bound_u.push_back(p.u_b);
  }
  double miss(double rho_a, double rho_b, const PieceBound& p) const {
    return std::max(p.u_a - line.at(rho_a), p.u_b - line.at(rho_b));
  }
  void fail(double value, double rho) {
    if (value > excess) {
      excess = value;
      failed_at = rho;
    }
  }
  // Whether the bound at the single speed rho (in motion) meets the line; false stops the search.
  bool point_passes(double rho, double piece_miss) {
    const PieceBound at = piece_bound(pb, slot, rho, rho, w, /*at_rest=*/false);
    const double point_miss = at.u_a - line.at(rho);
    if (point_miss <= 0.0) return true;
    stopped = true;
    fail(std::max(point_miss, piece_miss), rho);
    return false;
  }
  // The bound on [rho_a, rho_b] (already evaluated as p, its ends' single speeds checked): kept if it
  // passes, else halved while the bound at single speeds passes.
  void refine(double rho_a, double rho_b, const PieceBound& p, int depth) {
    const double m = miss(rho_a, rho_b, p);
    if (m <= 0.0 || stopped || depth == kMaxSpeedDepth) {
      if (m > 0.0) {
        stopped = true;
        fail(m, p.u_a - line.at(rho_a) > p.u_b - line.at(rho_b) ? rho_a : rho_b);
      }
      emit(rho_a, rho_b, p);
      return;
    }
    const double mid = 0.5 * (rho_a + rho_b);
    const PieceBound left = piece_bound(pb, slot, rho_a, mid, w), right = piece_bound(pb, slot, mid, rho_b, w);
    if (!point_passes(mid, m)) {
      emit(rho_a, mid, left);
      emit(mid, rho_b, right);
      return;
    }
    refine(rho_a, mid, left, depth + 1);
    refine(mid, rho_b, right, depth + 1);
  }
};

// The coordinate the bound at speed rho moves most with (sum over the rows of |dw_r/de_k|), or the
// widest relative to `scale` when w's remainders outweigh every coefficient (wide joint boxes put
// sin and cos into the remainders entirely, and a coefficient-only choice would never split them).
int split_coordinate(const Problem& pb, const Box& box, const std::vector<double>& scale, double rho, Workspace& w) {
  const int dims = static_cast<int>(box.lo.size());
  std::array<double, kMaxAffineSymbols> weight{};
  double remainder = 0.0;
  for (int r : pb.rows) {
    const Taylor2 x = w.A[r] + rho * w.B[r] + (rho * rho) * w.C[r];
    remainder += x.r;
    for (int k = 0; k < std::min(dims, x.slots); ++k) weight[k] += std::abs(x.a[k]);
  }
  const int best = static_cast<int>(std::max_element(weight.begin(), weight.begin() + dims) - weight.begin());
  if (weight[best] >= remainder) return best;
  int widest = 0;
  for (int k = 1; k < dims; ++k)
    if ((box.hi[k] - box.lo[k]) / scale[k] > (box.hi[widest] - box.lo[widest]) / scale[widest]) widest = k;
  return widest;
}

// The widest searched joint (relative to its range), for boxes M's enclosure cannot solve on.
int widest_joint(const Problem& pb, const Layout& layout, const Box& box) {
  int best = -1;
  double widest = -1.0;
  for (int k = 0; k < static_cast<int>(layout.joints.size()); ++k) {
    const int j = layout.joints[k];
    const double width = (box.hi[k] - box.lo[k]) / (pb.upper[j] - pb.lower[j]);
    if (j > 0 && width > widest) {
      widest = width;
      best = k;
    }
  }
  return best;
}

// ||P (a + rho b + rho^2 c)|| at the centre.
double centre_norm(const Problem& pb, const Workspace& w, double rho, bool at_rest) {
  double s = 0.0;
  for (int r : pb.rows) {
    const double v = (at_rest ? w.a0[r] : w.a[r]) + rho * w.b[r] + rho * rho * w.c[r];
    s += v * v;
  }
  return std::sqrt(s);
}

// The exact values at the box's centre over a grid of speeds, and at the speed (refined by golden
// section around the grid's best) where the norm is furthest above the line.
void centre_samples(const Problem& pb, const Layout& layout, const SpeedLine& line, Box& box, Workspace& w) {
  const int n = pb.n;
  Evaluation<double>& ev = w.centre;
  const double p = decode(pb, layout, box, ev, static_cast<double*>(nullptr), w.centre_direction.data());
  masses(pb, p, ev, {.error = false});
  for (int i = 0; i < n; ++i) ev.qdot[i] = w.centre_direction[i];
  bias_errors(pb, p, ev);
  w.centre_llt.compute(as_matrix(ev.M, n));  // into the workspace's storage: no allocation per box
  auto solve = [&](auto&& fill, std::vector<double>& out) {
    for (int i = 0; i < n; ++i) w.centre_rhs(i) = fill(i);
    w.centre_x = w.centre_llt.solve(w.centre_rhs);
    for (int i = 0; i < n; ++i) out[i] = w.centre_x(i);
  };
  // a at rho > 0 (with the Coulomb error of d's signs) and at rest (g_tilde alone, kept in ev.g).
  solve(
      [&](int i) {
        return ev.g[i] + friction_error(pb, i, w.centre_direction[i]) - pb.viscous_error[i] * w.centre_direction[i];
      },
      w.a);
  solve([&](int i) { return pb.viscous_error[i] * w.centre_direction[i]; }, w.b);
  solve([&](int i) { return ev.cor[i]; }, w.c);
  solve([&](int i) { return ev.g[i]; }, w.a0);
  box.samples.clear();
  box.samples.emplace_back(0.0, centre_norm(pb, w, 0.0, true));
  int best = 0;
  double best_ratio = -kInf;
  for (int j = 1; j <= kCentreSpeeds; ++j) {
    const double rho = line.v_max * j / kCentreSpeeds;
    const double h = centre_norm(pb, w, rho, false);
    box.samples.emplace_back(rho, h);
    const double ratio = h / std::max(line.l0 + line.l1 * rho, 1e-300);
    if (ratio > best_ratio) {
      best_ratio = ratio;
      best = j;
    }
  }
  double lo = line.v_max * std::max(0, best - 1) / kCentreSpeeds,
         hi = line.v_max * std::min(kCentreSpeeds, best + 1) / kCentreSpeeds;
  auto ratio = [&](double rho) { return centre_norm(pb, w, rho, false) / std::max(line.l0 + line.l1 * rho, 1e-300); };
  std::tie(lo, hi) = bounds_detail::golden_section_minimum([&](double rho) { return -ratio(rho); }, lo, hi, 40);
  const double rho = 0.5 * (lo + hi);
  if (rho > 0.0) box.samples.emplace_back(rho, centre_norm(pb, w, rho, false));
}

}  // namespace

void evaluate_state_box(const Problem& pb, const Layout& layout, const SpeedLine& line,
                        const std::vector<double>& scale, Box& box, Workspace& w) {
  if (box.tag < 0) {
    evaluate_joint_box(pb, layout, line, scale, box, w.joint_box);
    return;
  }
  const int n = pb.n;
  const int dims = static_cast<int>(box.lo.size());
  box.fan_out = 0;
  box.bound_x.clear();
  box.bound_u.clear();
  box.complete = true;
  box.excess = 0.0;
  centre_samples(pb, layout, line, box, w);

  Evaluation<Taylor2>& ev = w.taylor;
  const Taylor2 p = decode_variables(pb, layout, box, ev, w.taylor_direction.data());
  masses(pb, p, ev, {.error = false});
  for (int i = 0; i < n; ++i) ev.qdot[i] = w.taylor_direction[i];
  bias_errors(pb, p, ev);
  bool coulomb = false;
  for (int i = 0; i < n; ++i) {
    w.coulomb[i] = coulomb_error(pb, i, range(w.taylor_direction[i]), false);
    coulomb = coulomb || !(w.coulomb[i].lower() == 0.0 && w.coulomb[i].upper() == 0.0);
  }
  // a, b, c (and a at rest when Coulomb friction enters a) as the columns of one solve.
  const int columns = coulomb ? 4 : 3;
  for (int i = 0; i < n; ++i) {
    w.rhs[i * columns] = ev.g[i] + Taylor2(w.coulomb[i]);
    w.rhs[i * columns + 1] = pb.viscous_error[i] * w.taylor_direction[i];
    w.rhs[i * columns + 2] = ev.cor[i];
    if (coulomb) w.rhs[i * columns + 3] = ev.g[i];
  }
  const bool solved = preconditioned_solve(n, ev.M.data(), w.rhs.data(), w.taylor_solve, w.columns.data(), columns);
  if (solved)
    for (int i = 0; i < n; ++i) {
      w.A[i] = w.columns[i * columns];
      w.B[i] = w.columns[i * columns + 1];
      w.C[i] = w.columns[i * columns + 2];
      if (coulomb) w.A0[i] = w.columns[i * columns + 3];
    }
  if (!solved) {
    // M too wide for the solve: plain intervals, ||M^-1 e|| <= ||e|| / lambda_min(M) (or the
    // Krawczyk bound), the triangle inequality in rho (a convex quadratic: below its chord), and
    // the widest joint M depends on bisected.
    Evaluation<Interval>& iv = w.box;
    const Interval pi = decode(pb, layout, box, iv, static_cast<Interval*>(nullptr), w.direction.data());
    masses(pb, pi, iv, {.error = false});
    for (int i = 0; i < n; ++i) iv.qdot[i] = w.direction[i];
    bias_errors(pb, pi, iv);
    const IntervalMatrix M = as_matrix(iv.M, n, n);
    // lambda_min(M) from its Taylor models too: the diagonal shift keeps it where intervals lose it.
    for (int k = 0; k < n * n; ++k) w.affine.M[k] = to_affine(ev.M[k]);
    const double lambda = std::max(affine_min_eigenvalue_lower(w.affine.M, n), pb.lambda_floor);
    std::vector<int> all(n);
    std::iota(all.begin(), all.end(), 0);
    auto norm = [&](auto&& fill) {
      IntervalMatrix e(n, 1);
      for (int i = 0; i < n; ++i) e.a[i] = fill(i);
      const double krawczyk = proven::solve_vector_norm_upper(M, e, pb.rows, pb.lambda_floor);
      if (!(lambda > 0.0)) return krawczyk;
      const double by_lambda = div_up(proven::vector_norm_upper(e, all), lambda);
      return std::isnan(krawczyk) ? by_lambda : std::min(krawczyk, by_lambda);
    };
    const double na = norm([&](int i) { return iv.g[i] + coulomb_error(pb, i, w.direction[i], true); });
    const double nb = norm([&](int i) { return pb.viscous_error[i] * w.direction[i]; });
    const double nc = norm([&](int i) { return iv.cor[i]; });
    const double top = add_up(na, add_up(mul_up(nb, line.v_max), mul_up(nc, mul_up(line.v_max, line.v_max))));
    box.bound_x = {0.0, line.v_max};
    box.bound_u = {std::isnan(na) ? kInf : na, std::isnan(top) ? kInf : top};
    box.complete = false;
    box.excess = kInf;
    const int k = relative_variation_split(ev.M, n, dims);
    box.split = k >= 0 ? k : widest_joint(pb, layout, box);
    return;
  }
  if (!coulomb) w.A0 = w.A;

  SpeedSearch search{pb, line, box, w, dims};
  // The low speeds a joint box covered, while its points still meet the line (it may have moved).
  for (std::size_t k = 0; k < box.carried_x.size(); ++k)
    if (box.carried_u[k] > line.at(box.carried_x[k])) box.speed_from = 0.0;
  const double from = box.speed_from;
  if (from > 0.0) {
    for (std::size_t k = 0; k < box.carried_x.size(); ++k) {
      box.bound_x.push_back(box.carried_x[k]);
      box.bound_u.push_back(box.carried_u[k]);
    }
  } else {
    box.carried_x.clear();
    box.carried_u.clear();
    const PieceBound rest = piece_bound(pb, dims, 0.0, 0.0, w, /*at_rest=*/true);
    search.emit(0.0, 0.0, rest);
    if (rest.u_a > line.at(0.0)) search.fail(rest.u_a - line.at(0.0), 0.0);
  }
  const PieceBound all = piece_bound(pb, dims, from, line.v_max, w);
  const double m = search.miss(from, line.v_max, all);
  if (m <= 0.0 || (search.point_passes(from, m) && search.point_passes(line.v_max, m)))
    search.refine(from, line.v_max, all, 0);
  else
    search.emit(from, line.v_max, all);
  box.complete = search.excess <= 0.0;
  box.excess = std::max(0.0, search.excess);
  box.split = box.complete || dims == 0 ? -1 : split_coordinate(pb, box, scale, search.failed_at, w);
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

// Where M's Taylor solve fails, M varies too much relative to itself over the box (its heavy
// entries by tens of per cent): the coordinate that moves D^-1/2 M D^-1/2 most (D = diag of M at
// the centre; a row-sum norm of each coordinate's linear, square and half its mixed coefficients),
// or -1 when the remainders outweigh it (wide boxes put sin and cos into them). Absolute weights
// would split where M is heavy, not where it varies.
int relative_variation_split(const std::vector<Taylor2>& M, int n, int dims) {
  std::array<double, kMaxAffineSymbols> d{};
  for (int i = 0; i < n; ++i) d[i] = 1.0 / std::sqrt(std::max(M[i * n + i].c, 1e-300));
  auto row_norm = [&](auto&& entry) {
    double norm = 0.0;
    for (int i = 0; i < n; ++i) {
      double row = 0.0;
      for (int j = 0; j < n; ++j) row += d[i] * entry(M[i * n + j]) * d[j];
      norm = std::max(norm, row);
    }
    return norm;
  };
  int best = -1;
  double best_weight = 0.0;
  for (int k = 0; k < dims; ++k) {
    const double weight = row_norm([k](const Taylor2& t) {
      if (k >= t.slots) return 0.0;
      double v = std::abs(t.a[k]);
      for (int m = 0; m < t.slots; ++m)
        v += (m == k ? 1.0 : 0.5) * std::abs(t.q[m < k ? pair_index(m, k) : pair_index(k, m)]);
      return v;
    });
    if (weight > best_weight) best = k, best_weight = weight;
  }
  return row_norm([](const Taylor2& t) { return t.r; }) <= best_weight ? best : -1;
}

}  // namespace dyra::proven::box
