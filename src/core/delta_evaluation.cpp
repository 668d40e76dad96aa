#include "dyra/core/delta_evaluation.hpp"

#include <cmath>
#include <limits>

#include "dyra/core/sample.hpp"

namespace dyra {

DeltaEvaluation evaluate_delta(const DualYoulaModel& model, const UncertaintyBounds& bounds, ConstMatrixRef delta,
                               const HinfOptions& hinf) {
  const UncertaintyStructure& blocks = model.uncertainty();
  check_block_diagonal(blocks, delta);
  check_bounds(blocks, bounds);
  SampleWorkspace ws(model, hinf);
  const SampleEvaluation e = evaluate_sample(model, delta, ws);
  DeltaEvaluation r;
  r.status = e.hinf.status;
  r.stable = e.stable;
  r.well_posed = e.assembly == AssemblyStatus::kOk;
  r.hinf = e.stable || r.undecided() ? e.hinf.value : std::numeric_limits<double>::infinity();
  r.peak_frequency = e.stable ? e.hinf.peak_frequency : std::nan("");
  r.spectral_abscissa = e.hinf.spectral_abscissa;
  r.block_norms = block_norms(blocks, delta);
  constexpr double kSlack = 1e-12;
  for (std::size_t k = 0; k < r.block_norms.size(); ++k)
    r.within_bounds = r.within_bounds && r.block_norms[k] <= bounds.radius[k] * (1 + kSlack);
  return r;
}

}  // namespace dyra
