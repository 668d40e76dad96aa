#pragma once
// The robot's quantities on a box of the proven bounds' search space, for every scalar the searches
// use (double at a box's centre, Interval, Affine and Taylor2 over it): the true robot and the
// controller's model as chains (Problem), M and M_hat - M, g_hat - g and c_hat - c, the smooth part
// of n_tilde, and the decoding of a box into joints, speed direction, speed and payload. Internal to
// the robot module (src/robot/bounds/proven_bounds.cpp).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <type_traits>
#include <vector>

#include "dyra/robot/bounds.hpp"
#include "robot/bounds/affine_arithmetic.hpp"
#include "robot/bounds/branch_and_bound.hpp"
#include "robot/bounds/chain_dynamics.hpp"
#include "robot/bounds/interval.hpp"
#include "robot/bounds/interval_matrix.hpp"
#include "robot/bounds/robot_evaluator.hpp"
#include "robot/bounds/taylor_model.hpp"
#include "robot/bounds/third_order_mass.hpp"

namespace dyra::proven::box {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

inline RobotDescription without_inertia(const RobotDescription& robot) {
  RobotDescription unit = robot;
  for (LinkDescription& link : unit.links) {
    link.inertial = LinkInertial{};
    link.rotor_inertia = 0.0;
  }
  return unit;
}

// The true robot and the controller's model as chains, and what each bound searches over.
struct Problem {
  int n = 0;
  InnerLoop loop = InnerLoop::kAID;
  ChainData truth;
  std::optional<ChainData> unit, model;  // payload: a massless chain carrying a unit point mass; AID: M_hat's
  // AID whose model moves like the truth: the model's inertial parameters minus the truth's, so
  // M_hat - M, c_hat - c and g_hat - g come from one chain.
  std::optional<ChainData> difference;
  std::optional<PayloadRange> payload;
  Vector diagonal;
  std::vector<int> rows;
  std::vector<double> lower, upper;  // joint limits
  double lambda_floor = 0.0;         // proven lambda_min(M) >= it everywhere (mass_matrix_floor)
  bool payload_tensor = false;       // a payload on an all-revolute chain: payload_coriolis_tensor
  std::vector<int> mass_joints, state_joints;
  // Friction errors f_hat - f per joint: viscous, and Coulomb for q' > 0 and q' < 0.
  std::vector<double> viscous_error, coulomb_positive_error, coulomb_negative_error;
  const RobotDescription* truth_description = nullptr;
};

inline Problem make_problem(const RobotDescription& truth, const Estimate& estimate, const BoundsOptions& options,
                            const Vector& diagonal) {
  Problem pb;
  pb.n = truth.dof();
  pb.loop = estimate.loop;
  pb.truth_description = &truth;
  pb.diagonal = diagonal;
  pb.payload = estimate.payload;
  const Eigen::Vector3d offset = estimate.payload ? estimate.payload->offset : Eigen::Vector3d::Zero();
  pb.truth = proven::chain_data(truth, offset);
  if (estimate.payload) pb.unit = proven::chain_data(without_inertia(truth), offset);
  pb.payload_tensor =
      estimate.payload && std::all_of(truth.links.begin(), truth.links.end(),
                                      [](const LinkDescription& l) { return l.type == JointType::kRevolute; });
  if (estimate.model) pb.model = proven::chain_data(*estimate.model);
  if (pb.model && estimate.loop == InnerLoop::kAID && proven::same_kinematics(pb.truth, *pb.model))
    pb.difference = proven::inertia_difference(*pb.model, pb.truth);
  pb.rows = bounds_detail::all_or(options.psi_joints, pb.n);
  pb.lambda_floor = proven::mass_matrix_floor(pb.truth);  // the payload is a point mass >= 0
  // A revolute joint turning through more than a full turn: M, c and g are 2 pi-periodic in its
  // angle, so one period (a window just wider than 2 pi, from the lower limit) holds every value.
  const double period = next_up(2.0 * 3.141592653589793);  // > 2 pi (the double below pi, doubled)
  for (const LinkDescription& link : truth.links) {
    pb.lower.push_back(link.lower);
    const bool turns = link.type == JointType::kRevolute && link.upper - link.lower > period;
    pb.upper.push_back(turns ? add_up(link.lower, period) : link.upper);
  }
  // M and C do not depend on the first joint; g does not either when its axis is along gravity
  // (or it is prismatic). The estimate model's first joint must say the same.
  auto first_joint_free_of_gravity = [](const RobotDescription& r) {
    const LinkDescription& l = r.links.front();
    if (l.type == JointType::kPrismatic) return true;
    return (l.before_joint.linear() * l.axis).cross(r.gravity).squaredNorm() == 0.0;
  };
  // n_tilde has no gravity error at all when the loop cancels g exactly (g_hat = g) or n entirely.
  const bool no_gravity_error =
      !estimate.payload &&
      (estimate.loop == InnerLoop::kPFL || estimate.loop == InnerLoop::kSID || estimate.loop == InnerLoop::kGC);
  const bool gravity_free = no_gravity_error || (first_joint_free_of_gravity(truth) &&
                                                 (!estimate.model || first_joint_free_of_gravity(*estimate.model)));
  // Nor on the last joint when every chain's last body is symmetric about its axis (the boxes hold
  // it at 0).
  const auto free = [](const std::optional<ChainData>& c) { return !c || proven::last_joint_is_free(*c); };
  const int last =
      pb.n > 1 && proven::last_joint_is_free(pb.truth) && free(pb.unit) && free(pb.model) && free(pb.difference)
          ? pb.n - 1
          : -1;
  for (int j = 0; j < pb.n; ++j) {
    if (j == last) continue;
    if (j > 0) pb.mass_joints.push_back(j);
    if (j > 0 || !gravity_free) pb.state_joints.push_back(j);
  }
  const bool compensated = estimate.payload.has_value() || estimate.loop == InnerLoop::kPFL;
  for (int i = 0; i < pb.n; ++i) {
    const LinkDescription& l = truth.links[i];
    double v = 0.0, cp = 0.0, cn = 0.0;
    if (!compensated) {
      double vh = 0.0, cph = 0.0, cnh = 0.0;
      if (estimate.model) {
        const LinkDescription& e = estimate.model->links[i];
        vh = e.viscous;
        cph = e.coulomb_positive;
        cnh = e.coulomb_negative;
      }
      v = vh - l.viscous;
      cp = cph - l.coulomb_positive;
      cn = cnh - l.coulomb_negative;
    }
    pb.viscous_error.push_back(v);
    pb.coulomb_positive_error.push_back(cp);
    pb.coulomb_negative_error.push_back(cn);
  }
  return pb;
}

template <class T>
struct Evaluation;

// A second-order evaluation's third-order twin: its coordinates lifted (when masses() could), the
// chain posed there, and the payload's kinematics; M, Gamma and g_unit are computed in it and
// lowered back.
struct ThirdOrder {
  ThirdOrderCoordinates coordinates;
  std::unique_ptr<Evaluation<Taylor3>> ev;
  bool posed = false;  // by the last masses()
  explicit ThirdOrder(int n);
  ~ThirdOrder();
};

template <class T>
struct Evaluation {
  ChainScratch<T> truth, model;
  std::vector<T> q, s, c, qdot, zero, M, Mhat, E, g, ghat, cor, corhat, n_tilde, slope;
  std::vector<Vec3<T>> axis, jacobian, shift, base_axis, base_jacobian;  // payload_jacobian's
  std::unique_ptr<ThirdOrder> third;                                     // Taylor2's
  explicit Evaluation(int n)
      : truth(n),
        model(n),
        q(n),
        s(n),
        c(n),
        qdot(n, T(0.0)),
        zero(n, T(0.0)),
        M(n * n),
        Mhat(n * n),
        E(n * n),
        g(n),
        ghat(n),
        cor(n),
        corhat(n),
        n_tilde(n),
        slope(n),
        axis(n),
        jacobian(n),
        shift(n),
        base_axis(n),
        base_jacobian(n) {
    if constexpr (std::is_same_v<T, Taylor2>) third = std::make_unique<ThirdOrder>(n);
  }
};

inline ThirdOrder::ThirdOrder(int n) : coordinates(n), ev(std::make_unique<Evaluation<Taylor3>>(n)) {}
inline ThirdOrder::~ThirdOrder() = default;

template <class T>
void sines(const std::vector<T>& q, std::vector<T>& s, std::vector<T>& c) {
  for (std::size_t i = 0; i < q.size(); ++i) proven::sin_cos(q[i], &s[i], &c[i]);
}

// The link poses of the truth (and of the estimate model) at ev.s, ev.c.
template <class T>
void poses(const Problem& pb, Evaluation<T>& ev) {
  proven::chain_poses(pb.truth, ev.q.data(), ev.s.data(), ev.c.data(), ev.truth);
  if (pb.model && !pb.difference) proven::chain_poses(*pb.model, ev.q.data(), ev.s.data(), ev.c.data(), ev.model);
}

namespace payload_detail {
template <class T>
Vec3<T> times(const Mat3<T>& R, const Vec3<T>& x) {
  Vec3<T> y;
  for (int r = 0; r < 3; ++r) y[r] = R[3 * r] * x[0] + R[3 * r + 1] * x[1] + R[3 * r + 2] * x[2];
  return y;
}
template <class T>
Vec3<T> times_transposed(const Mat3<T>& R, const Vec3<T>& x) {
  Vec3<T> y;
  for (int r = 0; r < 3; ++r) y[r] = R[r] * x[0] + R[3 + r] * x[1] + R[6 + r] * x[2];
  return y;
}
template <class T>
Vec3<T> cross(const Vec3<T>& a, const Vec3<T>& b) {
  return Vec3<T>{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
template <class T>
T dot(const Vec3<T>& a, const Vec3<T>& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
template <class T>
Vec3<T> constant(const Eigen::Vector3d& x) {
  return {T(x(0)), T(x(1)), T(x(2))};
}
template <class T>
Mat3<T> identity() {
  Mat3<T> I;
  for (int k = 0; k < 9; ++k) I[k] = T(k % 4 == 0 ? 1.0 : 0.0);
  return I;
}
template <class T>
Mat3<T> product(const Mat3<T>& A, const Mat3<T>& B) {
  Mat3<T> C;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) C[3 * r + c] = A[3 * r] * B[c] + A[3 * r + 1] * B[3 + c] + A[3 * r + 2] * B[6 + c];
  return C;
}
}  // namespace payload_detail

// The payload point's Jacobian for an all-revolute chain after masses() (poses set): column k is
// J_k = s_w x P_k + s_v in link k's own frame (P_k the point there) into ev.shift[k], and, rotated
// into the last link's frame, J_k into ev.jacobian[k] and the axis z_k into ev.axis[k]. The points
// and rotations come back from the last link, so a column in the last frame depends on joints
// k + 1 .. n only, where a base-frame column carries every joint's rotation; triple products of
// columns are frame-invariant, and each frame's enclosures lose other cancellations
// (payload_base_jacobian).
template <class T>
void payload_jacobian(const Problem& pb, Evaluation<T>& ev) {
  using namespace payload_detail;
  const ChainData& chain = *pb.unit;
  Mat3<T> Q = identity<T>();  // last link's frame -> link k's
  Vec3<T> P = constant<T>(chain.payload_offset);
  for (int k = pb.n - 1; k >= 0; --k) {
    const ChainLink& l = chain.links[k];
    const Vec3<T> s_w = constant<T>(l.s_w), s_v = constant<T>(l.s_v);
    const Vec3<T> arm = cross(s_w, P);
    for (int r = 0; r < 3; ++r) ev.shift[k][r] = arm[r] + s_v[r];
    ev.jacobian[k] = times_transposed(Q, ev.shift[k]);
    ev.axis[k] = times_transposed(Q, s_w);
    if (k == 0) break;
    const Mat3<T>& R = ev.truth.R[k];
    const Vec3<T> moved = times(R, P);
    for (int r = 0; r < 3; ++r) P[r] = ev.truth.p[k][r] + moved[r];
    Q = product(R, Q);
  }
}

// The same columns and axes in the base frame (into ev.base_jacobian, ev.base_axis), the rotations
// and origins going out from the base: Gamma's enclosures in the two frames lose different
// cancellations, and the entrywise tighter is kept (on the P560, UR5 and Panda at an eighth of
// each range: 4.8 to 5.7x smaller remainders than the last link's frame alone, 8x than the base's).
template <class T>
void payload_base_jacobian(const Problem& pb, Evaluation<T>& ev) {
  using namespace payload_detail;
  const ChainData& chain = *pb.unit;
  Mat3<T> R0 = identity<T>();  // link k's frame -> the base's
  Vec3<T> o{T(0.0), T(0.0), T(0.0)};
  std::vector<Vec3<T>>& origin = ev.base_jacobian;  // the origins first, then the columns in place
  for (int k = 0; k < pb.n; ++k) {
    const Vec3<T> step = times(R0, ev.truth.p[k]);
    for (int r = 0; r < 3; ++r) o[r] = o[r] + step[r];
    R0 = product(R0, ev.truth.R[k]);
    ev.base_axis[k] = times(R0, constant<T>(chain.links[k].s_w));
    ev.shift[k] = times(R0, constant<T>(chain.links[k].s_v));  // the origin's velocity per unit q'_k
    origin[k] = o;
  }
  const Vec3<T> tip = times(R0, constant<T>(chain.payload_offset));
  Vec3<T> P;
  for (int r = 0; r < 3; ++r) P[r] = o[r] + tip[r];
  for (int k = 0; k < pb.n; ++k) {
    Vec3<T> arm;
    for (int r = 0; r < 3; ++r) arm[r] = P[r] - origin[k][r];
    const Vec3<T> J = cross(ev.base_axis[k], arm);
    for (int r = 0; r < 3; ++r) origin[k][r] = J[r] + ev.shift[k][r];
  }
}

// The enclosure with the smaller remainder (a point value: the first).
template <class T>
const T& tighter(const T& a, const T&) {
  return a;
}
inline const Taylor2& tighter(const Taylor2& a, const Taylor2& b) { return b.r < a.r ? b : a; }
inline const Affine& tighter(const Affine& a, const Affine& b) { return b.r < a.r ? b : a; }
inline const Interval& tighter(const Interval& a, const Interval& b) { return width(b) < width(a) ? b : a; }
inline const Taylor3& tighter(const Taylor3& a, const Taylor3& b) { return truncation(b) < truncation(a) ? b : a; }

// The unit payload point's gravity torque -J_k . gravity (after payload_jacobian, at the poses g
// needs), each in link k's frame: the gravity vector goes down the chain once, where Newton-Euler
// takes it down and the forces back up, and an axis along gravity gives 0 exactly.
template <class T>
void payload_gravity(const Problem& pb, Evaluation<T>& ev, T* g) {
  using namespace payload_detail;
  Vec3<T> up = constant<T>(-pb.unit->gravity);  // in link k's frame
  for (int k = 0; k < pb.n; ++k) {
    up = times_transposed(ev.truth.R[k], up);
    g[k] = dot(up, ev.shift[k]);
  }
}

// What masses() computes: E as well (alpha_M's; the majorant and M_u need M alone), and M's
// second-order models through third-order ones where the coordinates allow (M_u's bound, through
// affine forms, gains nothing from them: the same bits at 20 095 P560 boxes).
struct MassRequest {
  // Up to six coordinates: at seven (the Panda's six joints and payload) a box of alpha_M cost
  // twice as much for a bound 1 % tighter at 20 095 boxes (48.00 -> 47.57).
  static constexpr int kThirdOrderSymbols = 6;
  bool error = true;
  bool third_order = true;
};

// M (truth at payload p) and E = M_hat - M; the poses for q are computed here.
template <class T>
void masses(const Problem& pb, const T& p, Evaluation<T>& ev, MassRequest request = {}) {
  const int n = pb.n;
  // M and C do not depend on the first joint: evaluated at q1 = 0, so an interval over it costs
  // nothing (bias_errors puts it back for g).
  const T q1 = ev.q[0];
  ev.q[0] = T(0.0);
  sines(ev.q, ev.s, ev.c);
  bool truth_done = false, error_done = false;
  if constexpr (std::is_same_v<T, Taylor2>) {
    const bool aid = pb.loop == InnerLoop::kAID;
    ThirdOrder& third = *ev.third;
    const ThirdOrderCoordinates& x = third.coordinates;
    third.posed =
        request.third_order && lift_coordinates(ev.q.data(), n, p, MassRequest::kThirdOrderSymbols, third.coordinates);
    if (third.posed) {
      Evaluation<Taylor3>& e3 = *third.ev;
      proven::chain_poses(pb.truth, x.q.data(), x.s.data(), x.c.data(), e3.truth);
      auto mass_matrix = [&](const ChainData& chain, const Taylor3& payload, ChainScratch<Taylor3>& posed, T* out) {
        proven::chain_mass_matrix(chain, payload, posed, e3.M.data());
        for (int k = 0; k < n * n; ++k) out[k] = lowered(e3.M[k], x);
        return true;
      };
      truth_done = mass_matrix(pb.truth, x.payload, e3.truth, ev.M.data());
      if (request.error && pb.unit) {
        error_done = mass_matrix(*pb.unit, Taylor3(1.0), e3.truth, ev.Mhat.data());
      } else if (request.error && aid && pb.difference) {
        error_done = mass_matrix(*pb.difference, Taylor3(0.0), e3.truth, ev.E.data());
      } else if (request.error && aid && pb.model) {
        proven::chain_poses(*pb.model, x.q.data(), x.s.data(), x.c.data(), e3.model);
        error_done = mass_matrix(*pb.model, Taylor3(0.0), e3.model, ev.Mhat.data());
      }
    }
  }
  ev.q[0] = q1;
  poses(pb, ev);
  if (!truth_done) proven::chain_mass_matrix(pb.truth, p, ev.truth, ev.M.data());
  if (!request.error) return;
  if (pb.unit) {
    if (!error_done) proven::chain_mass_matrix(*pb.unit, T(1.0), ev.truth, ev.Mhat.data());  // M of the unit payload
    const T dp = pb.payload->nominal - p;
    for (int k = 0; k < n * n; ++k) ev.E[k] = dp * ev.Mhat[k];
    return;
  }
  switch (pb.loop) {
    case InnerLoop::kPFL:
      for (int k = 0; k < n * n; ++k) ev.E[k] = T(0.0);
      break;
    case InnerLoop::kAID:
      if (pb.difference) {  // the truth's poses are the model's
        if (!error_done) proven::chain_mass_matrix(*pb.difference, T(0.0), ev.truth, ev.E.data());
        break;
      }
      if (!error_done) proven::chain_mass_matrix(*pb.model, T(0.0), ev.model, ev.Mhat.data());
      for (int k = 0; k < n * n; ++k) ev.E[k] = ev.Mhat[k] - ev.M[k];
      break;
    case InnerLoop::kSID:
    case InnerLoop::kDS:
    case InnerLoop::kGC:
    case InnerLoop::kNID:
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const double target = i != j                                                      ? 0.0
                                : (pb.loop == InnerLoop::kSID || pb.loop == InnerLoop::kDS) ? pb.diagonal(i)
                                                                                            : 1.0;
          ev.E[i * n + j] = target - ev.M[i * n + j];
        }
      break;
  }
}

// masses() posed the links at q1 = 0; g needs the first joint's value unless it is not searched.
template <class T>
void gravity_poses(const Problem& pb, Evaluation<T>& ev) {
  if (pb.state_joints.empty() || pb.state_joints.front() != 0) return;  // g is free of q1 too
  proven::sin_cos(ev.q[0], &ev.s[0], &ev.c[0]);
  poses(pb, ev);
}

// The payload point's Coriolis error as Gamma's entries, for an all-revolute chain after masses()
// (poses set), straight from its kinematics instead of n (n + 1) / 2 Newton-Euler passes: with J_k
// the point's Jacobian and z_k joint k's axis (payload_jacobian) and H_jk = d^2 P / dq_j dq_k =
// z_min(j,k) x J_max(j,k), the unit mass's bias is c_unit(q, q') = J^T sum_jk H_jk q'_j q'_k.
// gamma(i, j, k) receives (p_hat - p) J_i . H_jk for j <= k, the tighter of its enclosures in the
// last link's frame and the base's: 0 exactly for i = k (a triple product with a repeated vector),
// which the enclosures would not find.
template <class T, class Out>
void payload_coriolis_tensor(const Problem& pb, const T& p, Evaluation<T>& ev, Out&& gamma) {
  const int n = pb.n;
  if constexpr (std::is_same_v<T, Taylor2>) {
    if (ev.third->posed) {  // in third order, lowered
      const ThirdOrderCoordinates& x = ev.third->coordinates;
      payload_coriolis_tensor(pb, x.payload, *ev.third->ev,
                              [&](int i, int j, int k, const Taylor3& v) { gamma(i, j, k, lowered(v, x)); });
      return;
    }
  }
  payload_base_jacobian(pb, ev);  // its ev.shift is overwritten next
  payload_jacobian(pb, ev);
  const T dp = pb.payload->nominal - p;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j <= k; ++j) {
      const Vec3<T> H = payload_detail::cross(ev.axis[j], ev.jacobian[k]);
      const Vec3<T> base_H = payload_detail::cross(ev.base_axis[j], ev.base_jacobian[k]);
      for (int i = 0; i < n; ++i) {
        if (i == k) {
          gamma(i, j, k, T(0.0));
          continue;
        }
        const T tool = payload_detail::dot(ev.jacobian[i], H), base = payload_detail::dot(ev.base_jacobian[i], base_H);
        gamma(i, j, k, dp * tighter(tool, base));
      }
    }
}

// The Coriolis part of n_tilde after masses() (poses set): ev.cor = (c_hat - c)(q, ev.qdot); for
// q' = rho d with ev.qdot = d it is rho^2 ev.cor (quadratic in q').
template <class T>
void coriolis_errors(const Problem& pb, const T& p, Evaluation<T>& ev) {
  const int n = pb.n;
  if (pb.unit && pb.payload_tensor) {  // Gamma's entries contracted with q' (their enclosures are tighter)
    for (int i = 0; i < n; ++i) ev.cor[i] = T(0.0);
    payload_coriolis_tensor(pb, p, ev, [&](int i, int j, int k, const T& v) {
      if (i != k) ev.cor[i] += j == k ? v * proven::square(ev.qdot[j]) : (2.0 * v) * (ev.qdot[j] * ev.qdot[k]);
    });
    return;
  }
  if (pb.unit) {  // scales with the payload error: (p_hat - p) c_unit
    proven::chain_bias_torque(*pb.unit, T(1.0), ev.qdot.data(), false, ev.truth, ev.cor.data());
    const T dp = pb.payload->nominal - p;
    for (int i = 0; i < n; ++i) ev.cor[i] = dp * ev.cor[i];
    return;
  }
  if (pb.loop == InnerLoop::kPFL) {
    for (int i = 0; i < n; ++i) ev.cor[i] = T(0.0);
    return;
  }
  if (pb.difference) {
    proven::chain_bias_torque(*pb.difference, T(0.0), ev.qdot.data(), false, ev.truth, ev.cor.data());
    return;
  }
  proven::chain_bias_torque(pb.truth, p, ev.qdot.data(), false, ev.truth, ev.cor.data());
  if (pb.model) proven::chain_bias_torque(*pb.model, T(0.0), ev.qdot.data(), false, ev.model, ev.corhat.data());
  for (int i = 0; i < n; ++i) ev.cor[i] = pb.loop == InnerLoop::kAID ? ev.corhat[i] - ev.cor[i] : -ev.cor[i];
}

// The gravity part of n_tilde after masses(): ev.g = g_hat - g (the poses move to q1 when g
// depends on it).
template <class T>
void gravity_errors(const Problem& pb, const T& p, Evaluation<T>& ev) {
  const int n = pb.n;
  const T* zero = ev.zero.data();
  if (pb.unit) {  // (p_hat - p) g_unit
    if constexpr (std::is_same_v<T, Taylor2>) {
      const bool free_of_q1 = pb.state_joints.empty() || pb.state_joints.front() != 0;  // the lifted poses hold
      if (pb.payload_tensor && ev.third->posed && free_of_q1) {
        const ThirdOrderCoordinates& x = ev.third->coordinates;
        Evaluation<Taylor3>& e3 = *ev.third->ev;
        payload_jacobian(pb, e3);
        payload_gravity(pb, e3, e3.g.data());
        const Taylor3 dp = pb.payload->nominal - x.payload;
        for (int i = 0; i < n; ++i) ev.g[i] = lowered(dp * e3.g[i], x);
        return;
      }
    }
    gravity_poses(pb, ev);
    if (pb.payload_tensor) {
      payload_jacobian(pb, ev);
      payload_gravity(pb, ev, ev.g.data());
    } else {
      proven::chain_bias_torque(*pb.unit, T(1.0), zero, true, ev.truth, ev.g.data());
    }
    const T dp = pb.payload->nominal - p;
    for (int i = 0; i < n; ++i) ev.g[i] = dp * ev.g[i];
    return;
  }
  // SID, GC: g_hat = g; PFL: n_hat = n.
  if (pb.loop == InnerLoop::kPFL || pb.loop == InnerLoop::kSID || pb.loop == InnerLoop::kGC) {
    for (int i = 0; i < n; ++i) ev.g[i] = T(0.0);
    return;
  }
  gravity_poses(pb, ev);
  if (pb.difference) {
    proven::chain_bias_torque(*pb.difference, T(0.0), zero, true, ev.truth, ev.g.data());
    return;
  }
  proven::chain_bias_torque(pb.truth, p, zero, true, ev.truth, ev.g.data());
  if (pb.model) proven::chain_bias_torque(*pb.model, T(0.0), zero, true, ev.model, ev.ghat.data());
  for (int i = 0; i < n; ++i)
    ev.g[i] = pb.loop == InnerLoop::kAID ? ev.ghat[i] - ev.g[i] : -ev.g[i];  // DS, NID: n_hat = 0
}

// The rigid-body parts of n_tilde after masses() (poses set): ev.g = g_hat - g and
// ev.cor = (c_hat - c)(q, ev.qdot).
template <class T>
void bias_errors(const Problem& pb, const T& p, Evaluation<T>& ev) {
  coriolis_errors(pb, p, ev);
  gravity_errors(pb, p, ev);
}

inline IntervalMatrix as_matrix(const std::vector<Interval>& a, int rows, int cols) {
  IntervalMatrix m(rows, cols);
  for (int k = 0; k < rows * cols; ++k) m.a[k] = a[k];
  return m;
}

inline Eigen::Map<const Matrix> as_matrix(const std::vector<double>& a, int n) { return {a.data(), n, n}; }

// A box's coordinates: the searched joints, then (state bounds) the n - 1 free coordinates of the
// direction cube's face `tag` and the speed, then the payload.
struct Layout {
  std::vector<int> joints;
  bool state = false;
  bool speed = true;  // with state: the speed is a coordinate (else the caller treats every speed)
  bool payload = false;
  int n = 0;
  int dims() const {
    return static_cast<int>(joints.size()) + (state ? n - 1 + (speed ? 1 : 0) : 0) + (payload ? 1 : 0);
  }
};

// The majorant's state layout: the joints g, c and M depend on, a direction face, every speed at
// once, the payload.
inline Layout majorant_layout(const Problem& pb) {
  Layout layout;
  layout.joints = pb.state_joints;
  layout.state = true;
  layout.speed = false;
  layout.payload = pb.payload.has_value();
  layout.n = pb.n;
  return layout;
}

template <class T>
T mid_or_interval(double lo, double hi);
template <>
inline double mid_or_interval<double>(double lo, double hi) {
  return 0.5 * (lo + hi);
}
template <>
inline Interval mid_or_interval<Interval>(double lo, double hi) {
  return Interval(lo, hi);
}

// Decodes a box (T = Interval) or its centre (T = double) into q, q' (= rho d) and the payload.
template <class T>
T decode(const Problem& pb, const Layout& layout, const Box& box, Evaluation<T>& ev, T* rho, T* direction) {
  for (int i = 0; i < pb.n; ++i) ev.q[i] = T(0.0);
  std::size_t k = 0;
  for (int j : layout.joints) {
    ev.q[j] = mid_or_interval<T>(box.lo[k], box.hi[k]);
    ++k;
  }
  if (layout.state) {
    const int axis = box.tag / 2;
    const double sign = box.tag % 2 ? -1.0 : 1.0;
    T norm2 = T(1.0);
    for (int i = 0; i < pb.n; ++i) {
      if (i == axis) {
        direction[i] = T(sign);
        continue;
      }
      direction[i] = mid_or_interval<T>(box.lo[k], box.hi[k]);
      ++k;
      norm2 = norm2 + proven::square(direction[i]);
    }
    using std::sqrt;
    const T norm = [&] {
      if constexpr (std::is_same_v<T, Interval>)
        return boost::numeric::sqrt(norm2);
      else
        return sqrt(norm2);
    }();
    for (int i = 0; i < pb.n; ++i) direction[i] = direction[i] / norm;
    if (layout.speed) {
      *rho = mid_or_interval<T>(box.lo[k], box.hi[k]);
      ++k;
      for (int i = 0; i < pb.n; ++i) ev.qdot[i] = *rho * direction[i];
    } else {
      for (int i = 0; i < pb.n; ++i) ev.qdot[i] = direction[i];
    }
  }
  if (layout.payload) return mid_or_interval<T>(box.lo[k], box.hi[k]);
  return T(0.0);
}

// The smooth part of n_tilde at q' = rho d: g_tilde + rho F_err d + rho^2 c_tilde(q, d) (the Coulomb
// part, discontinuous in d, is the caller's).
template <class T, class Speed>
void smooth_n_tilde(const Problem& pb, const T& p, Evaluation<T>& ev, const T* direction, const Speed& rho) {
  const T q1 = ev.q[0];
  ev.q[0] = T(0.0);
  sines(ev.q, ev.s, ev.c);
  ev.q[0] = q1;
  poses(pb, ev);
  for (int i = 0; i < pb.n; ++i) ev.qdot[i] = direction[i];
  bias_errors(pb, p, ev);
  for (int i = 0; i < pb.n; ++i)
    ev.n_tilde[i] = ev.g[i] + (rho * pb.viscous_error[i]) * direction[i] + (rho * rho) * ev.cor[i];
}

// A state box as variables of D (Affine, Taylor2: noise symbols), one per
// coordinate; with `only` >= 0 just that coordinate is one (slot 0), the others plain intervals.
template <class D>
D decode_variables(const Problem& pb, const Layout& layout, const Box& box, Evaluation<D>& ev, D* direction,
                   D* rho = nullptr, int only = -1) {
  const int slots = static_cast<int>(box.lo.size());
  auto coordinate = [&](int k) {
    const Interval x(box.lo[k], box.hi[k]);
    if (only < 0) return D::variable(x, k, slots);
    return k == only ? D::variable(x, 0, 1) : D(x);
  };
  for (int i = 0; i < pb.n; ++i) ev.q[i] = D(0.0);
  int k = 0;
  for (int j : layout.joints) ev.q[j] = coordinate(k++);
  if (layout.state) {
    const int axis = box.tag / 2;
    D norm2(1.0);
    for (int i = 0; i < pb.n; ++i) {
      if (i == axis) {
        direction[i] = D(box.tag % 2 ? -1.0 : 1.0);
        continue;
      }
      direction[i] = coordinate(k++);
      norm2 = norm2 + proven::square(direction[i]);
    }
    const D norm = proven::sqrt(norm2);
    for (int i = 0; i < pb.n; ++i) direction[i] = direction[i] / norm;
    if (layout.speed) {
      if (rho) *rho = coordinate(k);
      ++k;
    }
  }
  if (layout.payload) return coordinate(k);
  return D(0.0);
}

inline std::vector<Box> initial_boxes(const Problem& pb, const Layout& layout, std::vector<double>* scale,
                                      double v_max) {
  Box b;
  for (int j : layout.joints) {
    b.lo.push_back(pb.lower[j]);
    b.hi.push_back(pb.upper[j]);
  }
  if (layout.state) {
    for (int i = 0; i + 1 < pb.n; ++i) {
      b.lo.push_back(-1.0);
      b.hi.push_back(1.0);
    }
    if (layout.speed) {
      b.lo.push_back(0.0);
      b.hi.push_back(v_max);
    }
  }
  if (layout.payload) {
    b.lo.push_back(pb.payload->min);
    b.hi.push_back(pb.payload->max);
  }
  scale->clear();
  for (std::size_t d = 0; d < b.lo.size(); ++d) scale->push_back(std::max(b.hi[d] - b.lo[d], 1e-300));
  std::vector<Box> boxes;
  const int faces = layout.state ? 2 * pb.n : 1;
  for (int f = 0; f < faces; ++f) {
    b.tag = f;
    boxes.push_back(b);
  }
  return boxes;
}

// The state at the box's centre (at `speed` when the layout has no speed coordinate).
inline BoundWitness centre_witness(const Problem& pb, const Layout& layout, const Box& box, double value,
                                   double speed = 1.0) {
  Evaluation<double> ev(pb.n);
  std::vector<double> direction(pb.n);
  double rho = 0.0;
  BoundWitness w;
  w.value = value;
  w.payload = decode(pb, layout, box, ev, &rho, direction.data());
  w.q = Eigen::Map<const Vector>(ev.q.data(), pb.n);
  w.qdot = layout.state ? Vector(Eigen::Map<const Vector>(ev.qdot.data(), pb.n)) : Vector(Vector::Zero(pb.n));
  if (layout.state && !layout.speed) w.qdot *= speed;
  return w;
}

// The line the majorant is held to: a box passes when its bound is at most (1 + tol)(l0 + l1 rho).
struct SpeedLine {
  double l0 = 0.0, l1 = 0.0, tol = 0.0, v_max = 0.0;
  double at(double rho) const { return (1.0 + tol) * (l0 + l1 * rho); }
};

// Friction error f_hat - f at q' (point value).
inline double friction_error(const Problem& pb, int i, double qdot) {
  double f = pb.viscous_error[i] * qdot;
  if (qdot > 0.0) f += pb.coulomb_positive_error[i];
  if (qdot < 0.0) f += pb.coulomb_negative_error[i];
  return f;
}

// The Coulomb error over a box: every value the sign of d_i allows at a speed > 0, and 0 when the
// box reaches rho = 0.
inline Interval coulomb_error(const Problem& pb, int i, const Interval& d, bool reaches_zero) {
  double lo = kInf, hi = -kInf;
  auto take = [&](double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  };
  if (d.upper() > 0.0) take(pb.coulomb_positive_error[i]);
  if (d.lower() < 0.0) take(pb.coulomb_negative_error[i]);
  if (reaches_zero || (d.lower() <= 0.0 && d.upper() >= 0.0)) take(0.0);
  return Interval(lo, hi);
}

}  // namespace dyra::proven::box
