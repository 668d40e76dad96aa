#pragma once
// The robot's quantities on a box of the proven bounds' search space, for every scalar the searches
// use (double at a box's centre, Interval, Affine and Taylor2 over it), on the problem of
// box_problem.hpp: M and M_hat - M, g_hat - g and c_hat - c (the payload's through
// payload_kinematics.hpp), the smooth part of n_tilde, and the decoding of a box into joints, speed
// direction, speed and payload. Internal to the robot module (src/robot/bounds/proven_bounds.cpp).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>
#include <vector>

#include "robot/bounds/affine_arithmetic.hpp"
#include "robot/bounds/box_problem.hpp"
#include "robot/bounds/branch_and_bound.hpp"
#include "robot/bounds/chain_dynamics.hpp"
#include "robot/bounds/interval.hpp"
#include "robot/bounds/interval_matrix.hpp"
#include "robot/bounds/payload_kinematics.hpp"
#include "robot/bounds/taylor_model.hpp"
#include "robot/bounds/third_order_mass.hpp"

namespace dyra::proven::box {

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
    third.model_posed = false;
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
        third.model_posed = true;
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

// The third-order twin posed at q with its first joint (masses() lifted q1 = 0), where g depends
// on it: false (the twin unposed) where q cannot be lifted.
inline bool twin_posed_for_gravity(const Problem& pb, const Taylor2& p, Evaluation<Taylor2>& ev) {
  ThirdOrder& third = *ev.third;
  if (!third.posed) return false;
  if (pb.state_joints.empty() || pb.state_joints.front() != 0) return true;  // g is free of q1: the poses hold
  ThirdOrderCoordinates& x = third.coordinates;
  third.posed = lift_coordinates(ev.q.data(), pb.n, p, MassRequest::kThirdOrderSymbols, x);
  if (!third.posed) return false;
  proven::chain_poses(pb.truth, x.q.data(), x.s.data(), x.c.data(), third.ev->truth);
  third.model_posed = false;
  return true;
}

// The estimate model's chain posed in the twin (at the truth's coordinates) where it is needed.
inline void pose_twin_model(const Problem& pb, ThirdOrder& third) {
  if (!pb.model || pb.difference || third.model_posed) return;
  const ThirdOrderCoordinates& x = third.coordinates;
  proven::chain_poses(*pb.model, x.q.data(), x.s.data(), x.c.data(), third.ev->model);
  third.model_posed = true;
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
  if constexpr (std::is_same_v<T, Taylor2>) {
    ThirdOrder& third = *ev.third;
    bool lifted = third.posed;
    for (int i = 0; i < n && lifted; ++i)
      lifted = lift_model(ev.qdot[i], MassRequest::kThirdOrderSymbols, third.coordinates, &third.qdot[i]);
    if (lifted) {  // the twin's poses (q1 = 0 holds: c is free of it)
      const ThirdOrderCoordinates& x = third.coordinates;
      Evaluation<Taylor3>& e3 = *third.ev;
      if (pb.difference) {
        proven::chain_bias_torque(*pb.difference, Taylor3(0.0), third.qdot.data(), false, e3.truth, e3.cor.data());
      } else {
        proven::chain_bias_torque(pb.truth, x.payload, third.qdot.data(), false, e3.truth, e3.cor.data());
        pose_twin_model(pb, third);
        if (pb.model)
          proven::chain_bias_torque(*pb.model, Taylor3(0.0), third.qdot.data(), false, e3.model, e3.corhat.data());
        for (int i = 0; i < n; ++i) e3.cor[i] = pb.loop == InnerLoop::kAID ? e3.corhat[i] - e3.cor[i] : -e3.cor[i];
      }
      for (int i = 0; i < n; ++i) ev.cor[i] = lowered(e3.cor[i], x);
      return;
    }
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
// depends on it). Taylor2's through its third-order twin where it can be posed: the recursion's
// products of sines and cosines keep their cubic terms.
template <class T>
void gravity_errors(const Problem& pb, const T& p, Evaluation<T>& ev) {
  const int n = pb.n;
  const T* zero = ev.zero.data();
  if (pb.unit) {  // (p_hat - p) g_unit
    if constexpr (std::is_same_v<T, Taylor2>) {
      if (pb.payload_tensor && twin_posed_for_gravity(pb, p, ev)) {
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
  if constexpr (std::is_same_v<T, Taylor2>) {
    if (twin_posed_for_gravity(pb, p, ev)) {
      const ThirdOrderCoordinates& x = ev.third->coordinates;
      Evaluation<Taylor3>& e3 = *ev.third->ev;
      const Taylor3* zero3 = e3.zero.data();
      if (pb.difference) {
        proven::chain_bias_torque(*pb.difference, Taylor3(0.0), zero3, true, e3.truth, e3.g.data());
      } else {
        proven::chain_bias_torque(pb.truth, x.payload, zero3, true, e3.truth, e3.g.data());
        pose_twin_model(pb, *ev.third);
        if (pb.model) proven::chain_bias_torque(*pb.model, Taylor3(0.0), zero3, true, e3.model, e3.ghat.data());
        for (int i = 0; i < n; ++i) e3.g[i] = pb.loop == InnerLoop::kAID ? e3.ghat[i] - e3.g[i] : -e3.g[i];
      }
      for (int i = 0; i < n; ++i) ev.g[i] = lowered(e3.g[i], x);
      return;
    }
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
