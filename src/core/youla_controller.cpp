#include "dyra/core/youla_controller.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "dyra/core/discrete.hpp"
#include "dyra/core/hinf.hpp"

namespace dyra {

namespace {

// The central system's matrices in one time domain (continuous, or sampled by ZOH).
struct CentralParts {
  Matrix factor_a, factor_b;  // A11 + B13 F_G and B13 (or their sampled counterparts)
  Matrix ak, bk, ck, dk;      // K0
};

StateSpace close_with_q(const DualYoulaModel& model, const CentralParts& p, const StateSpace& q) {
  const GeneralizedPlant& plant = model.plant();
  const Matrix& C31 = plant.C31;
  const Matrix& FG = model.gains().FG;
  const Matrix& FK = model.gains().FK;
  const Index na = plant.states(), nk = p.ak.rows(), nq = q.states();
  const Index ny = plant.measurements(), nu = plant.controls();
  const Index n = na + nk + nq;
  // r = y + Rx X with X = (x_a, x_K, x_Q); s = D_Q y + Sx X.
  Matrix Rx = Matrix::Zero(ny, n);
  Rx.leftCols(na) = -C31;
  if (nk > 0) Rx.middleCols(na, nk) = -FK;
  Matrix Sx = q.D * Rx;
  if (nq > 0) Sx.rightCols(nq) += q.C;

  StateSpace k;
  k.A = Matrix::Zero(n, n);
  k.A.topLeftCorner(na, na) = p.factor_a;
  k.A.topRows(na) += p.factor_b * Sx;
  if (nk > 0) {
    k.A.block(na, 0, nk, na) = -p.bk * C31;
    k.A.block(na, na, nk, nk) = p.ak;
  }
  if (nq > 0) {
    k.A.block(na + nk, na + nk, nq, nq) = q.A;
    k.A.bottomRows(nq) += q.B * Rx;
  }
  k.B = Matrix::Zero(n, ny);
  k.B.topRows(na) = p.factor_b * q.D;
  if (nk > 0) k.B.middleRows(na, nk) = p.bk;
  if (nq > 0) k.B.bottomRows(nq) = q.B;
  k.C = Matrix::Zero(nu, n);
  k.C.leftCols(na) = FG - p.dk * C31;
  if (nk > 0) k.C.middleCols(na, nk) = p.ck;
  k.C += Sx;
  k.D = p.dk + q.D;
  return k;
}

}  // namespace

bool YoulaParameter::IsValid(const DualYoulaModel& model, std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  const Index ny = model.outputs(), nu = model.inputs(), nq = system.states();
  if (!std::isfinite(ts) || ts < 0.0) return fail(fmt::format("ts = {}: expected a sampling time > 0 (or none)", ts));
  const auto shape = [&](const char* name, const Matrix& m, Index rows, Index cols) -> bool {
    if (m.rows() != rows || m.cols() != cols)
      return fail(fmt::format("{} is {}x{}; expected {}x{} (Q maps r, {} entries, to s, {} entries, with {} states)",
                              name, m.rows(), m.cols(), rows, cols, ny, nu, nq));
    if (!m.allFinite()) return fail(fmt::format("{} has a non-finite entry", name));
    return true;
  };
  if (system.A.rows() != system.A.cols())
    return fail(fmt::format("A is {}x{}; expected a square matrix", system.A.rows(), system.A.cols()));
  if (!shape("A", system.A, nq, nq) || !shape("B", system.B, nq, ny) || !shape("C", system.C, nu, nq) ||
      !shape("D", system.D, nu, ny))
    return false;
  if (nq == 0) return true;
  if (is_discrete()) {
    const double rho = spectral_radius(system.A);
    if (!(rho < 1.0 - 1e-10))
      return fail(
          fmt::format("Q is not stable: spectral radius of A is {:.10g}; expected < 1 (discrete, ts = {})", rho, ts));
  } else {
    double abscissa = 0.0;
    if (!is_hurwitz(system.A, kNominalStabilityMargin, &abscissa))
      return fail(fmt::format("Q is not stable (continuous): {}",
                              hurwitz_failure(system.A, kNominalStabilityMargin, abscissa)));
  }
  return true;
}

YoulaParameter zero_parameter(const DualYoulaModel& model) {
  YoulaParameter q;
  q.system = StateSpace(Matrix(0, 0), Matrix(0, model.outputs()), Matrix(model.inputs(), 0),
                        Matrix::Zero(model.inputs(), model.outputs()));
  return q;
}

StateSpace augmented_controller(const DualYoulaModel& model, const YoulaParameter& q) {
  std::string error;
  if (!q.IsValid(model, &error)) throw std::invalid_argument("Q: " + error);
  if (q.is_discrete())
    throw std::invalid_argument(fmt::format("Q: a discrete-time Q (ts = {}) has no continuous K(Q)", q.ts));
  const GeneralizedPlant& plant = model.plant();
  const Controller& k0 = model.controller();
  CentralParts p;
  p.factor_a = model.factor_dynamics();
  p.factor_b = plant.B13;
  p.ak = k0.A;
  p.bk = k0.B;
  p.ck = k0.C;
  p.dk = k0.D;
  return close_with_q(model, p, q.system);
}

StateSpace central_system(const DualYoulaModel& model) {
  const GeneralizedPlant& plant = model.plant();
  const Controller& k0 = model.controller();
  const Matrix& C31 = plant.C31;
  const Index na = plant.states(), nk = k0.states(), ny = plant.measurements(), nu = plant.controls();
  StateSpace j;
  j.A = Matrix::Zero(na + nk, na + nk);
  j.A.topLeftCorner(na, na) = model.factor_dynamics();
  j.B = Matrix::Zero(na + nk, ny + nu);
  j.B.topRightCorner(na, nu) = plant.B13;
  j.C = Matrix::Zero(nu + ny, na + nk);
  j.C.topLeftCorner(nu, na) = model.gains().FG - k0.D * C31;
  j.C.bottomLeftCorner(ny, na) = -C31;
  j.D = Matrix::Zero(nu + ny, ny + nu);
  j.D.topLeftCorner(nu, ny) = k0.D;
  j.D.topRightCorner(nu, nu).setIdentity();
  j.D.bottomLeftCorner(ny, ny).setIdentity();
  if (nk > 0) {
    j.A.block(na, 0, nk, na) = -k0.B * C31;
    j.A.bottomRightCorner(nk, nk) = k0.A;
    j.B.bottomLeftCorner(nk, ny) = k0.B;
    j.C.block(0, na, nu, nk) = k0.C;
    j.C.bottomRightCorner(ny, nk) = -model.gains().FK;
  }
  return j;
}

StateSpace discrete_augmented_controller(const DualYoulaModel& model, const YoulaParameter& q, double ts) {
  if (!(std::isfinite(ts) && ts > 0.0))
    throw std::invalid_argument(fmt::format("sampling time ts = {}: expected a number > 0", ts));
  std::string error;
  if (!q.IsValid(model, &error)) throw std::invalid_argument("Q: " + error);
  if (q.is_discrete() && std::abs(q.ts - ts) > 1e-12 * ts)
    throw std::invalid_argument(
        fmt::format("Q: a discrete Q at ts = {} cannot run at the controller's ts = {}", q.ts, ts));
  const GeneralizedPlant& plant = model.plant();
  const Controller& k0 = model.controller();
  const StabilizingGains& gains = model.gains();
  const Index na = plant.states(), nk = k0.states(), ny = plant.measurements();

  const StateSpace sampled_plant = zoh_discretize(
      StateSpace(plant.A11, plant.B13, Matrix::Identity(na, na), Matrix::Zero(na, plant.controls())), ts);
  CentralParts p;
  p.factor_a = sampled_plant.A + sampled_plant.B * gains.FG;
  p.factor_b = sampled_plant.B;
  if (nk > 0) {
    const StateSpace sampled_k0 = zoh_discretize(StateSpace(k0.A, k0.B, k0.C, k0.D), ts);
    p.ak = sampled_k0.A;
    p.bk = sampled_k0.B;
  } else {
    p.ak = Matrix(0, 0);
    p.bk = Matrix(0, ny);
  }
  p.ck = k0.C;
  p.dk = k0.D;
  auto require_stable = [&](const Matrix& a, const char* what) {
    const double rho = spectral_radius(a);
    if (!(rho < 1.0 - 1e-10))
      throw std::invalid_argument(fmt::format(
          "at ts = {} s the sampled {} is not stable (spectral radius {:.10g}); choose a shorter ts", ts, what, rho));
  };
  require_stable(p.factor_a, "factor dynamics A11 + B13 F_G");
  if (nk > 0) require_stable(p.ak + p.bk * gains.FK, "controller factor A_K + B_K F_K");
  // The sampled nominal loop: x[k+1] = Phi x + Gamma u, u = D_K C31 x + C_K x_K, x_K[k+1] = A_Kd x_K + B_Kd C31 x.
  Matrix loop = Matrix::Zero(na + nk, na + nk);
  loop.topLeftCorner(na, na) = sampled_plant.A + sampled_plant.B * k0.D * plant.C31;
  if (nk > 0) {
    loop.topRightCorner(na, nk) = sampled_plant.B * k0.C;
    loop.bottomLeftCorner(nk, na) = p.bk * plant.C31;
    loop.bottomRightCorner(nk, nk) = p.ak;
  }
  require_stable(loop, "nominal loop (K0 on the double integrator)");

  const StateSpace qd = q.is_discrete() || q.order() == 0 ? q.system : zoh_discretize(q.system, ts);
  return close_with_q(model, p, qd);
}

StateSpace implemented_controller(const DualYoulaModel& model, const YoulaParameter& q, bool continuous, double ts) {
  return continuous ? augmented_controller(model, q) : discrete_augmented_controller(model, q, ts);
}

double parameter_norm(const YoulaParameter& q) {
  HinfOptions options;
  options.tolerance = 1e-10;
  if (q.order() == 0) return max_singular_value(q.system.D);
  const HinfSummary s = q.is_discrete() ? discrete_hinf_norm(q.system, options) : hinf_norm(q.system, options);
  return s.value;
}

}  // namespace dyra
