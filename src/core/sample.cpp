#include "dyra/core/sample.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace dyra {

SampleWorkspace::SampleWorkspace(const DualYoulaModel& model, const HinfOptions& options)
    : dual_youla(model),
      hinf(options),
      delta(model.uncertainty().rows(), model.uncertainty().cols()),
      loop_eigen(model.loop_states()),
      poles(model.states()) {
  EigenvalueSolver factor(model.plant().states());
  if (!factor.compute(model.factor_dynamics())) throw std::runtime_error("eigenvalues of A_G did not converge");
  poles.tail(model.plant().states()) = factor.eigenvalues();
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

}  // namespace dyra
