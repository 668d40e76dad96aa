#pragma once
// The unit payload point's kinematics on a box, for an all-revolute chain: its Jacobian in the
// frames that keep the enclosures' cancellations, its gravity torque and its Coriolis tensor Gamma,
// for every scalar (Taylor2 through its third-order twin where masses() lifted the box). Internal
// to the robot module.

#include <Eigen/Core>
#include <type_traits>
#include <vector>

#include "robot/bounds/box_problem.hpp"
#include "robot/bounds/taylor3_model.hpp"
#include "robot/bounds/taylor_model.hpp"
#include "robot/bounds/third_order_mass.hpp"

namespace dyra::proven::box {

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

// The payload point's Coriolis error as Gamma's entries, for an all-revolute chain after masses()
// (poses set), straight from its kinematics instead of n (n + 1) / 2 Newton-Euler passes: with J_k
// the point's Jacobian and z_k joint k's axis (payload_jacobian) and H_jk = d^2 P / dq_j dq_k =
// z_min(j,k) x J_max(j,k), the unit mass's bias is c_unit(q, q') = J^T sum_jk H_jk q'_j q'_k.
// gamma(i, j, k) receives J_i . H_jk for j <= k (a unit mass's), the tighter of its enclosures in the
// last link's frame and the base's: 0 exactly for i = k (a triple product with a repeated vector),
// which the enclosures would not find.
template <class T, class Out>
void payload_unit_coriolis_tensor(const Problem& pb, Evaluation<T>& ev, Out&& gamma) {
  const int n = pb.n;
  payload_base_jacobian(pb, ev);  // its ev.shift is overwritten next
  payload_jacobian(pb, ev);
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
        gamma(i, j, k, tighter(tool, base));
      }
    }
}

// The same times p_hat - p: the payload's Coriolis error.
template <class T, class Out>
void payload_coriolis_tensor(const Problem& pb, const T& p, Evaluation<T>& ev, Out&& gamma) {
  if constexpr (std::is_same_v<T, Taylor2>) {
    if (ev.third->posed) {  // in third order, lowered
      const ThirdOrderCoordinates& x = ev.third->coordinates;
      payload_coriolis_tensor(pb, x.payload, *ev.third->ev,
                              [&](int i, int j, int k, const Taylor3& v) { gamma(i, j, k, lowered(v, x)); });
      return;
    }
  }
  const T dp = pb.payload->nominal - p;
  payload_unit_coriolis_tensor(pb, ev, [&](int i, int j, int k, const T& v) { gamma(i, j, k, dp * v); });
}

}  // namespace dyra::proven::box
