#include "dyra/proven_bounds.hpp"

#include <fmt/format.h>
#include <tbb/global_control.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>

#include "bounds/affine_majorant.hpp"
#include "bounds/branch_and_bound.hpp"
#include "bounds/chain_dynamics.hpp"
#include "bounds/dual.hpp"
#include "bounds/interval.hpp"
#include "bounds/interval_matrix.hpp"

namespace dyra {

bool ProvenBoundsOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (!(gap_tolerance > 0.0 && gap_tolerance < 1.0))
    return fail(fmt::format("gap tolerance {}: expected a relative gap in (0, 1), e.g. 0.01", gap_tolerance));
  if (max_boxes < 1) return fail(fmt::format("box budget {}: expected >= 1", max_boxes));
  if (!(max_seconds > 0.0)) return fail(fmt::format("time budget {} s: expected > 0", max_seconds));
  if (threads < 0 || threads > 4096) return fail(fmt::format("threads = {}: expected 0 (all cores) to 4096", threads));
  return true;
}

std::string proven_bounds_unsupported(const RobotDescription& truth, const BoundsOptions& options) {
  const int n = truth.dof();
  if (options.trajectory) return "the proven bounds cover the whole workspace; a --trajectory search has none";
  if (options.structure != Structure::kRevolute)
    return "the proven majorant is in ||q'|| (revolute structure); 'general' puts q in ||x||";
  if (!options.psi_velocities.empty() && static_cast<int>(options.psi_velocities.size()) != n)
    return "the proven majorant is in ||q'|| over every joint; psi_velocities selects some";
  for (const LinkDescription& link : truth.links)
    if (!(link.upper - link.lower < 1e6))
      return fmt::format("joint '{}' has no finite range; the proven bounds need joint limits", link.joint);
  return {};
}

namespace {

using proven::Box;
using proven::ChainData;
using proven::ChainScratch;
using proven::Dual;
using proven::Interval;
using proven::IntervalMatrix;
using proven::SearchBudget;
using proven::SearchStats;
constexpr double kInf = std::numeric_limits<double>::infinity();

RobotDescription without_inertia(const RobotDescription& robot) {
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
  std::optional<PayloadRange> payload;
  Vector diagonal;
  std::vector<int> rows;
  std::vector<double> lower, upper;  // joint limits
  std::vector<int> mass_joints, state_joints;
  // Friction errors f_hat - f per joint: viscous, and Coulomb for q' > 0 and q' < 0.
  std::vector<double> viscous_error, coulomb_positive_error, coulomb_negative_error;
  const RobotDescription* truth_description = nullptr;
};

Problem make_problem(const RobotDescription& truth, const Estimate& estimate, const BoundsOptions& options,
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
  if (estimate.model) pb.model = proven::chain_data(*estimate.model);
  pb.rows = bounds_detail::all_or(options.psi_joints, pb.n);
  for (const LinkDescription& link : truth.links) {
    pb.lower.push_back(link.lower);
    pb.upper.push_back(link.upper);
  }
  // M and C do not depend on the first joint; g does not either when its axis is along gravity
  // (or it is prismatic). The estimate model's first joint must say the same.
  auto first_joint_free_of_gravity = [](const RobotDescription& r) {
    const LinkDescription& l = r.links.front();
    if (l.type == JointType::kPrismatic) return true;
    return (l.before_joint.linear() * l.axis).cross(r.gravity).squaredNorm() == 0.0;
  };
  const bool gravity_free =
      first_joint_free_of_gravity(truth) && (!estimate.model || first_joint_free_of_gravity(*estimate.model));
  for (int j = 0; j < pb.n; ++j) {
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
struct Evaluation {
  ChainScratch<T> truth, model;
  std::vector<T> q, s, c, qdot, zero, M, Mhat, E, g, ghat, cor, corhat, n_tilde, slope;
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
        slope(n) {}
};

template <class T>
void sines(const std::vector<T>& q, std::vector<T>& s, std::vector<T>& c) {
  for (std::size_t i = 0; i < q.size(); ++i) proven::sin_cos(q[i], &s[i], &c[i]);
}

// The link poses of the truth (and of the estimate model) at ev.s, ev.c.
template <class T>
void poses(const Problem& pb, Evaluation<T>& ev) {
  proven::chain_poses(pb.truth, ev.q.data(), ev.s.data(), ev.c.data(), ev.truth);
  if (pb.model) proven::chain_poses(*pb.model, ev.q.data(), ev.s.data(), ev.c.data(), ev.model);
}

// M (truth at payload p) and E = M_hat - M; the poses for q are computed here.
template <class T>
void masses(const Problem& pb, const T& p, Evaluation<T>& ev) {
  const int n = pb.n;
  // M and C do not depend on the first joint: evaluated at q1 = 0, so an interval over it costs
  // nothing (bias_errors puts it back for g).
  const T q1 = ev.q[0];
  ev.q[0] = T(0.0);
  sines(ev.q, ev.s, ev.c);
  ev.q[0] = q1;
  poses(pb, ev);
  proven::chain_mass_matrix(pb.truth, p, ev.truth, ev.M.data());
  if (pb.unit) {
    proven::chain_mass_matrix(*pb.unit, T(1.0), ev.truth, ev.Mhat.data());  // M of the unit payload
    const T dp = pb.payload->nominal - p;
    for (int k = 0; k < n * n; ++k) ev.E[k] = dp * ev.Mhat[k];
    return;
  }
  switch (pb.loop) {
    case InnerLoop::kPFL:
      for (int k = 0; k < n * n; ++k) ev.E[k] = T(0.0);
      break;
    case InnerLoop::kAID:
      proven::chain_mass_matrix(*pb.model, T(0.0), ev.model, ev.Mhat.data());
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

// The rigid-body parts of n_tilde after masses() (poses set): ev.g = g_hat - g and
// ev.cor = (c_hat - c)(q, ev.qdot); for q' = rho d with ev.qdot = d the Coriolis part of n_tilde is
// rho^2 ev.cor (it is quadratic in q').
template <class T>
void bias_errors(const Problem& pb, const T& p, Evaluation<T>& ev) {
  const int n = pb.n;
  const T* zero = ev.zero.data();
  if (pb.unit) {
    // Both scale with the payload error: (p_hat - p) g_unit, (p_hat - p) c_unit.
    proven::chain_bias_torque(*pb.unit, T(1.0), ev.qdot.data(), false, ev.truth, ev.cor.data());
    gravity_poses(pb, ev);
    proven::chain_bias_torque(*pb.unit, T(1.0), zero, true, ev.truth, ev.g.data());
    const T dp = pb.payload->nominal - p;
    for (int i = 0; i < n; ++i) {
      ev.g[i] = dp * ev.g[i];
      ev.cor[i] = dp * ev.cor[i];
    }
    return;
  }
  if (pb.loop == InnerLoop::kPFL) {
    for (int i = 0; i < n; ++i) ev.g[i] = ev.cor[i] = T(0.0);
    return;
  }
  proven::chain_bias_torque(pb.truth, p, ev.qdot.data(), false, ev.truth, ev.cor.data());
  if (pb.model) proven::chain_bias_torque(*pb.model, T(0.0), ev.qdot.data(), false, ev.model, ev.corhat.data());
  gravity_poses(pb, ev);
  proven::chain_bias_torque(pb.truth, p, zero, true, ev.truth, ev.g.data());
  if (pb.model) proven::chain_bias_torque(*pb.model, T(0.0), zero, true, ev.model, ev.ghat.data());
  switch (pb.loop) {
    case InnerLoop::kPFL:
      break;
    case InnerLoop::kAID:
      for (int i = 0; i < n; ++i) {
        ev.g[i] = ev.ghat[i] - ev.g[i];
        ev.cor[i] = ev.corhat[i] - ev.cor[i];
      }
      break;
    case InnerLoop::kSID:
    case InnerLoop::kGC:  // g_hat = g, c_hat = 0
      for (int i = 0; i < n; ++i) {
        ev.g[i] = T(0.0);
        ev.cor[i] = -ev.cor[i];
      }
      break;
    case InnerLoop::kDS:
    case InnerLoop::kNID:  // n_hat = 0
      for (int i = 0; i < n; ++i) {
        ev.g[i] = -ev.g[i];
        ev.cor[i] = -ev.cor[i];
      }
      break;
  }
}

IntervalMatrix as_matrix(const std::vector<Interval>& a, int rows, int cols) {
  IntervalMatrix m(rows, cols);
  for (int k = 0; k < rows * cols; ++k) m.a[k] = a[k];
  return m;
}

Eigen::Map<const Matrix> as_matrix(const std::vector<double>& a, int n) { return {a.data(), n, n}; }

// A box's coordinates: the searched joints, then (state bounds) the n - 1 free coordinates of the
// direction cube's face `tag` and the speed, then the payload.
struct Layout {
  std::vector<int> joints;
  bool state = false;
  bool payload = false;
  int n = 0;
  int dims() const { return static_cast<int>(joints.size()) + (state ? n : 0) + (payload ? 1 : 0); }
};

template <class T>
T mid_or_interval(double lo, double hi);
template <>
double mid_or_interval<double>(double lo, double hi) {
  return 0.5 * (lo + hi);
}
template <>
Interval mid_or_interval<Interval>(double lo, double hi) {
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
    *rho = mid_or_interval<T>(box.lo[k], box.hi[k]);
    ++k;
    for (int i = 0; i < pb.n; ++i) ev.qdot[i] = *rho * direction[i];
  }
  if (layout.payload) return mid_or_interval<T>(box.lo[k], box.hi[k]);
  return T(0.0);
}

// The smooth part of n_tilde at q' = rho d: g_tilde + rho F_err d + rho^2 c_tilde(q, d) (the Coulomb
// part, discontinuous in d, is the caller's).
template <class T>
void smooth_n_tilde(const Problem& pb, const T& p, Evaluation<T>& ev, const T* direction, double rho) {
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

// A state box as derivative variables, one slot per coordinate (the speed's slot stays unused).
Dual decode_dual(const Problem& pb, const Layout& layout, const Box& box, Evaluation<Dual>& ev, Dual* direction) {
  const int slots = static_cast<int>(box.lo.size());
  for (int i = 0; i < pb.n; ++i) ev.q[i] = Dual(0.0);
  int k = 0;
  for (int j : layout.joints) {
    ev.q[j] = Dual::variable(Interval(box.lo[k], box.hi[k]), k, slots);
    ++k;
  }
  const int axis = box.tag / 2;
  Dual norm2(1.0);
  for (int i = 0; i < pb.n; ++i) {
    if (i == axis) {
      direction[i] = Dual(box.tag % 2 ? -1.0 : 1.0);
      continue;
    }
    direction[i] = Dual::variable(Interval(box.lo[k], box.hi[k]), k, slots);
    norm2 = norm2 + proven::square(direction[i]);
    ++k;
  }
  const Dual norm = proven::sqrt(norm2);
  for (int i = 0; i < pb.n; ++i) direction[i] = direction[i] / norm;
  ++k;  // the speed
  if (layout.payload) return Dual::variable(Interval(box.lo[k], box.hi[k]), k, slots);
  return Dual(0.0);
}

std::vector<Box> initial_boxes(const Problem& pb, const Layout& layout, std::vector<double>* scale, double v_max) {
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
    b.lo.push_back(0.0);
    b.hi.push_back(v_max);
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

BoundWitness centre_witness(const Problem& pb, const Layout& layout, const Box& box, double value) {
  Evaluation<double> ev(pb.n);
  std::vector<double> direction(pb.n);
  double rho = 0.0;
  BoundWitness w;
  w.value = value;
  w.payload = decode(pb, layout, box, ev, &rho, direction.data());
  w.q = Eigen::Map<const Vector>(ev.q.data(), pb.n);
  w.qdot = layout.state ? Vector(Eigen::Map<const Vector>(ev.qdot.data(), pb.n)) : Vector(Vector::Zero(pb.n));
  return w;
}

struct Work {
  Evaluation<Interval> box, point;
  Evaluation<Dual> dual;
  Evaluation<double> centre;
  std::vector<Interval> direction, point_direction, coordinates;
  std::vector<Dual> dual_direction;
  std::vector<double> centre_direction, centre_coordinates;
  Box centre_box;
  explicit Work(int n)
      : box(n),
        point(n),
        dual(n),
        centre(n),
        direction(n),
        point_direction(n),
        dual_direction(n),
        centre_direction(n) {}
};

double gap_of(double proven, double searched) {
  if (proven == 0.0 && searched == 0.0) return 0.0;
  if (!(searched > 0.0)) return kInf;
  return std::max(0.0, (proven - searched) / searched);
}

SearchBudget budget_of(const ProvenBoundsOptions& o, const std::string& name, const double* gap_now) {
  SearchBudget b;
  b.max_boxes = o.max_boxes;
  b.max_seconds = o.max_seconds;
  b.cancel = o.cancel;
  if (o.progress) b.progress = [&o, name, gap_now](long boxes, double) { o.progress(name, boxes, *gap_now); };
  return b;
}

// A scalar maximum: `upper(box, work)` proven over the box, `value(work)` at its centre.
ProvenValue prove_maximum(const Problem& pb, const Layout& layout, const ProvenBoundsOptions& o,
                          const std::string& name, const BoundWitness& searched, double v_max,
                          const std::function<double(const Box&, Work&)>& upper,
                          const std::function<double(const Box&, Work&)>& value) {
  ProvenValue r;
  r.searched = searched.value;
  r.witness = searched;
  double lower = searched.value, retired = 0.0, gap_now = kInf;
  const bool splittable = layout.dims() > 0;
  std::vector<double> scale;
  auto boxes = initial_boxes(pb, layout, &scale, v_max);
  const double tol = o.gap_tolerance;
  std::function<void(Box&, Work&)> evaluate = [&](Box& box, Work& w) {
    box.upper = upper(box, w);
    box.value = value(box, w);
  };
  // Called in box order (deterministic): a centre above the lower end raises it.
  std::function<double(const Box&)> key = [&](const Box& box) {
    if (box.value > lower) {
      lower = box.value;
      r.witness = centre_witness(pb, layout, box, box.value);
      r.search_missed = box.value > searched.value * (1.0 + 1e-9);
    }
    gap_now = gap_of(box.upper, lower);
    return splittable ? box.upper - (1.0 + tol) * lower : -1.0;
  };
  std::function<void(const Box&)> retire = [&](const Box& box) { retired = std::max(retired, box.upper); };
  SearchBudget budget = budget_of(o, name, &gap_now);
  const SearchStats st = proven::branch_and_bound<Work>(
      std::move(boxes), scale, [n = pb.n] { return Work(n); }, evaluate, key, retire, budget);
  r.proven = std::max(retired, lower);
  r.searched = lower;
  r.gap = gap_of(r.proven, r.searched);
  r.within_tolerance = r.gap <= tol;
  r.boxes = st.boxes;
  r.depth = st.depth;
  r.seconds = st.seconds;
  return r;
}

// Friction error f_hat - f at q' (point value).
double friction_error(const Problem& pb, int i, double qdot) {
  double f = pb.viscous_error[i] * qdot;
  if (qdot > 0.0) f += pb.coulomb_positive_error[i];
  if (qdot < 0.0) f += pb.coulomb_negative_error[i];
  return f;
}

// The Coulomb error over a box: every value the sign of d_i allows at a speed > 0, and 0 when the
// box reaches rho = 0.
Interval coulomb_error(const Problem& pb, int i, const Interval& d, bool reaches_zero) {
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

double min_norm_constraints(const std::vector<bounds_detail::Point>& constraints, double* alpha0, double* alpha1) {
  auto [a0, a1] = bounds_detail::min_norm_affine(constraints);
  (void)a0;
  // alpha0 = max_i (h_i - alpha1 x_i), rounded up: then alpha0 + alpha1 x_i >= h_i exactly.
  double b0 = 0.0;
  for (const bounds_detail::Point& c : constraints) b0 = std::max(b0, proven::add_up(c.h, proven::mul_up(-a1, c.x)));
  *alpha0 = b0;
  *alpha1 = a1;
  return proven::sqrt_up(proven::add_up(proven::mul_up(b0, b0), proven::mul_up(a1, a1)));
}

// The proven tightest-minv majorant: boxes over (joints, a face of the direction cube and its
// coordinates, the speed, the payload); each box gives the constraint alpha0 + alpha1 rho_lo >= its
// proven upper value of ||M^-1 n_tilde|| (x = ||q'|| >= rho_lo on the box, alpha1 >= 0). The boxes
// are refined until each meets (1 + tol) times the lower majorant: the min-norm majorant of attained
// points (the search's, and box centres above it).
ProvenMajorant prove_majorant(const Problem& pb, const ProvenBoundsOptions& o, const BoundsSummary& searched,
                              double v_max) {
  const int n = pb.n;
  Layout layout;
  layout.joints = pb.state_joints;
  layout.state = true;
  layout.payload = pb.payload.has_value();
  layout.n = n;
  const int rho_index = static_cast<int>(layout.joints.size()) + n - 1;  // after the joints and the face
  ProvenMajorant r;
  const AffineBound& found = searched.tightest_minv;
  r.searched_alpha0 = found.alpha0;
  r.searched_alpha1 = found.alpha1;
  std::vector<bounds_detail::Point> attained;
  for (const BoundWitness& w : found.active) attained.push_back({w.qdot.norm(), w.value, 0, 0.0});
  for (const auto& [x, h] : found.envelope) attained.push_back({x, h, 0, 0.0});
  double L0 = found.alpha0, L1 = found.alpha1;
  r.alpha_Psi.searched = std::hypot(L0, L1);
  r.alpha_Psi.witness = found.active.empty() ? BoundWitness{} : found.active.front();
  const double tol = o.gap_tolerance;
  const double m_scale = searched.M_u.value;  // ~ ||M^-1||, to weigh the splits
  std::vector<bounds_detail::Point> constraints;
  double gap_now = kInf;
  std::vector<double> scale;
  auto boxes = initial_boxes(pb, layout, &scale, v_max);
  // On a box, for every (q, d, p) in it, w(rho) = M^-1 n_tilde = M^-1 (a + rho b + rho^2 c) with
  // a = g_tilde + Coulomb, b = viscous error . d, c = c_tilde(q, d); so for rho in [rho_lo, rho_hi]
  // ||w(rho)|| <= U_lo + S (rho - rho_lo), U_lo >= ||w(rho_lo)||, S >= ||M^-1 (b + 2 rho c)||:
  // two point constraints, at rho_lo and rho_hi, of an upper bound affine in rho.
  std::function<void(Box&, Work&)> evaluate = [&](Box& box, Work& w) {
    const double rho_lo = box.lo[rho_index], rho_hi = box.hi[rho_index];
    double best = -1.0, slope_smear = 0.0;
    {
      Evaluation<Interval>& ev = w.box;
      Interval rho;
      const Interval p = decode(pb, layout, box, ev, &rho, w.direction.data());
      for (int i = 0; i < n; ++i) ev.qdot[i] = w.direction[i];
      masses(pb, p, ev);
      bias_errors(pb, p, ev);
      for (int i = 0; i < n; ++i)
        ev.slope[i] = pb.viscous_error[i] * w.direction[i] + 2.0 * rho * ev.cor[i];  // M d w / d rho
      // The smooth part of n_tilde at rho_lo in mean-value form: its value at the box's centre
      // (point intervals) plus the derivatives over the box times the box's offsets.
      Box& c = w.centre_box;
      c = box;
      w.centre_coordinates.resize(box.lo.size());
      w.coordinates.resize(box.lo.size());
      for (std::size_t k = 0; k < box.lo.size(); ++k) {
        const double mid = 0.5 * (box.lo[k] + box.hi[k]);
        c.lo[k] = c.hi[k] = mid;
        w.centre_coordinates[k] = mid;
        w.coordinates[k] = Interval(box.lo[k], box.hi[k]);
      }
      Interval unused_rho;
      const Interval p_c = decode(pb, layout, c, w.point, &unused_rho, w.point_direction.data());
      smooth_n_tilde(pb, p_c, w.point, w.point_direction.data(), rho_lo);
      const Dual p_d = decode_dual(pb, layout, box, w.dual, w.dual_direction.data());
      smooth_n_tilde(pb, p_d, w.dual, w.dual_direction.data(), rho_lo);
      for (int i = 0; i < n; ++i)
        ev.n_tilde[i] = proven::mean_value(w.point.n_tilde[i], w.dual.n_tilde[i], w.coordinates.data(),
                                           w.centre_coordinates.data()) +
                        coulomb_error(pb, i, w.direction[i], rho_lo == 0.0);
      // Bisect where the bound loses most: each coordinate's width times what moves with it
      // (n_tilde directly, and through M^-1 n_tilde = ... - M^-1 dM M^-1 n_tilde), the speed by
      // the slope bound.
      proven::chain_mass_matrix(pb.truth, p_d, w.dual.truth, w.dual.M.data());
      double n_centre = 0.0;
      for (int i = 0; i < n; ++i) n_centre = std::max(n_centre, proven::magnitude(w.point.n_tilde[i]));
      for (int k = 0; k < static_cast<int>(box.lo.size()); ++k) {
        double dn = 0.0, dm = 0.0;
        for (int i = 0; i < n; ++i) dn = std::max(dn, proven::magnitude(w.dual.n_tilde[i].d[k]));
        for (int i = 0; i < n * n; ++i) dm = std::max(dm, proven::magnitude(w.dual.M[i].d[k]));
        const double smear = (box.hi[k] - box.lo[k]) * (m_scale * dn + m_scale * m_scale * dm * n_centre);
        if (smear > best) {
          best = smear;
          box.split = k;
        }
      }
      slope_smear = rho_hi - rho_lo;
      const IntervalMatrix M = as_matrix(ev.M, n, n);
      const double u_lo = proven::solve_vector_norm_upper(M, as_matrix(ev.n_tilde, n, 1), pb.rows);
      const double S = proven::solve_vector_norm_upper(M, as_matrix(ev.slope, n, 1), pb.rows);
      box.x = rho_lo;
      box.upper = u_lo;
      box.x2 = rho_hi;
      box.upper2 = proven::add_up(u_lo, proven::mul_up(S, proven::sub_up(rho_hi, rho_lo)));
      if (S * slope_smear > best) box.split = rho_index;
      if (!std::isfinite(box.upper2)) {
        // M^-1 not bounded on the box: bisect the widest joint M depends on.
        double widest = -1.0;
        for (int k = 0; k < static_cast<int>(layout.joints.size()); ++k)
          if (layout.joints[k] > 0 && (box.hi[k] - box.lo[k]) / scale[k] > widest) {
            widest = (box.hi[k] - box.lo[k]) / scale[k];
            box.split = k;
          }
      }
    }
    Evaluation<double>& ev = w.centre;
    double rho = 0.0;
    const double p = decode(pb, layout, box, ev, &rho, w.centre_direction.data());
    for (int i = 0; i < n; ++i) ev.qdot[i] = w.centre_direction[i];
    masses(pb, p, ev);
    bias_errors(pb, p, ev);
    for (int i = 0; i < n; ++i)
      ev.n_tilde[i] = ev.g[i] + rho * rho * ev.cor[i] + friction_error(pb, i, rho * w.centre_direction[i]);
    const Vector v = as_matrix(ev.M, n).llt().solve(Eigen::Map<const Vector>(ev.n_tilde.data(), n));
    box.value = bounds_detail::norm_of_rows(v, pb.rows);
    box.value_x = rho;
  };
  std::function<double(const Box&)> key = [&](const Box& box) {
    if (box.value > (L0 + L1 * box.value_x) * (1.0 + 1e-12)) {
      attained.push_back({box.value_x, box.value, 0, 0.0});
      const auto [a0, a1] = bounds_detail::min_norm_affine(attained);
      if (std::hypot(a0, a1) > std::hypot(L0, L1)) {
        L0 = a0;
        L1 = a1;
        r.alpha_Psi.witness = centre_witness(pb, layout, box, box.value);
        r.alpha_Psi.search_missed = true;
      }
    }
    const double t_lo = (1.0 + tol) * (L0 + L1 * box.x), t_hi = (1.0 + tol) * (L0 + L1 * box.x2);
    gap_now = std::max(box.upper / std::max(t_lo, 1e-300), box.upper2 / std::max(t_hi, 1e-300)) * (1.0 + tol) - 1.0;
    return std::max(box.upper - t_lo, box.upper2 - t_hi);
  };
  std::function<void(const Box&)> retire = [&](const Box& box) {
    constraints.push_back({box.x, box.upper, 0, 0.0});
    constraints.push_back({box.x2, box.upper2, 0, 0.0});
  };
  const SearchStats st = proven::branch_and_bound<Work>(
      std::move(boxes), scale, [n] { return Work(n); }, evaluate, key, retire, budget_of(o, "alpha_Psi", &gap_now));
  r.alpha_Psi.proven = min_norm_constraints(constraints, &r.alpha0, &r.alpha1);
  r.alpha_Psi.searched = std::hypot(L0, L1);
  r.searched_alpha0 = L0;
  r.searched_alpha1 = L1;
  r.alpha_Psi.gap = gap_of(r.alpha_Psi.proven, r.alpha_Psi.searched);
  r.alpha_Psi.within_tolerance = r.alpha_Psi.gap <= tol;
  r.alpha_Psi.boxes = st.boxes;
  r.alpha_Psi.depth = st.depth;
  r.alpha_Psi.seconds = st.seconds;
  return r;
}

}  // namespace

ProvenBoundsSummary prove_bounds(const RobotDescription& truth, const Estimate& estimate, const BoundsOptions& options,
                                 const BoundsSummary& searched, const ProvenBoundsOptions& proven_options) {
  std::string error;
  if (!proven_options.IsValid(&error)) throw std::invalid_argument("proven bounds: " + error);
  if (const std::string why = proven_bounds_unsupported(truth, options); !why.empty())
    throw std::invalid_argument("proven bounds: " + why);
  if (!searched.run) throw std::invalid_argument("prove_bounds: the searched summary has not been computed");
  const auto start = std::chrono::steady_clock::now();
  std::optional<tbb::global_control> threads;
  if (proven_options.threads > 0)
    threads.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(proven_options.threads));
  const Problem pb = make_problem(truth, estimate, options, searched.diagonal);
  const int n = pb.n;
  const double v_max = searched.options.v_max;
  ProvenBoundsSummary s;
  s.options = proven_options;

  Layout config;
  config.joints = pb.mass_joints;
  config.payload = pb.payload.has_value();
  config.n = n;

  // M_u = 1 / inf lambda_min(M).
  s.M_u = prove_maximum(
      pb, config, proven_options, "M_u", searched.M_u, v_max,
      [&](const Box& box, Work& w) {
        const Interval p = decode<Interval>(pb, config, box, w.box, nullptr, nullptr);
        masses(pb, p, w.box);
        const double lambda = proven::min_eigenvalue_lower(as_matrix(w.box.M, n, n));
        return lambda > 0.0 ? proven::div_up(1.0, lambda) : kInf;
      },
      [&](const Box& box, Work& w) {
        const double p = decode<double>(pb, config, box, w.centre, nullptr, nullptr);
        masses(pb, p, w.centre);
        const double lambda =
            Eigen::SelfAdjointEigenSolver<Matrix>(as_matrix(w.centre.M, n), Eigen::EigenvaluesOnly).eigenvalues()(0);
        return 1.0 / lambda;
      });

  // alpha_M = sup ||M^-1 (M_hat - M)||.
  if (pb.loop == InnerLoop::kPFL && !pb.payload) {
    s.alpha_M.proven = s.alpha_M.searched = s.alpha_M.gap = 0.0;
    s.alpha_M.within_tolerance = true;
    s.alpha_M.witness = searched.alpha_M;
  } else {
    s.alpha_M = prove_maximum(
        pb, config, proven_options, "alpha_M", searched.alpha_M, v_max,
        [&](const Box& box, Work& w) {
          const Interval p = decode<Interval>(pb, config, box, w.box, nullptr, nullptr);
          masses(pb, p, w.box);
          return proven::solve_norm_upper(as_matrix(w.box.M, n, n), as_matrix(w.box.E, n, n));
        },
        [&](const Box& box, Work& w) {
          const double p = decode<double>(pb, config, box, w.centre, nullptr, nullptr);
          masses(pb, p, w.centre);
          const Matrix X = as_matrix(w.centre.M, n).llt().solve(Matrix(as_matrix(w.centre.E, n)));
          return max_singular_value(X);
        });
  }
  if (proven_options.majorant) {
    s.tightest_minv = prove_majorant(pb, proven_options, searched, v_max);
    s.alpha_Psi = s.tightest_minv.alpha_Psi.proven;
  }
  s.complete = s.M_u.within_tolerance && s.alpha_M.within_tolerance &&
               (!proven_options.majorant || s.tightest_minv.alpha_Psi.within_tolerance);
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  s.run = true;
  return s;
}

}  // namespace dyra
