#include "dyra/sample.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dyra {

SampleWorkspace::SampleWorkspace(const DualYoulaModel& model, const HinfOptions& options)
    : dual_youla(model),
      hinf(options),
      delta(model.uncertainty().rows(), model.uncertainty().cols()),
      loop_eigen(model.loop_states()),
      poles(model.states()),
      factor_response(model.plant().states(), model.inputs()),
      resolvent(model.loop_states(), model.loop_states()),
      rhs(model.loop_states(), model.inputs()),
      response(model.outputs(), model.inputs()),
      resolvent_lu(model.loop_states()),
      gram_solver(model.inputs()),
      factor_matrix(model.plant().states(), model.plant().states()),
      factor_rhs(model.plant().states(), model.inputs()),
      factor_lu(model.plant().states()) {
  EigenvalueSolver factor(model.plant().states());
  if (!factor.compute(model.factor_dynamics())) throw std::runtime_error("eigenvalues of A_G did not converge");
  poles.tail(model.plant().states()) = factor.eigenvalues();
  solution.resize(model.loop_states(), model.inputs());
  rhs_real.resize(model.loop_states(), model.inputs());
  rhs_imag.resize(model.loop_states(), model.inputs());
  solution_real.resize(model.loop_states(), model.inputs());
  solution_imag.resize(model.loop_states(), model.inputs());
  response_real.resize(model.outputs(), model.inputs());
  response_imag.resize(model.outputs(), model.inputs());
  factor_real.resize(model.plant().states(), model.inputs());
  factor_imag.resize(model.plant().states(), model.inputs());
}

SampleEvaluation check_sample(const DualYoulaModel& model, ConstMatrixRef delta, SampleWorkspace& ws) {
  SampleEvaluation result;
  result.hinf.options = ws.hinf.options();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (delta.isZero(0.0)) {
    // S(0) = 0 identically: the nominal loop has no uncertainty to pass on.
    result.stable = true;
    result.settled = true;
    result.hinf.status = HinfStatus::kStable;
    result.hinf.value = 0.0;
    result.hinf.peak_frequency = 0.0;
    return result;
  }
  result.assembly = assemble_loop_block(model, delta, ws.dual_youla);
  if (result.assembly != AssemblyStatus::kOk) {
    result.settled = true;
    result.hinf.status = HinfStatus::kUnstable;
    result.hinf.value = kInf;
    return result;
  }
  const Matrix& loop = ws.dual_youla.loop_block;
  const double abscissa = loop.allFinite() && ws.loop_eigen.compute(loop)
                              ? ws.loop_eigen.eigenvalues().real().maxCoeff()
                              : std::numeric_limits<double>::quiet_NaN();
  result.hinf.spectral_abscissa = abscissa;
  if (std::isnan(abscissa)) {
    // A_bar overflowed or its eigenvalues did not converge: stability is undecided. Not stable (the
    // safe side for gamma_hat), but reported as a failure, not as a proof of instability.
    result.settled = true;
    result.hinf.status = HinfStatus::kFailed;
    result.hinf.value = std::numeric_limits<double>::quiet_NaN();
    return result;
  }
  const double margin = ws.hinf.options().stability_margin * loop.norm();
  if (!(abscissa < -margin)) {
    result.settled = true;
    result.hinf.status = std::abs(abscissa) < margin ? HinfStatus::kMarginal : HinfStatus::kUnstable;
    result.hinf.value = kInf;
    return result;
  }
  ws.poles.head(model.loop_states()) = ws.loop_eigen.eigenvalues();
  assemble_system(model, ws.dual_youla);
  result.stable = true;
  return result;
}

SampleEvaluation evaluate_sample(const DualYoulaModel& model, ConstMatrixRef delta, SampleWorkspace& ws) {
  SampleEvaluation result = check_sample(model, delta, ws);
  if (result.settled) return result;
  result.hinf = ws.hinf.norm_of_stable(ws.dual_youla.system, ws.poles);
  return result;
}

double dual_youla_gain(const DualYoulaModel& model, double omega, SampleWorkspace& ws) {
  const Index nl = model.loop_states(), nx = model.plant().states();
  const StateSpace& s = ws.dual_youla.system;
  if (omega != ws.factor_frequency) {
    // (jw I - A_G)^-1 B13 is fixed for a given w; it changes only when the running peak moves.
    ws.factor_matrix.real() = -model.factor_dynamics();
    ws.factor_matrix.imag().setZero();
    ws.factor_matrix.imag().diagonal().setConstant(omega);
    ws.factor_lu.compute(ws.factor_matrix);
    ws.factor_rhs.real() = model.plant().B13;
    ws.factor_rhs.imag().setZero();
    ws.factor_response.noalias() = ws.factor_lu.solve(ws.factor_rhs);
    ws.factor_real = ws.factor_response.real();
    ws.factor_imag = ws.factor_response.imag();
    ws.factor_frequency = omega;
  }
  // Real and imaginary parts separately: every product below is real x real, with no temporaries.
  ws.resolvent.real() = -ws.dual_youla.loop_block;
  ws.resolvent.imag().setZero();
  ws.resolvent.imag().diagonal().setConstant(omega);
  ws.rhs_real = s.B.topRows(nl);
  ws.rhs_real.noalias() += s.A.topRightCorner(nl, nx) * ws.factor_real;
  ws.rhs_imag.noalias() = s.A.topRightCorner(nl, nx) * ws.factor_imag;
  ws.rhs.real() = ws.rhs_real;
  ws.rhs.imag() = ws.rhs_imag;
  ws.resolvent_lu.compute(ws.resolvent);
  ws.solution.noalias() = ws.resolvent_lu.solve(ws.rhs);
  ws.solution_real = ws.solution.real();
  ws.solution_imag = ws.solution.imag();
  ws.response_real = s.D;
  ws.response_real.noalias() += s.C.leftCols(nl) * ws.solution_real;
  ws.response_real.noalias() += s.C.rightCols(nx) * ws.factor_real;
  ws.response_imag.noalias() = s.C.leftCols(nl) * ws.solution_imag;
  ws.response_imag.noalias() += s.C.rightCols(nx) * ws.factor_imag;
  ws.response.real() = ws.response_real;
  ws.response.imag() = ws.response_imag;
  return max_singular_value(ws.response, ws.gram, ws.gram_solver);
}

}  // namespace dyra
