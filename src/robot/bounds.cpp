#include "dyra/robot/bounds.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <numeric>
#include <stdexcept>

#include "robot/bounds/affine_majorant.hpp"
#include "robot/bounds/global_search.hpp"
#include "robot/bounds/robot_evaluator.hpp"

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

namespace {

using bounds_detail::Decoder;
using bounds_detail::Evaluator;
using bounds_detail::Found;
using bounds_detail::maximize;
using bounds_detail::norm_of_rows;
using bounds_detail::NTilde;
using bounds_detail::StateValue;
using bounds_detail::tightest_affine;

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
  s.a1.converged = s.table_c1.converged = true;  // closed forms: nothing to search

  // (10) directly: the tightest affine majorants, by cutting planes.
  s.tightest = tightest_affine(eval, decoder, s.options, false, &s.n_tilde_outside);
  double outside_minv = 0.0;
  s.tightest_minv = tightest_affine(eval, decoder, s.options, true, &outside_minv);

  // tightest-minv bounds ||M^-1 n_tilde|| directly: no M_u factor.
  for (AffineBound* b : {&s.tightest, &s.tightest_minv, &s.a1, &s.table_c1})
    b->alpha_Psi = alpha_psi_b3(b == &s.tightest_minv ? 1.0 : s.M_u.value, b->alpha0, b->alpha1);
  const AffineBound& chosen = s.majorant(options.psi_method);
  s.alpha0 = chosen.alpha0;
  s.alpha1 = chosen.alpha1;
  s.alpha_Psi = s.alpha_psi(options.psi_method);
  s.evaluations = eval.evaluations;
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  s.run = true;
  return s;
}

SpeedLimit resolve_v_max(const RobotDescription& truth, std::optional<double> given, bool along_trajectory,
                         const std::string& given_name) {
  if (given) return {*given, given_name};
  if (along_trajectory) return {10.0, "the trajectory's top speed"};
  if (const std::optional<double> limits = velocity_limit_norm(truth))
    return {*limits, "the model's joint velocity limits (||(v_1, ..., v_n)||)"};
  return {10.0, "default (the model has no velocity limit for every joint)"};
}

std::string mass_bound_note(double alpha_M) {
  return fmt::format(
      "alpha_M = {:.4g} >= 1: no controller can be certified with these bounds, whatever the gains (the M^-1 M_hat "
      "error must stay below 1). Likely causes: missing armature (the reflected rotor inertia G^2 Jm, which URDF "
      "cannot carry: add it with a model overlay), or an estimate, payload range or speed range too wide for the arm",
      alpha_M);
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

double BoundsSummary::alpha_psi(PsiMethod method) const { return majorant(method).alpha_Psi; }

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
