#include "robot/bounds/joint_box_bound.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "robot/bounds/affine_matrix.hpp"

namespace dyra::proven::box {
namespace {

constexpr int kCheapFaceJoints = 3;  // the most joints whose direction faces split early

// The columns of the right-hand side: a at rest (g_tilde), a in motion (with the Coulomb error of
// any sign), F's columns (when a viscous error is there), Gamma's n (n + 1) / 2 columns.
struct Columns {
  int n = 0, viscous = 0, total = 0;
  int gamma() const { return 2 + viscous; }
  int pair(int j, int k) const {  // j <= k: Gamma's column of d_j d_k (j = k: d_j^2)
    return gamma() + k * (k + 1) / 2 + j;
  }
};

Columns columns_of(const Problem& pb) {
  Columns c;
  c.n = pb.n;
  const bool viscous = std::any_of(pb.viscous_error.begin(), pb.viscous_error.end(), [](double v) { return v != 0.0; });
  c.viscous = viscous ? pb.n : 0;
  c.total = c.gamma() + pb.n * (pb.n + 1) / 2;
  return c;
}

// The joint and payload coordinates of a state box (joints, direction, payload).
void joint_coordinates(const Layout& layout, const Box& box, JointBoxWorkspace& w) {
  const int joints = static_cast<int>(layout.joints.size());
  w.layout.joints = layout.joints;
  w.layout.state = false;
  w.layout.payload = layout.payload;
  w.layout.n = layout.n;
  w.joints.lo.assign(box.lo.begin(), box.lo.begin() + joints);
  w.joints.hi.assign(box.hi.begin(), box.hi.begin() + joints);
  if (layout.payload) {
    w.joints.lo.push_back(box.lo.back());
    w.joints.hi.push_back(box.hi.back());
  }
}

// The full box's index of the joint box's coordinate k.
int full_index(const Layout& layout, const Box& box, int k) {
  return k < static_cast<int>(layout.joints.size()) ? k : static_cast<int>(box.lo.size()) - 1;
}

// n_tilde's parts as the right-hand side (row-major n x columns) for a scalar T: Gamma by
// polarisation, c(e_j + e_k) - c(e_j) - c(e_k) = 2 Gamma_jk, scaled by an upper bound of
// 1 / sqrt(2) (a larger factor on the column and the smaller monomial keep |m| <= 1); for a
// payload on a revolute chain from its point's kinematics (payload_coriolis_tensor).
// Gamma's off-diagonal columns carry 2 h Gamma_jk, h this upper bound of 1 / sqrt(2).
const double half_root2 = sqrt_up(0.5);

template <class T, class Coulomb>
void fill_right_hand_side(const Problem& pb, const Columns& col, const T& p, Coulomb&& coulomb, Evaluation<T>& ev,
                          std::vector<T>& rhs) {
  const int n = pb.n, m = col.total;
  rhs.resize(static_cast<std::size_t>(n) * m);
  if (pb.payload_tensor) {
    // j < k: the monomial sqrt(2) d_j d_k carries 2 J_i . H_jk / sqrt(2).
    payload_coriolis_tensor(pb, p, ev, [&](int i, int j, int k, const T& v) {
      rhs[i * m + col.pair(j, k)] = j == k ? v : (2.0 * half_root2) * v;
    });
  } else {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) ev.qdot[i] = T(i == j ? 1.0 : 0.0);
      coriolis_errors(pb, p, ev);
      for (int i = 0; i < n; ++i) rhs[i * m + col.pair(j, j)] = ev.cor[i];
    }
    for (int k = 1; k < n; ++k)
      for (int j = 0; j < k; ++j) {
        for (int i = 0; i < n; ++i) ev.qdot[i] = T(i == j || i == k ? 1.0 : 0.0);
        coriolis_errors(pb, p, ev);
        for (int i = 0; i < n; ++i)
          rhs[i * m + col.pair(j, k)] =
              half_root2 * (ev.cor[i] - rhs[i * m + col.pair(j, j)] - rhs[i * m + col.pair(k, k)]);
      }
  }
  gravity_errors(pb, p, ev);
  for (int i = 0; i < n; ++i) {
    rhs[i * m] = ev.g[i];
    rhs[i * m + 1] = ev.g[i] + coulomb(i);
    for (int j = 0; j < col.viscous; ++j) rhs[i * m + 2 + j] = T(i == j ? pb.viscous_error[i] : 0.0);
  }
}

// Whether n_tilde is a payload's alone, (p_hat - p) R(q, q') with R a unit point mass's torques
// from its point's kinematics (no friction error).
bool payload_alone(const Problem& pb) {
  if (!pb.payload_tensor || !pb.unit) return false;
  for (int i = 0; i < pb.n; ++i)
    if (pb.viscous_error[i] != 0.0 || magnitude(coulomb_error(pb, i, Interval(-1.0, 1.0), false)) != 0.0) return false;
  return true;
}

// R's columns as the right-hand side (through the third-order twin where masses() posed it, in
// the coordinates g uses too), for n_tilde = (p_hat - p) R: returns sup |p_hat - p| over the box,
// the factor every column's bound then takes. Out of the models, the payload's factor no longer
// multiplies R's cubic terms and remainders into theirs. The factor is exact where |p_hat - p|
// and ||M^-1 R|| peak at the same end of the box's payload range.
double fill_payload_right_hand_side(const Problem& pb, const Columns& col, const Box& joints, Evaluation<Taylor2>& ev,
                                    std::vector<Taylor2>& rhs) {
  const int n = pb.n, m = col.total;
  rhs.resize(static_cast<std::size_t>(n) * m);
  auto fill = [&](auto& e, auto&& lower, auto&& pose_for_gravity) {
    payload_unit_coriolis_tensor(pb, e, [&](int i, int j, int k, const auto& v) {
      rhs[i * m + col.pair(j, k)] = j == k ? lower(v) : (2.0 * half_root2) * lower(v);
    });
    pose_for_gravity();
    payload_jacobian(pb, e);
    payload_gravity(pb, e, e.g.data());
    for (int i = 0; i < n; ++i) rhs[i * m] = rhs[i * m + 1] = lower(e.g[i]);
  };
  // The twin's poses are at q1 = 0 (masses()): they hold for g where g is free of q1.
  if (ev.third->posed && (pb.state_joints.empty() || pb.state_joints.front() != 0)) {
    const ThirdOrderCoordinates& x = ev.third->coordinates;
    fill(
        *ev.third->ev, [&](const Taylor3& v) { return lowered(v, x); }, [] {});
  } else {
    fill(
        ev, [](const Taylor2& v) { return v; }, [&] { gravity_poses(pb, ev); });
  }
  return magnitude(Interval(pb.payload->nominal) - Interval(joints.lo.back(), joints.hi.back()));
}

// u(rho) = sqrt(alpha + 2 rho^2 beta + rho^4 gamma^2) + rho b, rounded up.
double profile(double alpha, double beta, double gamma, double b, double rho) {
  const double r2 = mul_up(rho, rho);
  const double s = add_up(alpha, add_up(mul_up(2.0 * r2, beta), mul_up(mul_up(r2, r2), mul_up(gamma, gamma))));
  return add_up(sqrt_up(s), mul_up(rho, b));
}

struct Ends {
  double rest = 0.0, moving = 0.0, top = 0.0;
  double gamma = 0.0, b = 0.0;  // sup ||Y|| and sup ||B|| over the box (their vertices' largest)
};

// The transposed second flattening of Y: row (r n + k), column j holds S_r[j][k], the symmetric
// slice with (Y m(d))_r = d' S_r d, from Y's columns (V's from column `first`).
void fill_slices(const IntervalMatrix& V, int rows, int n, int first, IntervalMatrix& Ft) {
  static const Interval twice_h = 2.0 * Interval(half_root2);
  for (int r = 0; r < rows; ++r)
    for (int k = 0; k < n; ++k)
      for (int j = 0; j <= k; ++j) {
        const Interval y = V(r, first + k * (k + 1) / 2 + j);
        const Interval s = j == k ? y : y / twice_h;
        Ft(r * n + k, j) = s;
        Ft(r * n + j, k) = s;
      }
}

// The bound's values over the box from the Taylor models of P M^-1 [rhs], vertex by vertex. At each
// vertex sup_d ||Y m(d)|| is bounded by ||Y|| (unit m in place of m(d)) and, where that vertex's
// value at v_max misses `top_line`, by the smaller of it and ||[S_1 ... S_rows]||, as
// u'Y m(d) = d'[S_1 ... S_rows](u (x) d) with |u (x) d| = 1. The slices are tighter on small boxes
// (the P560's searched peak: 1.1 % above the directions' most against 1.6 %), ||Y|| on wide ones.
Ends vertex_bound(const Problem& pb, const Columns& col, double v_max, double top_line, JointBoxWorkspace& w) {
  const int n = pb.n, rows = static_cast<int>(pb.rows.size()), m = col.total, pairs = m - col.gamma();
  Ends e;
  if (w.Yt.rows != pairs || w.Yt.cols != rows) w.Yt = IntervalMatrix(pairs, rows);
  if (w.Ft.rows != rows * n || w.Ft.cols != n) w.Ft = IntervalMatrix(rows * n, n);
  if (w.B.rows != rows || w.B.cols != std::max(col.viscous, 1)) w.B = IntervalMatrix(rows, std::max(col.viscous, 1));
  for_each_taylor_vertex(w.Px.data(), rows, m, [&](const IntervalMatrix& V) {
    double rest = 0.0, alpha = 0.0, beta = 0.0;
    for (int r = 0; r < rows; ++r) {
      const double a0 = magnitude(V(r, 0)), a = magnitude(V(r, 1));
      rest = add_up(rest, mul_up(a0, a0));
      alpha = add_up(alpha, mul_up(a, a));
      for (int c = 0; c < pairs; ++c) w.Yt(c, r) = V(r, col.gamma() + c);
      for (int j = 0; j < col.viscous; ++j) w.B(r, j) = V(r, 2 + j);
    }
    for (int c = 0; c < pairs; ++c) {
      Interval t(0.0);
      for (int r = 0; r < rows; ++r) t += w.Yt(c, r) * V(r, 1);
      const double mt = magnitude(t);
      beta = add_up(beta, mul_up(mt, mt));
    }
    beta = sqrt_up(beta);
    const double b = col.viscous ? spectral_norm_upper(w.B) : 0.0;
    double gamma = spectral_norm_upper(w.Yt);
    if (!(profile(alpha, beta, gamma, b, v_max) <= top_line)) {
      fill_slices(V, rows, n, col.gamma(), w.Ft);
      const double sliced = spectral_norm_upper(w.Ft);
      if (sliced < gamma || std::isnan(gamma)) gamma = sliced;
    }
    if (std::isnan(gamma) || std::isnan(b)) {
      e = {kInf, kInf, kInf};
      return false;
    }
    e.rest = std::max(e.rest, sqrt_up(rest));
    e.moving = std::max(e.moving, sqrt_up(alpha));
    e.top = std::max(e.top, profile(alpha, beta, gamma, b, v_max));
    e.gamma = std::max(e.gamma, gamma);
    e.b = std::max(e.b, b);
    return true;
  });
  return e;
}

// sup ||P x|| over the box for the Taylor models x of rows `pb.rows` in column `c` of w.x: the sum
// of squares in second order (at a maximum its linear terms vanish, where an affine vertex bound
// keeps them).
double taylor_norm_upper(const Problem& pb, const Columns& col, int c, const JointBoxWorkspace& w) {
  Taylor2 s(0.0);
  for (int r : pb.rows) s += square(w.x[r * col.total + c]);
  const double top = add_up(s.c, centred_range(s).upper());
  return std::isfinite(top) ? sqrt_up(std::max(0.0, top)) : kInf;
}

// u(rho) = moving + rho b + rho^2 gamma, rounded up: ||A + rho B d + rho^2 Y m(d)|| for every
// direction (|m(d)| = |d|^2 = 1), convex in rho, so a line above it at 0 and rho is above it between.
double low_speed_bound(const Ends& e, double rho) {
  return add_up(e.moving, add_up(mul_up(rho, e.b), mul_up(mul_up(rho, rho), e.gamma)));
}

// The largest speed up to v_max where low_speed_bound meets the line (0 where it does not at 0).
double low_speed_reach(const Ends& e, const SpeedLine& line) {
  if (!(low_speed_bound(e, 0.0) <= line.at(0.0))) return 0.0;
  if (low_speed_bound(e, line.v_max) <= line.at(line.v_max)) return line.v_max;
  // gamma rho^2 + (b - (1 + tol) l1) rho + (moving - (1 + tol) l0) = 0, the root above 0.
  const double qa = e.gamma, qb = e.b - (1.0 + line.tol) * line.l1, qc = e.moving - (1.0 + line.tol) * line.l0;
  double rho = qa > 0.0 ? (-qb + std::sqrt(std::max(0.0, qb * qb - 4.0 * qa * qc))) / (2.0 * qa)
                        : (qb < 0.0 ? -qc / qb : line.v_max);
  rho = std::clamp(rho * (1.0 - 1e-9), 0.0, line.v_max);
  return low_speed_bound(e, rho) <= line.at(rho) ? rho : 0.0;
}

// The same bound at the box's centre in double arithmetic: what the box's bound tends to as it
// shrinks (the Coulomb error by its largest magnitude in every row). With a payload range, at its
// two ends: n_tilde vanishes at the nominal payload, often the centre.
Ends centre_bound(const Problem& pb, const Columns& col, double v_max, JointBoxWorkspace& w) {
  const int n = pb.n, m = col.total, rows = static_cast<int>(pb.rows.size());
  Evaluation<double>& ev = w.centre;
  const double centre_p = decode<double>(pb, w.layout, w.joints, ev, nullptr, nullptr);
  Ends worst;
  for (int end = 0; end < (w.layout.payload ? 2 : 1); ++end) {
    const double p = w.layout.payload ? (end ? w.joints.hi.back() : w.joints.lo.back()) : centre_p;
    masses(pb, p, ev, {.error = false});
    std::vector<double>& rhs = w.centre_values;
    fill_right_hand_side(
        pb, col, p, [&](int i) { return magnitude(coulomb_error(pb, i, Interval(-1.0, 1.0), false)); }, ev, rhs);
    w.centre_llt.compute(as_matrix(ev.M, n));
    w.centre_rhs =
        Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(rhs.data(), n, m);
    w.centre_x = w.centre_llt.solve(w.centre_rhs);
    Matrix& X = w.centre_rows;
    X.resize(rows, m);
    for (int r = 0; r < rows; ++r) X.row(r) = w.centre_x.row(pb.rows[r]);
    const auto a = X.col(1);
    const auto Y = X.rightCols(m - col.gamma());
    // Largest singular values through the rows x rows Gram matrices (a heuristic: no rounding care),
    // in the workspace's storage.
    auto largest_singular_value = [&](const auto& part) {
      w.centre_gram.noalias() = part * part.transpose();
      w.centre_eigen.compute(w.centre_gram, Eigen::EigenvaluesOnly);
      return std::sqrt(std::max(0.0, w.centre_eigen.eigenvalues().maxCoeff()));
    };
    w.centre_slices.resize(rows * n, n);
    for (int r = 0; r < rows; ++r)
      for (int k = 0; k < n; ++k)
        for (int j = 0; j <= k; ++j) {
          const double y = Y(r, k * (k + 1) / 2 + j), sym = j == k ? y : y / (2.0 * half_root2);
          w.centre_slices(r * n + k, j) = sym;
          w.centre_slices(r * n + j, k) = sym;
        }
    // The slices' Gram matrix is n x n: their norm through (F')' F'.
    w.centre_gram.noalias() = w.centre_slices.transpose() * w.centre_slices;
    w.centre_eigen.compute(w.centre_gram, Eigen::EigenvaluesOnly);
    const double gamma =
        std::min(largest_singular_value(Y), std::sqrt(std::max(0.0, w.centre_eigen.eigenvalues().maxCoeff())));
    const double b = col.viscous ? largest_singular_value(X.middleCols(2, col.viscous)) : 0.0;
    w.centre_ya.noalias() = Y.transpose() * a;
    const double alpha = a.squaredNorm(), beta = w.centre_ya.norm();
    worst.rest = std::max(worst.rest, X.col(0).norm());
    worst.moving = std::max(worst.moving, std::sqrt(alpha));
    worst.top = std::max(worst.top,
                         std::sqrt(alpha + 2 * v_max * v_max * beta + std::pow(v_max, 4) * gamma * gamma) + v_max * b);
  }
  return worst;
}

// Plain intervals where M's Taylor solve fails: ||M^-1 e|| <= ||e|| / lambda_min(M) (or the
// problem's floor of it) or the
// Krawczyk bound, d over the cube [-1, 1]^n (which holds the sphere), the triangle inequality in rho.
Ends interval_bound(const Problem& pb, JointBoxWorkspace& w, double v_max) {
  const int n = pb.n;
  Evaluation<Interval>& iv = w.box;
  const Interval p = decode<Interval>(pb, w.layout, w.joints, iv, nullptr, nullptr);
  masses(pb, p, iv, {.error = false});
  for (int i = 0; i < n; ++i) iv.qdot[i] = Interval(-1.0, 1.0);
  coriolis_errors(pb, p, iv);
  gravity_errors(pb, p, iv);
  const IntervalMatrix M = as_matrix(iv.M, n, n);
  auto norm = [&](auto&& fill) {
    IntervalMatrix e(n, 1);
    for (int i = 0; i < n; ++i) e.a[i] = fill(i);
    const double v = proven::solve_vector_norm_upper(M, e, pb.rows, pb.lambda_floor);
    return std::isnan(v) ? kInf : v;
  };
  const double rest = norm([&](int i) { return iv.g[i]; });
  const double na = norm([&](int i) { return iv.g[i] + coulomb_error(pb, i, Interval(-1.0, 1.0), false); });
  const double nb = norm([&](int i) { return pb.viscous_error[i] * Interval(-1.0, 1.0); });
  const double nc = norm([&](int i) { return iv.cor[i]; });
  return {rest, na, add_up(na, add_up(mul_up(nb, v_max), mul_up(nc, mul_up(v_max, v_max))))};
}

}  // namespace

void evaluate_joint_box(const Problem& pb, const Layout& layout, const SpeedLine& line,
                        const std::vector<double>& scale, Box& box, JointBoxWorkspace& w) {
  const int n = pb.n, rows = static_cast<int>(pb.rows.size());
  const Columns col = columns_of(pb);
  joint_coordinates(layout, box, w);
  box.samples.clear();
  box.split = -1;
  box.fan_out = 0;

  Evaluation<Taylor2>& ev = w.taylor;
  const Taylor2 p = decode_variables<Taylor2>(pb, w.layout, w.joints, ev, nullptr);
  masses(pb, p, ev, {.error = false});
  // With a payload alone, M^-1 R and the payload's factor apart; else M^-1 n_tilde.
  double factor = 1.0;
  if (payload_alone(pb))
    factor = fill_payload_right_hand_side(pb, col, w.joints, ev, w.rhs);
  else
    fill_right_hand_side(
        pb, col, p, [&](int i) { return Taylor2(coulomb_error(pb, i, Interval(-1.0, 1.0), false)); }, ev, w.rhs);
  w.x.resize(w.rhs.size());
  const bool solved = preconditioned_solve(n, ev.M.data(), w.rhs.data(), w.solve, w.x.data(), col.total);
  Ends e;
  if (solved) {
    w.Px.resize(static_cast<std::size_t>(rows) * col.total);
    w.W.resize(static_cast<std::size_t>(rows) * col.total);
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < col.total; ++c) {
        w.Px[r * col.total + c] = w.x[pb.rows[r] * col.total + c];
        w.W[r * col.total + c] = to_affine(w.Px[r * col.total + c]);
      }
    // The vertices test the line against the values before the factor.
    e = vertex_bound(pb, col, line.v_max, factor > 0.0 ? div_down(line.at(line.v_max), factor) : kInf, w);
    e.rest = std::min(e.rest, taylor_norm_upper(pb, col, 0, w));
    e.moving = std::min(e.moving, taylor_norm_upper(pb, col, 1, w));
    e.top = std::min(e.top, low_speed_bound(e, line.v_max));
    if (factor != 1.0)
      for (double* v : {&e.rest, &e.moving, &e.top, &e.gamma, &e.b}) *v = mul_up(*v, factor);
  } else {
    e = interval_bound(pb, w, line.v_max);
  }
  box.bound_x = {0.0, 0.0, line.v_max};
  box.bound_u = {e.rest, e.moving, e.top};
  box.excess = std::max({e.rest - line.at(0.0), e.moving - line.at(0.0), e.top - line.at(line.v_max)});
  box.complete = box.excess <= 0.0;
  box.excess = std::max(0.0, box.excess);
  if (box.complete) return;

  const int dims = static_cast<int>(w.joints.lo.size());
  // The widest coordinate relative to its scale (as a full-box index), of the joints only or of all.
  auto widest = [&](bool joints_only) {
    const int last = joints_only ? static_cast<int>(layout.joints.size()) : dims;
    int best = -1;
    double best_width = -1.0;
    for (int k = 0; k < last; ++k) {
      const int f = full_index(layout, box, k);
      const double width = (box.hi[f] - box.lo[f]) / scale[f];
      if (width > best_width) best = f, best_width = width;
    }
    return best;
  };
  if (!solved) {
    const int k = relative_variation_split(w.taylor.M, n, dims);
    box.split = k >= 0 ? full_index(layout, box, k) : widest(true);
    return;
  }
  const Ends c = centre_bound(pb, col, line.v_max, w);
  // Directions split into faces where the centre's own bound misses the line. A face has n - 1
  // direction coordinates: up to two, its boxes are cheap and it takes over at once; beyond, only
  // once the centre misses by at least what the box's width adds (joint splits alone cannot bring
  // the box below the line).
  const double near = 1.0 + 0.5 * line.tol;
  auto tensor_dominates = [&](double box_bound, double centre_bound, double at) {
    const double target = near * (line.l0 + line.l1 * at);
    return centre_bound > target && (n <= kCheapFaceJoints || box_bound - centre_bound <= centre_bound - target);
  };
  // Where the bound misses at rest or at low speeds, faces cannot help (those parts do not depend
  // on the direction): the joints are split until it meets the line there.
  const bool low_misses = e.rest > line.at(0.0) || e.moving > line.at(0.0);
  if (tensor_dominates(e.rest, c.rest, 0.0) || tensor_dominates(e.moving, c.moving, 0.0) ||
      (!low_misses && tensor_dominates(e.top, c.top, line.v_max))) {
    box.fan_out = 2 * n;
    // The speeds the low-speed bound covers stay proven here for every direction: the faces'
    // boxes start above them (with rest and low speeds at a peak of g_tilde, four faces would
    // each refine the same joints).
    box.speed_from = e.rest <= line.at(0.0) ? low_speed_reach(e, line) : 0.0;
    box.carried_x.clear();
    box.carried_u.clear();
    if (box.speed_from > 0.0) {
      box.carried_x = {0.0, 0.0, box.speed_from};
      box.carried_u = {e.rest, e.moving, low_speed_bound(e, box.speed_from)};
    }
    return;
  }
  // The coordinate the forms move most with, or the widest when the remainders dominate.
  std::array<double, kMaxAffineSymbols> weight{};
  double remainder = 0.0;
  for (std::size_t i = 0; i < w.W.size(); ++i) {
    if (low_misses && i % col.total > 1) continue;  // a and a at rest alone
    const Affine& a = w.W[i];
    remainder += a.r;
    for (int k = 0; k < std::min(dims, a.slots); ++k) weight[k] += std::abs(a.a[k]);
  }
  const int best = static_cast<int>(std::max_element(weight.begin(), weight.begin() + dims) - weight.begin());
  box.split = dims == 0 ? -1 : weight[best] >= remainder ? full_index(layout, box, best) : widest(false);
}

}  // namespace dyra::proven::box
