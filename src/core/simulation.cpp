#include "dyra/core/simulation.hpp"

#include <fmt/format.h>

#include <Eigen/LU>
#include <cmath>
#include <stdexcept>

#include "dyra/core/discrete.hpp"
#include "dyra/core/sampled_parameter.hpp"

namespace dyra {

LinearUncertainPlant::LinearUncertainPlant(const GeneralizedPlant& plant, ConstMatrixRef delta) : plant_(plant) {
  plant_.validate();
  check_block_diagonal(plant_.uncertainty, delta);
  if (plant_.D31.size() > 0 && plant_.D31.cwiseAbs().maxCoeff() != 0.0)
    throw std::invalid_argument("LinearUncertainPlant: D31 != 0 (y would depend on w); not supported");
  const Index nw = plant_.uncertainty_inputs();
  const Matrix loop = Matrix::Identity(nw, nw) - delta * plant_.D11;
  Eigen::FullPivLU<Matrix> lu(loop);
  if (!lu.isInvertible()) throw std::invalid_argument("LinearUncertainPlant: I - Delta D11 is singular (ill posed)");
  const Matrix gain = lu.solve(Matrix(delta));  // (I - Delta D11)^-1 Delta
  a_ = plant_.A11 + plant_.B11 * gain * plant_.C11;
  b_ = plant_.B13 + plant_.B11 * gain * plant_.D13;
}

void LinearUncertainPlant::actuate(ConstVectorRef, ConstVectorRef u, VectorRef held) { held = u; }

void LinearUncertainPlant::derivative(ConstVectorRef x, ConstVectorRef held, VectorRef xdot) {
  xdot.noalias() = a_ * x;
  xdot.noalias() += b_ * held;
}

bool SimulationOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (!(std::isfinite(duration) && duration > 0.0))
    return fail(fmt::format("duration T = {}: expected a number of seconds > 0", duration));
  if (!(std::isfinite(ts) && ts > 0.0 && ts <= kMaxSamplingTime))
    return fail(fmt::format("ts = {}: expected a sampling time in (0, {}] s", ts, kMaxSamplingTime));
  if (duration / ts > 1e8) return fail(fmt::format("T / ts = {:.3g} samples: expected at most 1e8", duration / ts));
  if (!(speed_limit > 0.0)) return fail(fmt::format("speed_limit = {}: expected > 0", speed_limit));
  const IntegratorOptions& i = integrator;
  if (!(i.relative_tolerance > 0.0 && i.relative_tolerance < 1.0))
    return fail(fmt::format("relative tolerance {}: expected in (0, 1)", i.relative_tolerance));
  if (!(i.absolute_tolerance > 0.0))
    return fail(fmt::format("absolute tolerance {}: expected > 0", i.absolute_tolerance));
  return true;
}

namespace {

// y = col(x, q_d, q'_d, q''_d).
void measurements(ConstVectorRef x, const SimulationWorkspace& w, Vector& y) {
  const Index n = w.ref_q.size();
  y.head(2 * n) = x;
  y.segment(2 * n, n) = w.ref_q;
  y.segment(3 * n, n) = w.ref_qd;
  y.segment(4 * n, n) = w.ref_qdd;
}

}  // namespace

namespace {

// The loop of simulate (sampled == cq == nullptr: k is K(Q), continuous or discrete per options), of
// simulate_sampled_q (k is J, integrated with the plant, closed with `sampled` at the instants; the
// last state integrates ||r||^2) and of simulate_continuous_q (k is J, closed with `cq`, whose states
// follow J's).
SimulationSummary run_loop(SimulatedPlant& plant, const StateSpace& k, SampledParameter* sampled,
                           ContinuousParameter* cq, const SinusoidTrajectory& reference, ConstVectorRef x0,
                           const SimulationOptions& options, SimulationWorkspace& w, ParameterEnergies* energies) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("simulation: " + error);
  k.validate();
  const int n = plant.dof();
  const Index ny = 5 * n;
  const Index nx = 2 * n, nc = k.states();
  const bool closes_j = sampled || cq;
  if (!closes_j && (k.inputs() != ny || k.outputs() != n))
    throw std::invalid_argument(fmt::format(
        "simulation: the controller maps {} inputs to {} outputs; expected {} to {}", k.inputs(), k.outputs(), ny, n));
  const Index q_inputs = sampled ? sampled->inputs() : cq ? cq->inputs() : 0;
  const Index q_outputs = sampled ? sampled->outputs() : cq ? cq->outputs() : 0;
  if (closes_j && (k.inputs() != ny + n || k.outputs() != n + ny || q_inputs != ny || q_outputs != n))
    throw std::invalid_argument(
        fmt::format("simulation: J maps {} inputs to {} outputs and Q {} to {}; expected (y, s) = {} to (u, r) = {}, "
                    "and Q {} to {}",
                    k.inputs(), k.outputs(), q_inputs, q_outputs, ny + n, n + ny, ny, n));
  if (closes_j && plant.integrates_itself())
    throw std::invalid_argument("simulation: J runs in continuous time with the plant: expected dyra's integrator");
  if (x0.size() != nx)
    throw std::invalid_argument(fmt::format("simulation: x0 has {} entries, expected {}", x0.size(), nx));
  if (!reference.IsValid(n, &error)) throw std::invalid_argument("simulation: reference: " + error);
  const bool continuous = options.continuous_controller || closes_j;
  if (continuous && plant.integrates_itself())
    throw std::invalid_argument(
        "simulation: this plant is integrated by another engine, which cannot integrate the controller's states: "
        "expected a discrete controller");
  const Index nq = cq ? cq->states() : 0;
  const Index nz = sampled ? nx + nc + 1 : continuous ? nx + nc + nq : nx;
  if (w.stepper.size() != nz) w.stepper.resize(nz);
  w.z.setZero(nz);
  w.z.head(nx) = x0;
  w.xc.setZero(nc);
  w.xc_next.setZero(nc);
  w.y.setZero(5 * n);
  w.u.setZero(n);
  w.held.setZero(n);
  w.ref_q.setZero(n);
  w.ref_qd.setZero(n);
  w.ref_qdd.setZero(n);
  w.xdot.setZero(nz);
  if (sampled) sampled->reset();
  if (closes_j) {
    w.s.setZero(n);
    w.ext.setZero(ny + n);
    w.jout.setZero(n + ny);
  }
  if (energies) {
    *energies = {};
    energies->input_rows.setZero(ny);
    w.r_previous.setZero(ny);
  }
  double output_previous = 0.0;

  const long samples = std::max(1L, static_cast<long>(std::ceil(options.duration / options.ts - 1e-9)));
  auto time_of = [&](long i) { return i == samples ? options.duration : static_cast<double>(i) * options.ts; };
  SimulationSummary s;
  if (options.record) s.series.setZero(samples + 1, 1 + 5 * n);
  const Vector& lower = plant.lower_limits();
  const Vector& upper = plant.upper_limits();
  const bool limits = options.check_joint_limits && lower.size() == n && upper.size() == n;

  // J closed with the s in w.s: the plant's and J's derivatives (J continuous, closing Q).
  auto closed_j = [&](double t, const Vector& z, Vector& dz) {
    reference.at(t, w.ref_q, w.ref_qd, w.ref_qdd);
    measurements(z.head(nx), w, w.y);
    w.ext.head(ny) = w.y;
    w.ext.tail(n) = w.s;
    w.jout.noalias() = k.D * w.ext;
    if (nc > 0) w.jout.noalias() += k.C * z.segment(nx, nc);
    plant.actuate(z.head(nx), w.jout.head(n), w.held);
    plant.derivative(z.head(nx), w.held, dz.head(nx));
    if (nc > 0) {
      dz.segment(nx, nc).noalias() = k.A * z.segment(nx, nc);
      dz.segment(nx, nc).noalias() += k.B * w.ext;
    }
  };
  // The ODE right-hand side: plant only (discrete: `held` fixed), or plant and controller.
  auto rhs = [&](double t, const Vector& z, Vector& dz) {
    if (cq) {
      cq->output(z.tail(nq), w.s);
      closed_j(t, z, dz);
      cq->derivative(z.tail(nq), w.jout.tail(ny), dz.tail(nq));
    } else if (sampled) {
      closed_j(t, z, dz);
      dz(nx + nc) = w.jout.tail(ny).squaredNorm();
    } else if (continuous) {
      reference.at(t, w.ref_q, w.ref_qd, w.ref_qdd);
      measurements(z.head(nx), w, w.y);
      w.u.noalias() = k.D * w.y;
      if (nc > 0) w.u.noalias() += k.C * z.tail(nc);
      plant.actuate(z.head(nx), w.u, w.held);
      plant.derivative(z.head(nx), w.held, dz.head(nx));
      if (nc > 0) {
        dz.tail(nc).noalias() = k.A * z.tail(nc);
        dz.tail(nc).noalias() += k.B * w.y;
      }
    } else {
      plant.derivative(z, w.held, dz);
    }
  };

  double h = std::min(options.ts, 1e-3);
  double squared_previous = 0.0;
  for (long i = 0; i <= samples; ++i) {
    const double t = time_of(i);
    // The sample: references, measurements, the controller's output and the held actuation.
    reference.at(t, w.ref_q, w.ref_qd, w.ref_qdd);
    measurements(w.z.head(nx), w, w.y);
    if (cq) {
      cq->output(w.z.tail(nq), w.s);
      w.ext.head(ny) = w.y;
      w.ext.tail(n) = w.s;
      w.jout.noalias() = k.D * w.ext;
      if (nc > 0) w.jout.noalias() += k.C * w.z.segment(nx, nc);
      w.u = w.jout.head(n);
      if (energies) {
        const double output = w.s.squaredNorm();
        if (i > 0) {
          const double dt = t - time_of(i - 1);
          energies->input_rows +=
              (0.5 * dt) * (w.jout.tail(ny).array().square() + w.r_previous.array().square()).matrix();
          energies->output += 0.5 * dt * (output + output_previous);
        }
        w.r_previous = w.jout.tail(ny);
        output_previous = output;
      }
    } else if (sampled) {
      // r_k (J's r has no feedthrough from s), then s_k, held to the next instant, then u_k.
      w.ext.head(ny) = w.y;
      w.ext.tail(n).setZero();
      w.jout.noalias() = k.D * w.ext;
      if (nc > 0) w.jout.noalias() += k.C * w.z.segment(nx, nc);
      const SampleInstant at{t, i < samples ? time_of(i + 1) - t : 0.0, w.z(nx + nc)};
      sampled->step(at, w.jout.tail(ny), w.s);
      w.ext.tail(n) = w.s;
      w.u.noalias() = k.D.topRows(n) * w.ext;
      if (nc > 0) w.u.noalias() += k.C.topRows(n) * w.z.segment(nx, nc);
    } else {
      const auto xc = continuous ? Eigen::Ref<const Vector>(w.z.tail(nc)) : Eigen::Ref<const Vector>(w.xc);
      w.u.noalias() = k.D * w.y;
      if (nc > 0) w.u.noalias() += k.C * xc;
    }
    plant.actuate(w.z.head(nx), w.u, w.held);

    const auto q = w.z.head(n);
    const auto qdot = w.z.segment(n, n);
    double squared = 0.0, peak = 0.0;
    for (int j = 0; j < n; ++j) {
      const double e = w.ref_q(j) - q(j);
      squared += e * e;
      peak = std::max(peak, std::abs(e));
    }
    if (options.record) {
      auto row = s.series.row(i);
      row(0) = t;
      row.segment(1, n) = q.transpose();
      row.segment(1 + n, n) = qdot.transpose();
      row.segment(1 + 2 * n, n) = w.ref_q.transpose();
      row.segment(1 + 3 * n, n) = (w.ref_q - q).transpose();
      row.segment(1 + 4 * n, n) = w.held.transpose();
    }
    s.end_time = t;
    // The region.
    if (!w.z.allFinite() || !w.held.allFinite()) {
      s.verdict = SimulationVerdict::kDiverged;
      s.reason = fmt::format("the state or the actuation is not finite at t = {:.6g} s", t);
    } else {
      if (i > 0) s.error_l2 += 0.5 * (t - time_of(i - 1)) * (squared + squared_previous);
      squared_previous = squared;
      s.error_peak = std::max(s.error_peak, peak);
      s.max_speed = std::max(s.max_speed, qdot.norm());
      s.max_torque = std::max(s.max_torque, w.held.cwiseAbs().maxCoeff());
      for (int j = 0; j < n && s.verdict == SimulationVerdict::kStable; ++j) {
        if (std::abs(qdot(j)) > options.speed_limit) {
          s.verdict = SimulationVerdict::kAboveSpeedLimit;
          s.reason = fmt::format("|q'_{}| = {:.6g} > speed limit {} at t = {:.6g} s", j + 1, std::abs(qdot(j)),
                                 options.speed_limit, t);
        } else if (limits && (q(j) < lower(j) || q(j) > upper(j))) {
          s.verdict = SimulationVerdict::kLeftJointLimits;
          s.reason = fmt::format("q_{} = {:.6g} left the joint range [{:.6g}, {:.6g}] at t = {:.6g} s", j + 1, q(j),
                                 lower(j), upper(j), t);
        }
      }
    }
    if (s.verdict != SimulationVerdict::kStable || i == samples) {
      if (options.record) s.series.conservativeResize(i + 1, Eigen::NoChange);
      break;
    }
    // The step to the next sampling instant.
    if (!continuous && nc > 0) {
      w.xc_next.noalias() = k.A * w.xc;
      w.xc_next.noalias() += k.B * w.y;
      w.xc.swap(w.xc_next);
    }
    const IntegrationStatus status =
        plant.integrates_itself()
            ? plant.advance(t, time_of(i + 1), w.z, w.held, s.integrator)
            : w.stepper.integrate(rhs, t, time_of(i + 1), w.z, h, options.integrator, s.integrator);
    if (status != IntegrationStatus::kOk) {
      s.verdict = status == IntegrationStatus::kNonFinite ? SimulationVerdict::kDiverged
                                                          : SimulationVerdict::kIntegrationFailed;
      s.reason = fmt::format("integration from t = {:.6g} s: {}", t, to_string(status));
      if (options.record) s.series.conservativeResize(i + 1, Eigen::NoChange);
      break;
    }
  }
  s.error_l2 = std::sqrt(s.error_l2);
  if (energies) energies->input = energies->input_rows.sum();
  return s;
}

}  // namespace

SimulationSummary simulate(SimulatedPlant& plant, const StateSpace& k, const SinusoidTrajectory& reference,
                           ConstVectorRef x0, const SimulationOptions& options, SimulationWorkspace& w) {
  return run_loop(plant, k, nullptr, nullptr, reference, x0, options, w, nullptr);
}

SimulationSummary simulate_sampled_q(SimulatedPlant& plant, const StateSpace& central, SampledParameter& q,
                                     const SinusoidTrajectory& reference, ConstVectorRef x0,
                                     const SimulationOptions& options, SimulationWorkspace& w) {
  return run_loop(plant, central, &q, nullptr, reference, x0, options, w, nullptr);
}

SimulationSummary simulate_continuous_q(SimulatedPlant& plant, const StateSpace& central, ContinuousParameter& q,
                                        const SinusoidTrajectory& reference, ConstVectorRef x0,
                                        const SimulationOptions& options, SimulationWorkspace& w,
                                        ParameterEnergies* energies) {
  return run_loop(plant, central, nullptr, &q, reference, x0, options, w, energies);
}

}  // namespace dyra
