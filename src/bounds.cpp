#include "dyra/bounds.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <nlopt.hpp>
#include <numeric>
#include <stdexcept>

namespace dyra {

bool Estimate::IsValid(int dof, std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (loop == InnerLoop::kAID && !model && !payload)
    return fail("AID needs an explicit estimate: a second model file or a payload change");
  if (loop != InnerLoop::kAID && (model || payload))
    return fail(fmt::format("{} takes no estimate model; only AID does", to_string(loop)));
  if (model && model->dof() != dof)
    return fail(fmt::format("the estimate model has {} joints, the robot {}", model->dof(), dof));
  if (payload) {
    const PayloadRange& p = *payload;
    if (!(std::isfinite(p.min) && std::isfinite(p.max) && std::isfinite(p.nominal)) || p.min < 0.0 || p.min > p.max)
      return fail(fmt::format("payload range [{}, {}] is not 0 <= min <= max", p.min, p.max));
    if (p.nominal < 0.0) return fail(fmt::format("nominal payload {} < 0", p.nominal));
    if (!p.offset.allFinite()) return fail("payload offset is not finite");
  }
  if (diagonal.size() != 0) {
    if (loop != InnerLoop::kSID && loop != InnerLoop::kDS) return fail("a diagonal is only for SID and DS");
    if (diagonal.size() != dof)
      return fail(fmt::format("the diagonal has {} entries, expected {}", diagonal.size(), dof));
    if (!diagonal.allFinite() || diagonal.minCoeff() <= 0.0) return fail("the diagonal entries must be > 0");
  }
  return true;
}

bool BoundsOptions::IsValid(int dof, std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  // The cap keeps every product in the searches (speeds squared times inertias) far from overflow.
  if (!std::isfinite(v_max) || v_max <= 0.0 || v_max > 1e6)
    return fail(fmt::format("v_max = {}: expected a speed > 0 and at most 1e6 rad/s", v_max));
  for (const auto& [name, list] : {std::pair{"psi_joints", &psi_joints}, std::pair{"psi_velocities", &psi_velocities}})
    for (auto j = list->begin(); j != list->end(); ++j) {
      if (*j < 0 || *j >= dof) return fail(fmt::format("{}: joint {} outside 1..{}", name, *j + 1, dof));
      if (std::find(list->begin(), j, *j) != j) return fail(fmt::format("{}: joint {} listed twice", name, *j + 1));
    }
  if (sobol_points < 16) return fail(fmt::format("sobol_points = {}: expected >= 16", sobol_points));
  if (starts < 1) return fail(fmt::format("starts = {}: expected >= 1", starts));
  if (max_evaluations < 10) return fail(fmt::format("max_evaluations = {}: expected >= 10", max_evaluations));
  if (radii < 1) return fail(fmt::format("radii = {}: expected >= 1", radii));
  if (trajectory && !trajectory->IsValid(dof, error)) return false;
  return true;
}

// ---------------------------------------------------------------- Sobol

namespace {

struct SobolDirection {
  int degree;
  unsigned coefficients;
  std::uint32_t m[6];
};

// Joe & Kuo (2008), new-joe-kuo-6.21201, dimensions 2..16.
constexpr SobolDirection kSobolTable[] = {
    {1, 0, {1}},
    {2, 1, {1, 3}},
    {3, 1, {1, 3, 1}},
    {3, 2, {1, 1, 1}},
    {4, 1, {1, 1, 3, 3}},
    {4, 4, {1, 3, 5, 13}},
    {5, 2, {1, 1, 5, 5, 17}},
    {5, 4, {1, 1, 5, 5, 5}},
    {5, 7, {1, 1, 7, 11, 19}},
    {5, 11, {1, 1, 5, 1, 1}},
    {5, 13, {1, 1, 1, 3, 11}},
    {5, 14, {1, 3, 5, 5, 31}},
    {6, 1, {1, 3, 3, 9, 7, 49}},
    {6, 13, {1, 1, 1, 15, 21, 21}},
    {6, 16, {1, 3, 1, 13, 27, 49}},
};

}  // namespace

SobolSequence::SobolSequence(int dims)
    : dims_(dims), state_(dims, 0u), directions_(static_cast<std::size_t>(dims) * 32) {
  if (dims < 1 || dims > kMaxDimensions)
    throw std::invalid_argument(fmt::format("Sobol sequence: {} dimensions, expected 1..{}", dims, kMaxDimensions));
  for (int k = 0; k < 32; ++k) directions_[k] = 1u << (31 - k);
  for (int d = 1; d < dims; ++d) {
    const SobolDirection& dir = kSobolTable[d - 1];
    std::uint32_t* v = &directions_[static_cast<std::size_t>(d) * 32];
    const int s = dir.degree;
    for (int k = 0; k < s; ++k) v[k] = dir.m[k] << (31 - k);
    for (int k = s; k < 32; ++k) {
      std::uint32_t value = v[k - s] ^ (v[k - s] >> s);
      for (int l = 1; l < s; ++l)
        if ((dir.coefficients >> (s - 1 - l)) & 1u) value ^= v[k - l];
      v[k] = value;
    }
  }
}

void SobolSequence::next(double* point) {
  // Gray-code step: flip the direction of the lowest zero bit of the index.
  int bit = 0;
  for (std::uint64_t i = index_; i & 1u; i >>= 1) ++bit;
  if (bit >= 32) throw std::out_of_range("Sobol sequence exhausted (2^32 points)");
  ++index_;
  for (int d = 0; d < dims_; ++d) {
    state_[d] ^= directions_[static_cast<std::size_t>(d) * 32 + bit];
    point[d] = state_[d] * 0x1p-32;
  }
}

// ---------------------------------------------------------------- evaluation

namespace {

std::vector<int> all_or(const std::vector<int>& list, int n) {
  if (!list.empty()) return list;
  std::vector<int> all(n);
  std::iota(all.begin(), all.end(), 0);
  return all;
}

RobotDescription unit_payload_model(const RobotDescription& truth, const Eigen::Vector3d& offset) {
  RobotDescription unit = truth;
  for (LinkDescription& link : unit.links) {
    link.inertial = LinkInertial{};
    link.rotor_inertia = 0.0;
    link.viscous = link.coulomb_positive = link.coulomb_negative = 0.0;
  }
  return with_payload(unit, 1.0, offset);
}

// The true robot (possibly with a payload parameter) and the controller's model of it.
class Evaluator {
 public:
  Evaluator(const RobotDescription& truth, const Estimate& estimate, const BoundsOptions& options)
      : estimate_(estimate),
        n_(truth.dof()),
        rows_(all_or(options.psi_joints, n_)),
        velocities_(all_or(options.psi_velocities, n_)),
        truth_(truth),
        truth_ws_(truth_) {
    // Sized here: the public members are declared before n_.
    for (Matrix* m : {&M, &Mhat, &C, &Chat, &work_}) m->resize(n_, n_);
    for (Vector* v : {&g, &ghat, &c, &chat, &v1_, &v2_}) v->resize(n_);
    std::string error;
    if (!estimate.IsValid(n_, &error)) throw std::invalid_argument("estimate: " + error);
    if (!options.IsValid(n_, &error)) throw std::invalid_argument("bounds options: " + error);
    std::vector<bool> covered(n_, false);
    for (int r : rows_) covered[r] = true;
    for (int i = 0; i < n_; ++i)
      if (!covered[i]) outside_.push_back(i);
    if (estimate.payload) {
      unit_.emplace(unit_payload_model(truth, estimate.payload->offset));
      unit_ws_.emplace(*unit_);
      Munit_.resize(n_, n_);
    }
    if (estimate.model) {
      model_.emplace(*estimate.model);
      model_ws_.emplace(*model_);
    }
  }

  int dof() const { return n_; }
  bool has_payload() const { return unit_.has_value(); }
  const PayloadRange& payload() const { return *estimate_.payload; }
  const std::vector<int>& rows() const { return rows_; }
  const std::vector<int>& velocities() const { return velocities_; }
  const std::vector<int>& outside() const { return outside_; }
  long evaluations = 0;
  Vector diagonal;

  // M (truth at payload p) and M_hat.
  void masses(const Vector& q, double p) {
    ++evaluations;
    payload_at_ = p;
    mass_matrix(truth_, truth_ws_, q, M);
    if (unit_) {
      mass_matrix(*unit_, *unit_ws_, q, Munit_);
      Mhat = M + payload().nominal * Munit_;
      M += p * Munit_;
      return;
    }
    switch (estimate_.loop) {
      case InnerLoop::kPFL:
        Mhat = M;
        break;
      case InnerLoop::kAID:
        mass_matrix(*model_, *model_ws_, q, Mhat);
        break;
      case InnerLoop::kSID:
      case InnerLoop::kDS:
        Mhat = diagonal.asDiagonal();
        break;
      case InnerLoop::kGC:
      case InnerLoop::kNID:
        Mhat.setIdentity();
        break;
    }
  }

  // ||M^-1||_2 = 1 / lambda_min(M); throws if M is not positive definite.
  double inverse_norm(const Vector& q) {
    const double lambda = Eigen::SelfAdjointEigenSolver<Matrix>(M, Eigen::EigenvaluesOnly).eigenvalues()(0);
    if (!(lambda > 0.0)) {
      if (unit_)
        throw std::invalid_argument(fmt::format(
            "robot '{}' with a payload of {:.6g} kg: M(q) is not positive definite at q = [{}] (smallest eigenvalue "
            "{:.6g}); the payload range [{:.6g}, {:.6g}] kg of the estimate is out of scale for this robot, or a "
            "link mass, inertia or rotor inertia is missing or wrong",
            truth_.description().name, payload_at_, fmt::join(q.data(), q.data() + q.size(), ", "), lambda,
            payload().min, payload().max));
      throw std::invalid_argument(fmt::format(
          "robot '{}': M(q) is not positive definite at q = [{}] (smallest eigenvalue {:.6g}); a link mass, inertia "
          "or rotor inertia is missing or wrong",
          truth_.description().name, fmt::join(q.data(), q.data() + q.size(), ", "), lambda));
    }
    return 1.0 / lambda;
  }

  // ||M^-1 M_hat - I|| as ||M^-1 (M_hat - M)||: exactly 0 when M_hat = M, no cancellation otherwise.
  double alpha_M() {
    work_ = M.llt().solve(Matrix(Mhat - M));
    return max_singular_value(work_);
  }

  // g (truth at p) and g_hat.
  void gravities(const Vector& q, double p) {
    ++evaluations;
    gravity_torque(truth_, truth_ws_, q, g);
    if (unit_) {
      gravity_torque(*unit_, *unit_ws_, q, v1_);
      ghat = g + payload().nominal * v1_;
      g += p * v1_;
      return;
    }
    switch (estimate_.loop) {
      case InnerLoop::kPFL:
      case InnerLoop::kSID:
      case InnerLoop::kGC:
        ghat = g;
        break;
      case InnerLoop::kAID:
        gravity_torque(*model_, *model_ws_, q, ghat);
        break;
      case InnerLoop::kDS:
      case InnerLoop::kNID:
        ghat.setZero();
        break;
    }
  }

  // C(q, w) w (truth at p) and C_hat(q, w) w.
  void coriolis(const Vector& q, const Vector& w, double p) {
    ++evaluations;
    coriolis_torque(truth_, truth_ws_, q, w, c);
    if (unit_) {
      coriolis_torque(*unit_, *unit_ws_, q, w, v1_);
      chat = c + payload().nominal * v1_;
      c += p * v1_;
      return;
    }
    if (estimate_.loop == InnerLoop::kPFL)
      chat = c;
    else if (estimate_.loop == InnerLoop::kAID)
      coriolis_torque(*model_, *model_ws_, q, w, chat);
    else
      chat.setZero();
  }

  // C(q, w) and C_hat(q, w) as matrices.
  void coriolis_matrices(const Vector& q, const Vector& w, double p) {
    ++evaluations;
    coriolis_matrix(truth_, truth_ws_, q, w, C);
    if (unit_) {
      coriolis_matrix(*unit_, *unit_ws_, q, w, work_);
      Chat = C + payload().nominal * work_;
      C += p * work_;
      return;
    }
    if (estimate_.loop == InnerLoop::kPFL)
      Chat = C;
    else if (estimate_.loop == InnerLoop::kAID)
      coriolis_matrix(*model_, *model_ws_, q, w, Chat);
    else
      Chat.setZero();
  }

  // f_hat - f at q' (viscous and Coulomb).
  void friction_error(const Vector& qdot, Vector& out) {
    if (unit_ || estimate_.loop == InnerLoop::kPFL) {
      out.setZero();  // a payload change leaves friction compensated; PFL is exact
      return;
    }
    friction_torque(truth_, qdot, v2_);
    if (estimate_.loop == InnerLoop::kAID) {
      friction_torque(*model_, qdot, out);
      out -= v2_;
    } else {
      out = -v2_;
    }
  }

  const RobotModel* estimate_model() const { return model_ ? &*model_ : nullptr; }

  Matrix M, Mhat, C, Chat;

 private:
  const Estimate& estimate_;
  int n_;
  std::vector<int> rows_, velocities_, outside_;
  RobotModel truth_;
  RobotWorkspace truth_ws_;
  std::optional<RobotModel> unit_, model_;
  std::optional<RobotWorkspace> unit_ws_, model_ws_;
  Matrix Munit_, work_;
  double payload_at_ = 0.0;  // the payload of the last masses() call, for messages

 public:
  Vector g, ghat, c, chat;

 private:
  Vector v1_, v2_;
};

double norm_of_rows(const Vector& v, const std::vector<int>& rows) {
  double s = 0.0;
  for (int r : rows) s += v(r) * v(r);
  return std::sqrt(s);
}

// Decodes a point of [0,1]^d into a configuration (q, unit direction w, payload, radius).
class Decoder {
 public:
  Decoder(const RobotDescription& truth, const Evaluator& eval, const BoundsOptions& options)
      : n_(truth.dof()), has_payload_(eval.has_payload()), lo_(n_), hi_(n_), qdot_(n_) {
    for (int i = 0; i < n_; ++i) {
      lo_(i) = truth.links[i].lower;
      hi_(i) = truth.links[i].upper;
    }
    if (has_payload_) {
      pmin_ = eval.payload().min;
      pmax_ = eval.payload().max;
    }
    if (options.trajectory) trajectory_ = &*options.trajectory;
    v_max_ = options.v_max;
  }
  bool on_trajectory() const { return trajectory_ != nullptr; }
  int config_dims() const { return (trajectory_ ? 1 : n_) + (has_payload_ ? 1 : 0); }
  int state_dims() const { return (trajectory_ ? 1 : 2 * n_) + (has_payload_ ? 1 : 0); }
  void set_v_max(double v) { v_max_ = v; }

  void config(const double* u, Vector& q, double& p) const {
    if (trajectory_) {
      trajectory_->at(u[0] * trajectory_->duration, q, qdot_);
      p = has_payload_ ? pmin_ + u[1] * (pmax_ - pmin_) : 0.0;
      return;
    }
    for (int i = 0; i < n_; ++i) q(i) = lo_(i) + u[i] * (hi_(i) - lo_(i));
    p = has_payload_ ? pmin_ + u[n_] * (pmax_ - pmin_) : 0.0;
  }
  // State points: q, then the direction (from [-1,1]^n, normalized), then the payload; on a
  // trajectory, the time and the payload. Returns false for a direction too short to normalize.
  bool state(const double* u, Vector& q, Vector& w, double& p) const {
    if (trajectory_) {
      trajectory_->at(u[0] * trajectory_->duration, q, w);
      p = has_payload_ ? pmin_ + u[1] * (pmax_ - pmin_) : 0.0;
      const double norm = w.norm();
      if (norm < 1e-12) return false;
      w /= norm;
      return true;
    }
    for (int i = 0; i < n_; ++i) q(i) = lo_(i) + u[i] * (hi_(i) - lo_(i));
    for (int i = 0; i < n_; ++i) w(i) = 2.0 * u[n_ + i] - 1.0;
    const double norm = w.norm();
    if (norm < 1e-9) return false;
    w /= norm;
    p = has_payload_ ? pmin_ + u[2 * n_] * (pmax_ - pmin_) : 0.0;
    return true;
  }
  // On a trajectory the speed is fixed by the time: ||q'(t)|| / v_max.
  double speed_fraction(const double* u) const {
    Vector q(n_);
    trajectory_->at(u[0] * trajectory_->duration, q, qdot_);
    return qdot_.norm() / v_max_;
  }

 private:
  int n_;
  bool has_payload_;
  Vector lo_, hi_;
  mutable Vector qdot_;
  double pmin_ = 0.0, pmax_ = 0.0;
  const SinusoidTrajectory* trajectory_ = nullptr;
  double v_max_ = 1.0;
};

struct Found {
  double value = -std::numeric_limits<double>::infinity();
  std::vector<double> u;
};

// Global search for max f over [0,1]^d: Sobol points, then BOBYQA from the best `starts`.
Found maximize(int dims, const BoundsOptions& options, const std::function<double(const double*)>& f) {
  SobolSequence sobol(dims);
  std::vector<double> points(static_cast<std::size_t>(options.sobol_points) * dims);
  std::vector<double> values(options.sobol_points);
  for (int i = 0; i < options.sobol_points; ++i) {
    sobol.next(&points[static_cast<std::size_t>(i) * dims]);
    values[i] = f(&points[static_cast<std::size_t>(i) * dims]);
  }
  std::vector<int> order(options.sobol_points);
  std::iota(order.begin(), order.end(), 0);
  const int starts = std::min(options.starts, options.sobol_points);
  std::partial_sort(order.begin(), order.begin() + starts, order.end(),
                    [&](int a, int b) { return values[a] > values[b] || (values[a] == values[b] && a < b); });
  Found best;
  best.value = values[order[0]];
  best.u.assign(&points[static_cast<std::size_t>(order[0]) * dims],
                &points[static_cast<std::size_t>(order[0]) * dims] + dims);
  for (int s = 0; s < starts; ++s) {
    std::vector<double> x(&points[static_cast<std::size_t>(order[s]) * dims],
                          &points[static_cast<std::size_t>(order[s]) * dims] + dims);
    nlopt::opt opt(nlopt::LN_BOBYQA, static_cast<unsigned>(dims));
    opt.set_lower_bounds(std::vector<double>(dims, 0.0));
    opt.set_upper_bounds(std::vector<double>(dims, 1.0));
    opt.set_maxeval(options.max_evaluations);
    opt.set_xtol_rel(1e-12);
    opt.set_ftol_rel(1e-15);
    opt.set_initial_step(std::vector<double>(dims, 1.0 / 64.0));
    auto objective = [](unsigned, const double* x, double*, void* data) {
      const auto& fn = *static_cast<const std::function<double(const double*)>*>(data);
      const double v = fn(x);
      return std::isfinite(v) ? v : -1e300;
    };
    opt.set_max_objective(objective, const_cast<std::function<double(const double*)>*>(&f));
    double value = values[order[s]];
    try {
      opt.optimize(x, value);
    } catch (const nlopt::roundoff_limited&) {
    } catch (const std::invalid_argument&) {
      throw;
    } catch (const std::runtime_error& e) {
      if (std::string(e.what()) != "nlopt failure") throw;
    }
    // Re-evaluate at the returned point: the reported value is the function's value there.
    value = f(x.data());
    if (value > best.value) {
      best.value = value;
      best.u = x;
    }
  }
  return best;
}

struct Point {
  double x, h;
  int state;   // index into the state list
  double rho;  // radius as a fraction of v_max
};

// min ||(a0, a1)|| subject to a0 + a1 x_i >= h_i, a0, a1 >= 0: F(t) = A(t)^2 + t^2 with
// A(t) = max(0, max_i h_i - t x_i) is convex in t = a1; golden section on the upper hull.
std::pair<double, double> min_norm_affine(const std::vector<Point>& points) {
  std::vector<std::pair<double, double>> xy;
  xy.reserve(points.size());
  for (const Point& p : points) xy.emplace_back(p.x, p.h);
  std::sort(xy.begin(), xy.end());
  std::vector<std::pair<double, double>> hull;
  for (const auto& p : xy) {
    while (!hull.empty() && hull.back().first == p.first && hull.back().second <= p.second) hull.pop_back();
    if (!hull.empty() && hull.back().first == p.first) continue;
    while (hull.size() >= 2) {
      const auto& a = hull[hull.size() - 2];
      const auto& b = hull.back();
      // Drop b when it lies on or below the chord a-p (upper concave hull).
      if ((b.first - a.first) * (p.second - a.second) - (b.second - a.second) * (p.first - a.first) >= 0.0)
        hull.pop_back();
      else
        break;
    }
    hull.push_back(p);
  }
  auto A = [&](double t) {
    double a = 0.0;
    for (const auto& [x, h] : hull) a = std::max(a, h - t * x);
    return a;
  };
  // (A(0), 0) is feasible, so the optimum has t <= ||(a0, t)|| <= A(0); points with tiny x would
  // otherwise stretch the bracket far beyond it.
  double T = 0.0;
  for (const auto& [x, h] : hull)
    if (x > 0.0) T = std::max(T, h / x);
  T = std::min(T, A(0.0));
  if (T <= 0.0) return {A(0.0), 0.0};
  double lo = 0.0, hi = T;
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  auto F = [&](double t) {
    const double a = A(t);
    return a * a + t * t;
  };
  double t1 = hi - phi * (hi - lo), t2 = lo + phi * (hi - lo);
  double f1 = F(t1), f2 = F(t2);
  for (int it = 0; it < 200 && hi - lo > 1e-15 * T; ++it) {
    if (f1 <= f2) {
      hi = t2;
      t2 = t1;
      f2 = f1;
      t1 = hi - phi * (hi - lo);
      f1 = F(t1);
    } else {
      lo = t1;
      t1 = t2;
      f1 = f2;
      t2 = lo + phi * (hi - lo);
      f2 = F(t2);
    }
  }
  double t = 0.5 * (lo + hi);
  for (double candidate : {0.0, T})
    if (F(candidate) < F(t)) t = candidate;
  return {A(t), t};
}

}  // namespace

// ---------------------------------------------------------------- the bounds

namespace {

struct StateValue {
  double x, h, outside;
};

// ||n_tilde|| on the psi rows and ||x|| at q, q' = rho v_max w.
class NTilde {
 public:
  NTilde(Evaluator& eval, const BoundsOptions& options, bool through_inverse = false)
      : eval_(eval),
        options_(options),
        through_inverse_(through_inverse),
        n_(eval.dof()),
        qdot_(n_),
        friction_(n_),
        value_(n_) {}

  StateValue at(const Vector& q, const Vector& w, double p, double rho) {
    const double r = rho * options_.v_max;
    qdot_ = r * w;
    eval_.gravities(q, p);
    value_ = eval_.ghat - eval_.g;
    if (r > 0.0) {
      eval_.coriolis(q, qdot_, p);
      eval_.friction_error(qdot_, friction_);
      value_ += eval_.chat - eval_.c + friction_;
    }
    if (through_inverse_) {
      eval_.masses(q, p);
      value_ = eval_.M.llt().solve(value_);  // w_Psi = M^-1 n_tilde itself
    }
    StateValue s;
    s.h = norm_of_rows(value_, eval_.rows());
    s.outside = norm_of_rows(value_, eval_.outside());
    double x2 = 0.0;
    for (int j : eval_.velocities()) x2 += qdot_(j) * qdot_(j);
    if (options_.structure == Structure::kGeneral) x2 += q.squaredNorm();
    s.x = std::sqrt(x2);
    return s;
  }

 private:
  Evaluator& eval_;
  const BoundsOptions& options_;
  bool through_inverse_;
  int n_;
  Vector qdot_, friction_, value_;
};

BoundWitness witness_config(const Decoder& decoder, int n, const std::vector<double>& u, double value) {
  BoundWitness w;
  w.value = value;
  w.q.resize(n);
  decoder.config(u.data(), w.q, w.payload);
  w.qdot = Vector::Zero(n);
  return w;
}

BoundWitness witness_state(const Decoder& decoder, int n, const double* u, double speed, double value) {
  BoundWitness w;
  w.value = value;
  w.q.resize(n);
  Vector dir(n);
  if (!decoder.state(u, w.q, dir, w.payload)) dir.setZero();
  w.qdot = speed * dir;
  return w;
}

// The workspace mean of diag M(q) (SID, DS): over Sobol points of the configuration space.
Vector mean_diagonal(Evaluator& eval, const Decoder& decoder, const BoundsOptions& options) {
  const int n = eval.dof();
  const int dims = decoder.config_dims();
  SobolSequence sobol(dims);
  std::vector<double> u(dims);
  Vector q(n), sum = Vector::Zero(n);
  double p = 0.0;
  const int count = options.sobol_points;
  for (int i = 0; i < count; ++i) {
    sobol.next(u.data());
    decoder.config(u.data(), q, p);
    eval.masses(q, p);
    sum += eval.M.diagonal();
  }
  return sum / count;
}

// The tightest affine majorant of ||n_tilde|| (or of ||M^-1 n_tilde|| when `through_inverse`) by
// cutting planes: solve the min-norm majorant of the points so far, search for the state that
// violates it most, add that state, repeat.
AffineBound tightest_affine(Evaluator& eval, const Decoder& decoder, const BoundsOptions& used, bool through_inverse,
                            double* outside) {
  const int n = eval.dof();
  const int sdims = decoder.state_dims();
  const double vmax = used.v_max;
  Vector q(n), w(n);
  double p = 0.0;
  AffineBound bound;
  NTilde ntilde(eval, used, through_inverse);
  std::vector<std::vector<double>> states;
  std::vector<Point> points;
  SobolSequence sobol(sdims);
  std::vector<double> u(sdims);
  const int K = used.radii;
  for (int i = 0; i < used.sobol_points; ++i) {
    sobol.next(u.data());
    if (!decoder.state(u.data(), q, w, p)) continue;
    states.push_back(u);
    for (int k = 0; k <= K; ++k) {
      if (decoder.on_trajectory() && k > 0) break;
      const double rho = decoder.on_trajectory() ? decoder.speed_fraction(u.data()) : static_cast<double>(k) / K;
      const StateValue v = ntilde.at(q, w, p, rho);
      *outside = std::max(*outside, v.outside);
      points.push_back({v.x, v.h, static_cast<int>(states.size()) - 1, rho});
    }
  }
  auto [a0, a1] = min_norm_affine(points);
  for (int round = 0; round < 30; ++round) {
    bound.rounds = round + 1;
    // The worst violators among the points so far, one per state, seed local searches.
    struct Seed {
      double violation;
      int state;
      double rho;
    };
    std::vector<Seed> seeds(states.size(), Seed{-std::numeric_limits<double>::infinity(), 0, 0.0});
    for (std::size_t i = 0; i < states.size(); ++i) seeds[i].state = static_cast<int>(i);
    for (const Point& pt : points) {
      const double v = pt.h - a0 - a1 * pt.x;
      if (v > seeds[pt.state].violation) seeds[pt.state] = Seed{v, pt.state, pt.rho};
    }
    const std::size_t keep = std::min<std::size_t>(used.starts, seeds.size());
    std::partial_sort(seeds.begin(), seeds.begin() + keep, seeds.end(), [](const Seed& a, const Seed& b) {
      return a.violation > b.violation || (a.violation == b.violation && a.state < b.state);
    });
    seeds.resize(keep);
    double largest = -std::numeric_limits<double>::infinity();
    for (const Seed& seed : seeds) {
      std::vector<double> x = states[seed.state];
      const bool traj = decoder.on_trajectory();
      if (!traj) x.push_back(seed.rho);
      const int dims = traj ? sdims : sdims + 1;
      std::function<double(const double*)> violation = [&, b0 = a0, b1 = a1](const double* xx) {
        double pp = 0.0;
        if (!decoder.state(xx, q, w, pp)) return -1e300;
        const StateValue v = ntilde.at(q, w, pp, traj ? decoder.speed_fraction(xx) : xx[sdims]);
        return v.h - b0 - b1 * v.x;
      };
      nlopt::opt local(nlopt::LN_BOBYQA, static_cast<unsigned>(dims));
      local.set_lower_bounds(std::vector<double>(dims, 0.0));
      local.set_upper_bounds(std::vector<double>(dims, 1.0));
      local.set_maxeval(used.max_evaluations);
      local.set_xtol_rel(1e-12);
      local.set_initial_step(std::vector<double>(dims, 1.0 / 64.0));
      local.set_max_objective([](unsigned, const double* xx, double*,
                                 void* raw) { return (*static_cast<std::function<double(const double*)>*>(raw))(xx); },
                              &violation);
      double value = violation(x.data());
      try {
        local.optimize(x, value);
      } catch (const nlopt::roundoff_limited&) {
      } catch (const std::runtime_error& e) {
        if (std::string(e.what()) != "nlopt failure") throw;
      }
      value = violation(x.data());
      largest = std::max(largest, value);
      double pp = 0.0;
      if (decoder.state(x.data(), q, w, pp)) {
        const double rho = traj ? decoder.speed_fraction(x.data()) : x[sdims];
        const StateValue v = ntilde.at(q, w, pp, rho);
        *outside = std::max(*outside, v.outside);
        states.emplace_back(x.begin(), x.begin() + sdims);
        points.push_back({v.x, v.h, static_cast<int>(states.size()) - 1, rho});
      }
    }
    bound.max_violation = largest;
    const double scale = std::max(1e-300, a0 + a1 * vmax);
    if (largest <= 1e-10 * scale) {
      bound.converged = true;
      break;
    }
    std::tie(a0, a1) = min_norm_affine(points);  // valid on every state found so far
  }
  bound.alpha0 = a0;
  bound.alpha1 = a1;
  {
    double x_max = 0.0;
    for (const Point& pt : points) x_max = std::max(x_max, pt.x);
    constexpr int kBins = 200;
    std::vector<std::pair<double, double>> bins(kBins, {0.0, -1.0});
    for (const Point& pt : points) {
      const int b = x_max > 0.0 ? std::min(kBins - 1, static_cast<int>(pt.x / x_max * kBins)) : 0;
      if (pt.h > bins[b].second) bins[b] = {pt.x, pt.h};
    }
    for (const auto& bin : bins)
      if (bin.second >= 0.0) bound.envelope.push_back(bin);
  }
  // The active points: where the bound touches ||n_tilde||.
  const double tol = 1e-9 * std::max(1.0, a0 + a1 * vmax);
  std::vector<const Point*> active;
  for (const Point& pt : points)
    if (pt.h - a0 - a1 * pt.x >= -tol) active.push_back(&pt);
  std::sort(active.begin(), active.end(), [](const Point* a, const Point* b) { return a->x < b->x; });
  // Keep the extremes in ||x|| (at most two: the optimum is fixed by at most two constraints).
  std::vector<const Point*> keep;
  if (!active.empty()) keep.push_back(active.front());
  if (active.size() > 1 && active.back()->x > active.front()->x + tol) keep.push_back(active.back());
  for (const Point* pt : keep)
    bound.active.push_back(witness_state(decoder, n, states[pt->state].data(), pt->rho * vmax, pt->h));
  return bound;
}

}  // namespace

Vector workspace_mean_diagonal(const RobotDescription& truth, const Estimate& estimate, const BoundsOptions& options) {
  Evaluator eval(truth, estimate, options);
  Decoder decoder(truth, eval, options);
  return mean_diagonal(eval, decoder, options);
}

BoundsSummary compute_bounds(const RobotDescription& truth, const Estimate& estimate, const BoundsOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  Evaluator eval(truth, estimate, options);
  Decoder decoder(truth, eval, options);
  const int n = eval.dof();
  const int searched = (options.trajectory ? 1 : 2 * n) + (eval.has_payload() ? 1 : 0);
  if (searched > SobolSequence::kMaxDimensions)
    throw std::invalid_argument(fmt::format(
        "the robot has {} joints: over the whole workspace the bound searches cover q and q' ({} values{}), and "
        "dyra bounds handles at most {}; expected at most {} joints{}, or a task trajectory (--trajectory)",
        n, 2 * n, eval.has_payload() ? " and the payload" : "", SobolSequence::kMaxDimensions,
        (SobolSequence::kMaxDimensions - (eval.has_payload() ? 1 : 0)) / 2,
        eval.has_payload() ? " with a payload range" : ""));
  BoundsSummary s;
  s.options = options;
  if (options.trajectory) {
    // The trajectory's top speed is its v_max.
    Vector tq(n), tv(n);
    const Found top = maximize(1, options, [&](const double* u) {
      options.trajectory->at(u[0] * options.trajectory->duration, tq, tv);
      return tv.norm();
    });
    s.options.v_max = std::max(top.value, 1e-300);
    decoder.set_v_max(s.options.v_max);
  }
  eval.diagonal = estimate.diagonal;
  if ((estimate.loop == InnerLoop::kSID || estimate.loop == InnerLoop::kDS) && eval.diagonal.size() == 0)
    eval.diagonal = mean_diagonal(eval, decoder, options);
  s.diagonal = eval.diagonal;

  Vector q(n), w(n);
  double p = 0.0;
  const int cdims = decoder.config_dims();
  const int sdims = decoder.state_dims();

  // (A1a) and (9): functions of the configuration (and payload).
  {
    auto inv = [&](const double* u) {
      decoder.config(u, q, p);
      eval.masses(q, p);
      return eval.inverse_norm(q);
    };
    const Found f = maximize(cdims, options, inv);
    s.M_u = witness_config(decoder, n, f.u, f.value);
    const Found l = maximize(cdims, options, [&](const double* u) { return -inv(u); });
    s.M_l = witness_config(decoder, n, l.u, -l.value);
    const Found a = maximize(cdims, options, [&](const double* u) {
      decoder.config(u, q, p);
      eval.masses(q, p);
      eval.inverse_norm(q);
      return eval.alpha_M();
    });
    s.alpha_M = witness_config(decoder, n, a.u, a.value);
    const Found gu = maximize(cdims, options, [&](const double* u) {
      decoder.config(u, q, p);
      eval.gravities(q, p);
      return eval.g.norm();
    });
    s.g_u = witness_config(decoder, n, gu.u, gu.value);
    const Found ge = maximize(cdims, options, [&](const double* u) {
      decoder.config(u, q, p);
      eval.gravities(q, p);
      return norm_of_rows(eval.ghat - eval.g, eval.rows());
    });
    s.g_err = witness_config(decoder, n, ge.u, ge.value);
  }
  // (A1b): C is homogeneous of degree one in q', so the ratio is its norm on unit directions.
  {
    const Found cu = maximize(sdims, options, [&](const double* u) {
      if (!decoder.state(u, q, w, p)) return 0.0;
      eval.coriolis_matrices(q, w, p);
      return max_singular_value(eval.C);
    });
    s.C_u = witness_state(decoder, n, cu.u.data(), 1.0, cu.value);
    Matrix rows(static_cast<Index>(eval.rows().size()), n);
    const Found ce = maximize(sdims, options, [&](const double* u) {
      if (!decoder.state(u, q, w, p)) return 0.0;
      eval.coriolis_matrices(q, w, p);
      for (std::size_t i = 0; i < eval.rows().size(); ++i)
        rows.row(i) = eval.Chat.row(eval.rows()[i]) - eval.C.row(eval.rows()[i]);
      return max_singular_value(rows);
    });
    s.C_err = witness_state(decoder, n, ce.u.data(), 1.0, ce.value);
  }
  // Friction is diagonal: its bounds are exact from the parameters.
  {
    const RobotModel* est = eval.estimate_model();
    const bool compensated = estimate.payload.has_value() || estimate.loop == InnerLoop::kPFL;
    double coulomb2 = 0.0, coulomb_err2 = 0.0;
    for (int i = 0; i < n; ++i) {
      const LinkDescription& link = truth.links[i];
      s.F_u = std::max(s.F_u, link.viscous);
      const double cmax = std::max(std::abs(link.coulomb_positive), std::abs(link.coulomb_negative));
      coulomb2 += cmax * cmax;
    }
    if (!compensated) {
      for (int i : eval.rows()) {
        const LinkDescription& link = truth.links[i];
        double vh = 0.0, cp = 0.0, cn = 0.0;
        if (est) {
          const LinkDescription& e = est->description().links[i];
          vh = e.viscous;
          cp = e.coulomb_positive;
          cn = e.coulomb_negative;
        }
        s.F_err = std::max(s.F_err, std::abs(vh - link.viscous));
        const double d = std::max(std::abs(cp - link.coulomb_positive), std::abs(cn - link.coulomb_negative));
        coulomb_err2 += d * d;
      }
    }
    s.coulomb_u = std::sqrt(coulomb2);
    s.coulomb_err = std::sqrt(coulomb_err2);
  }
  // (10) composed from the error constants.
  const double vmax = s.options.v_max;
  s.a1.alpha0 = s.g_err.value + s.coulomb_err;
  s.a1.alpha1 = s.C_err.value * vmax + s.F_err;
  s.table_c1.alpha0 = s.a1.alpha0;
  s.table_c1.alpha1 = s.C_err.value * vmax * vmax + s.F_err;

  // (10) directly: the tightest affine majorants, by cutting planes.
  s.tightest = tightest_affine(eval, decoder, s.options, false, &s.n_tilde_outside);
  double outside_minv = 0.0;
  s.tightest_minv = tightest_affine(eval, decoder, s.options, true, &outside_minv);

  const AffineBound& chosen = s.majorant(options.psi_method);
  s.alpha0 = chosen.alpha0;
  s.alpha1 = chosen.alpha1;
  s.alpha_Psi = s.alpha_psi(options.psi_method);
  s.evaluations = eval.evaluations;
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  s.run = true;
  return s;
}

double alpha_psi_b3(double m_u, double alpha0, double alpha1) { return std::hypot(m_u * alpha0, m_u * alpha1); }

const AffineBound& BoundsSummary::majorant(PsiMethod method) const {
  switch (method) {
    case PsiMethod::kTightest:
      return tightest;
    case PsiMethod::kTightestMinv:
      return tightest_minv;
    case PsiMethod::kA1:
      return a1;
    case PsiMethod::kTableC1:
      return table_c1;
  }
  throw std::invalid_argument("BoundsSummary::majorant: unknown method");
}

double BoundsSummary::alpha_psi(PsiMethod method) const {
  const AffineBound& m = majorant(method);
  // tightest-minv bounds ||M^-1 n_tilde|| directly: no M_u factor.
  return alpha_psi_b3(method == PsiMethod::kTightestMinv ? 1.0 : M_u.value, m.alpha0, m.alpha1);
}

double evaluate_bound(const RobotDescription& truth, const Estimate& estimate, const BoundsOptions& options,
                      const std::string& name, const BoundWitness& at, const Vector& diagonal) {
  Evaluator eval(truth, estimate, options);
  eval.diagonal = diagonal;
  const int n = eval.dof();
  check_size("evaluate_bound q", n, 1, at.q.rows(), at.q.cols());
  check_size("evaluate_bound qdot", n, 1, at.qdot.rows(), at.qdot.cols());
  if (name == "M_u" || name == "M_l" || name == "alpha_M") {
    eval.masses(at.q, at.payload);
    const double inv = eval.inverse_norm(at.q);
    return name == "alpha_M" ? eval.alpha_M() : inv;
  }
  if (name == "g_u" || name == "g_err") {
    eval.gravities(at.q, at.payload);
    return name == "g_u" ? eval.g.norm() : norm_of_rows(eval.ghat - eval.g, eval.rows());
  }
  if (name == "C_u" || name == "C_err") {
    const double speed = at.qdot.norm();
    if (speed == 0.0) return 0.0;
    eval.coriolis_matrices(at.q, at.qdot / speed, at.payload);
    if (name == "C_u") return max_singular_value(eval.C);
    Matrix rows(static_cast<Index>(eval.rows().size()), n);
    for (std::size_t i = 0; i < eval.rows().size(); ++i)
      rows.row(i) = eval.Chat.row(eval.rows()[i]) - eval.C.row(eval.rows()[i]);
    return max_singular_value(rows);
  }
  if (name == "n_tilde" || name == "minv_n_tilde" || name == "x_norm") {
    NTilde ntilde(eval, options, name == "minv_n_tilde");
    const double speed = at.qdot.norm();
    const Vector w = speed > 0.0 ? Vector(at.qdot / speed) : Vector(Vector::Zero(n));
    const StateValue v = ntilde.at(at.q, w, at.payload, speed / options.v_max);
    return name == "x_norm" ? v.x : v.h;
  }
  throw std::invalid_argument(fmt::format("evaluate_bound: unknown bound '{}'", name));
}

}  // namespace dyra
