#include "robot/bounds/chain_dynamics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "robot/bounds/affine_arithmetic.hpp"
#include "robot/bounds/interval.hpp"
#include "robot/bounds/taylor3_model.hpp"
#include "robot/bounds/taylor_model.hpp"

namespace dyra::proven {

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d k;
  k << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return k;
}

// |x|^2 I - x x^T: the inertia of a unit point mass at x about the origin.
Eigen::Matrix3d point_inertia(const Eigen::Vector3d& x) {
  return x.squaredNorm() * Eigen::Matrix3d::Identity() - x * x.transpose();
}

template <class T>
Vec3<T> constant(const Eigen::Vector3d& x) {
  return {T(x(0)), T(x(1)), T(x(2))};
}

template <class T>
T dot(const Vec3<T>& a, const Vec3<T>& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

template <class T>
T dot(const Eigen::Vector3d& a, const Vec3<T>& b) {
  return a(0) * b[0] + a(1) * b[1] + a(2) * b[2];
}

template <class T>
Vec3<T> cross(const Vec3<T>& a, const Vec3<T>& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

template <class T>
Vec3<T> cross(const Vec3<T>& a, const Eigen::Vector3d& b) {
  return {a[1] * b(2) - a[2] * b(1), a[2] * b(0) - a[0] * b(2), a[0] * b(1) - a[1] * b(0)};
}

template <class T>
Vec3<T> add(const Vec3<T>& a, const Vec3<T>& b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}

template <class T>
Vec3<T> scaled(const Eigen::Vector3d& a, const T& k) {
  return {a(0) * k, a(1) * k, a(2) * k};
}

template <class T>
Vec3<T> scaled(const Vec3<T>& a, const T& k) {
  return {a[0] * k, a[1] * k, a[2] * k};
}

template <class T>
Vec3<T> times(const Mat3<T>& m, const Vec3<T>& x) {
  return {m[0] * x[0] + m[1] * x[1] + m[2] * x[2], m[3] * x[0] + m[4] * x[1] + m[5] * x[2],
          m[6] * x[0] + m[7] * x[1] + m[8] * x[2]};
}

template <class T>
Vec3<T> times_transposed(const Mat3<T>& m, const Vec3<T>& x) {
  return {m[0] * x[0] + m[3] * x[1] + m[6] * x[2], m[1] * x[0] + m[4] * x[1] + m[7] * x[2],
          m[2] * x[0] + m[5] * x[1] + m[8] * x[2]};
}

template <class T>
Vec3<T> times(const Mat3<T>& m, const Eigen::Vector3d& x) {
  return {m[0] * x(0) + m[1] * x(1) + m[2] * x(2), m[3] * x(0) + m[4] * x(1) + m[5] * x(2),
          m[6] * x(0) + m[7] * x(1) + m[8] * x(2)};
}

// The last link's inertia with the payload point mass added: m, h, J.
template <class T>
void link_inertia(const ChainData& chain, int i, const T& payload, T* m, Vec3<T>* h, Mat3<T>* J) {
  const ChainLink& l = chain.links[i];
  *m = T(l.mass);
  *h = constant<T>(l.h);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) (*J)[3 * r + c] = T(l.J(r, c));
  if (i + 1 != chain.dof()) return;
  const Eigen::Vector3d& o = chain.payload_offset;
  const Eigen::Matrix3d Q = point_inertia(o);
  *m = *m + payload;
  *h = add(*h, scaled(o, payload));
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) (*J)[3 * r + c] = (*J)[3 * r + c] + Q(r, c) * payload;
}

}  // namespace

ChainData chain_data(const RobotDescription& robot, const Eigen::Vector3d& payload_offset) {
  ChainData chain;
  chain.gravity = robot.gravity;
  chain.payload_offset = payload_offset;
  for (const LinkDescription& link : robot.links) {
    ChainLink l;
    const Eigen::Matrix3d BR = link.before_joint.linear(), AR = link.after_joint.linear();
    const Eigen::Vector3d Bp = link.before_joint.translation(), Ap = link.after_joint.translation();
    const Eigen::Vector3d a = link.axis.normalized();
    l.revolute = link.type == JointType::kRevolute;
    l.R0 = BR * AR;
    l.p0 = Bp + BR * Ap;
    if (l.revolute) {
      const Eigen::Matrix3d K = skew(a);
      l.R1 = BR * K * AR;
      l.R2 = BR * K * K * AR;
      l.p1 = BR * K * Ap;
      l.p2 = BR * K * K * Ap;
      l.s_w = AR.transpose() * a;
      l.s_v = l.s_w.cross(AR.transpose() * Ap);
    } else {
      l.R1.setZero();
      l.R2.setZero();
      l.p1 = BR * a;
      l.p2.setZero();
      l.s_w.setZero();
      l.s_v = AR.transpose() * a;
    }
    const LinkInertial& in = link.inertial;
    l.mass = in.mass;
    l.h = in.mass * in.com;
    l.J = in.inertia + in.mass * point_inertia(in.com);
    l.rotor = link.rotor_inertia;
    chain.links.push_back(l);
  }
  return chain;
}

bool same_kinematics(const ChainData& a, const ChainData& b) {
  if (a.dof() != b.dof() || a.gravity != b.gravity) return false;
  for (int i = 0; i < a.dof(); ++i) {
    const ChainLink &x = a.links[i], &y = b.links[i];
    if (x.revolute != y.revolute || x.R0 != y.R0 || x.R1 != y.R1 || x.R2 != y.R2 || x.p0 != y.p0 || x.p1 != y.p1 ||
        x.p2 != y.p2 || x.s_w != y.s_w || x.s_v != y.s_v)
      return false;
  }
  return true;
}

bool last_joint_is_free(const ChainData& chain) {
  if (chain.links.empty()) return false;
  const ChainLink& l = chain.links.back();
  if (!l.revolute || l.s_v != Eigen::Vector3d::Zero()) return false;
  int k = -1;
  for (int i = 0; i < 3; ++i)
    if (std::abs(l.s_w(i)) == 1.0) k = i;
  if (k < 0) return false;
  const int b = (k + 1) % 3, c = (k + 2) % 3;
  if (l.s_w(b) != 0.0 || l.s_w(c) != 0.0) return false;
  const Eigen::Vector3d& p = chain.payload_offset;
  return l.h(b) == 0.0 && l.h(c) == 0.0 && p(b) == 0.0 && p(c) == 0.0 && l.J(b, b) == l.J(c, c) && l.J(k, b) == 0.0 &&
         l.J(b, k) == 0.0 && l.J(k, c) == 0.0 && l.J(c, k) == 0.0 && l.J(b, c) == 0.0 && l.J(c, b) == 0.0;
}

namespace {

// An epsilon >= 0 with the link's spatial inertia about its origin, [J, S(h); S(h)^T, m I],
// >= -epsilon diag(I, 0), proven; -1 when none is found. For m > 0 that is its Schur complement
// K = J - (|h|^2 I - h h^T) / m plus epsilon I having nonnegative principal minors (enclosed);
// for m = 0, h = 0 and J + epsilon I's. epsilon is a trace of rounding (2^-40 of K's size) that
// covers the enclosure's width where K is singular (a rod, a massless link's inertia).
double physical_slack(const ChainLink& l) {
  if (!(l.mass >= 0.0) || (l.mass == 0.0 && l.h != Eigen::Vector3d::Zero())) return -1.0;
  std::array<Interval, 9> K;
  const Interval hh = square(Interval(l.h(0))) + square(Interval(l.h(1))) + square(Interval(l.h(2)));
  double size = 0.0;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      Interval k(l.J(r, c));
      if (l.mass > 0.0) k -= ((r == c ? hh : Interval(0.0)) - Interval(l.h(r)) * l.h(c)) / Interval(l.mass);
      K[3 * r + c] = k;
      size = std::max(size, magnitude(k));
    }
  if (!std::isfinite(size)) return -1.0;
  const double epsilon = next_up(size * 0x1p-40 + 0x1p-1000);
  auto at = [&](int r, int c) {  // the symmetric part's enclosure, shifted
    const Interval v = hull(K[3 * r + c], K[3 * c + r]);
    return r == c ? v + epsilon : v;
  };
  for (int i = 0; i < 3; ++i)
    if (at(i, i).lower() < 0.0) return -1.0;
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j)
      if ((at(i, i) * at(j, j) - square(at(i, j))).lower() < 0.0) return -1.0;
  const Interval det = at(0, 0) * (at(1, 1) * at(2, 2) - square(at(1, 2))) -
                       at(0, 1) * (at(0, 1) * at(2, 2) - at(1, 2) * at(0, 2)) +
                       at(0, 2) * (at(0, 1) * at(1, 2) - at(1, 1) * at(0, 2));
  return det.lower() >= 0.0 ? epsilon : -1.0;
}

}  // namespace

double mass_matrix_floor(const ChainData& chain) {
  // M = diag(rotor) + sum_i J_i^T I_i J_i with I_i >= -epsilon_i diag(I, 0): the angular Jacobian of
  // link i has at most n unit columns, so its part is >= -n epsilon_i I.
  double rotor = std::numeric_limits<double>::infinity(), slack = 0.0;
  const double n = chain.dof();
  for (const ChainLink& l : chain.links) {
    const double epsilon = physical_slack(l);
    if (!(l.rotor >= 0.0) || epsilon < 0.0) return 0.0;
    rotor = std::min(rotor, l.rotor);
    slack = add_up(slack, mul_up(n, epsilon));
  }
  if (chain.links.empty()) return 0.0;
  const double floor = sub_down(rotor, slack);
  return floor > 0.0 ? floor : 0.0;
}

ChainData inertia_difference(const ChainData& a, const ChainData& b) {
  ChainData d = a;
  for (int i = 0; i < d.dof(); ++i) {
    ChainLink& l = d.links[i];
    const ChainLink& m = b.links[i];
    l.mass -= m.mass;
    l.h -= m.h;
    l.J -= m.J;
    l.rotor -= m.rotor;
  }
  return d;
}

template <class T>
void chain_poses(const ChainData& chain, const T* q, const T* sin_q, const T* cos_q, ChainScratch<T>& s) {
  for (int i = 0; i < chain.dof(); ++i) {
    const ChainLink& l = chain.links[i];
    Mat3<T>& R = s.R[i];
    Vec3<T>& p = s.p[i];
    if (l.revolute) {
      const T sn = sin_q[i], omc = T(1.0) - cos_q[i];
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) R[3 * r + c] = l.R0(r, c) + l.R1(r, c) * sn + l.R2(r, c) * omc;
      for (int r = 0; r < 3; ++r) p[r] = l.p0(r) + l.p1(r) * sn + l.p2(r) * omc;
    } else {
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) R[3 * r + c] = T(l.R0(r, c));
      for (int r = 0; r < 3; ++r) p[r] = l.p0(r) + l.p1(r) * q[i];
    }
  }
}

template <class T>
void chain_mass_matrix(const ChainData& chain, const T& payload, ChainScratch<T>& s, T* M) {
  const int n = chain.dof();
  for (int i = 0; i < n; ++i) link_inertia(chain, i, payload, &s.mc[i], &s.hc[i], &s.Jc[i]);
  // Composite inertias, tip to base, each moved into its parent's frame:
  // h' = R h + m p, J' = R J R^T + m Q(p) + 2 (p . R h) I - p (R h)^T - (R h) p^T.
  for (int i = n - 1; i > 0; --i) {
    const Mat3<T>& R = s.R[i];
    const Vec3<T>& p = s.p[i];
    const Vec3<T> hr = times(R, s.hc[i]);
    const T& m = s.mc[i];
    Mat3<T> RJ;  // R J
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        RJ[3 * r + c] = R[3 * r] * s.Jc[i][c] + R[3 * r + 1] * s.Jc[i][3 + c] + R[3 * r + 2] * s.Jc[i][6 + c];
    const T pp = dot(p, p), ph = dot(p, hr);
    Mat3<T>& Jp = s.Jc[i - 1];
    for (int r = 0; r < 3; ++r)
      for (int c = r; c < 3; ++c) {
        T v = RJ[3 * r] * R[3 * c] + RJ[3 * r + 1] * R[3 * c + 1] + RJ[3 * r + 2] * R[3 * c + 2];
        v = v - m * (p[r] * p[c]) - p[r] * hr[c] - hr[r] * p[c];
        if (r == c) v = v + m * pp + 2.0 * ph;
        Jp[3 * r + c] = Jp[3 * r + c] + v;
        if (c != r) Jp[3 * c + r] = Jp[3 * r + c];
      }
    s.hc[i - 1] = add(s.hc[i - 1], add(hr, scaled(p, m)));
    s.mc[i - 1] = s.mc[i - 1] + m;
  }
  for (int i = 0; i < n; ++i) {
    const ChainLink& l = chain.links[i];
    // F = I^c S: the spatial force of unit motion of joint i.
    Vec3<T> Fn = add(times(s.Jc[i], l.s_w), cross(s.hc[i], l.s_v));
    Vec3<T> Ff;
    const Vec3<T> hs = cross(s.hc[i], l.s_w);
    for (int r = 0; r < 3; ++r) Ff[r] = l.s_v(r) * s.mc[i] - hs[r];
    M[i * n + i] = dot(l.s_w, Fn) + dot(l.s_v, Ff) + l.rotor;
    for (int j = i; j > 0; --j) {
      const Vec3<T> RFf = times(s.R[j], Ff);
      Fn = add(times(s.R[j], Fn), cross(s.p[j], RFf));
      Ff = RFf;
      const ChainLink& lj = chain.links[j - 1];
      M[i * n + (j - 1)] = dot(lj.s_w, Fn) + dot(lj.s_v, Ff);
      M[(j - 1) * n + i] = M[i * n + (j - 1)];
    }
  }
}

template <class T>
void chain_bias_torque(const ChainData& chain, const T& payload, const T* qdot, bool with_gravity, ChainScratch<T>& s,
                       T* tau) {
  const int n = chain.dof();
  Vec3<T> w0{T(0.0), T(0.0), T(0.0)}, v0 = w0, aw0 = w0, av0 = w0;
  if (with_gravity) av0 = constant<T>(-chain.gravity);
  for (int i = 0; i < n; ++i) {
    const ChainLink& l = chain.links[i];
    const Mat3<T>& R = s.R[i];
    const Vec3<T>& p = s.p[i];
    const Vec3<T>& wp = i ? s.w[i - 1] : w0;
    const Vec3<T>& vp = i ? s.v[i - 1] : v0;
    const Vec3<T>& awp = i ? s.aw[i - 1] : aw0;
    const Vec3<T>& avp = i ? s.av[i - 1] : av0;
    const Vec3<T> sw = scaled(l.s_w, qdot[i]), sv = scaled(l.s_v, qdot[i]);
    s.w[i] = add(times_transposed(R, wp), sw);
    s.v[i] = add(times_transposed(R, add(vp, cross(wp, p))), sv);
    s.aw[i] = add(times_transposed(R, awp), cross(s.w[i], sw));
    s.av[i] = add(add(times_transposed(R, add(avp, cross(awp, p))), cross(s.w[i], sv)), cross(s.v[i], sw));
    T m;
    Vec3<T> h;
    Mat3<T> J;
    link_inertia(chain, i, payload, &m, &h, &J);
    const Vec3<T>& w = s.w[i];
    const Vec3<T>& v = s.v[i];
    const Vec3<T> L = add(times(J, w), cross(h, v));
    Vec3<T> P;
    const Vec3<T> hw = cross(h, w);
    for (int r = 0; r < 3; ++r) P[r] = m * v[r] - hw[r];
    const Vec3<T> na = add(times(J, s.aw[i]), cross(h, s.av[i]));
    Vec3<T> fa;
    const Vec3<T> haw = cross(h, s.aw[i]);
    for (int r = 0; r < 3; ++r) fa[r] = m * s.av[i][r] - haw[r];
    s.fn[i] = add(add(na, cross(w, L)), cross(v, P));
    s.ff[i] = add(fa, cross(w, P));
  }
  for (int i = n - 1; i >= 0; --i) {
    const ChainLink& l = chain.links[i];
    tau[i] = dot(l.s_w, s.fn[i]) + dot(l.s_v, s.ff[i]);
    if (i == 0) break;
    const Vec3<T> Rf = times(s.R[i], s.ff[i]);
    s.ff[i - 1] = add(s.ff[i - 1], Rf);
    s.fn[i - 1] = add(s.fn[i - 1], add(times(s.R[i], s.fn[i]), cross(s.p[i], Rf)));
  }
}

#define DYRA_CHAIN_INSTANTIATE(T)                                                                 \
  template void chain_poses<T>(const ChainData&, const T*, const T*, const T*, ChainScratch<T>&); \
  template void chain_mass_matrix<T>(const ChainData&, const T&, ChainScratch<T>&, T*);           \
  template void chain_bias_torque<T>(const ChainData&, const T&, const T*, bool, ChainScratch<T>&, T*);
DYRA_CHAIN_INSTANTIATE(double)
DYRA_CHAIN_INSTANTIATE(Interval)
DYRA_CHAIN_INSTANTIATE(Affine)
DYRA_CHAIN_INSTANTIATE(Taylor2)
#undef DYRA_CHAIN_INSTANTIATE
template void chain_poses<Taylor3>(const ChainData&, const Taylor3*, const Taylor3*, const Taylor3*,
                                   ChainScratch<Taylor3>&);
template void chain_mass_matrix<Taylor3>(const ChainData&, const Taylor3&, ChainScratch<Taylor3>&, Taylor3*);
template void chain_bias_torque<Taylor3>(const ChainData&, const Taylor3&, const Taylor3*, bool, ChainScratch<Taylor3>&,
                                         Taylor3*);

}  // namespace dyra::proven
