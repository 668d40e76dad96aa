#pragma once
// One given Delta checked: its shape and blocks, its block norms against the bounds, and what it
// does to S(Delta). What `dyra eval` and Python's `dyra.eval` report, from one field table.

#include <vector>

#include "dyra/core/dual_youla.hpp"
#include "dyra/core/fields.hpp"
#include "dyra/core/hinf.hpp"
#include "dyra/core/uncertainty.hpp"

namespace dyra {

struct DeltaEvaluation {
  // ||S(Delta)||_inf: inf when unstable; the lower bound reached when undecided.
  double hinf = 0.0;
  double peak_frequency = 0.0;  // NaN unless stable
  bool stable = false;
  bool well_posed = true;  // I - D11 Delta invertible
  HinfStatus status = HinfStatus::kNotRun;
  double spectral_abscissa = 0.0;
  std::vector<double> block_norms;
  // Every block norm within its radius (a relative slack of 1e-12, so a witness written with 17
  // digits still counts).
  bool within_bounds = true;
  bool undecided() const { return status == HinfStatus::kFailed; }  // a failure, not a verdict
};

// Throws std::invalid_argument when Delta has the wrong shape, a non-finite entry or a nonzero
// entry off the blocks (check_block_diagonal), or when bounds has not one radius per block.
DeltaEvaluation evaluate_delta(const DualYoulaModel& model, const UncertaintyBounds& bounds, ConstMatrixRef delta,
                               const HinfOptions& hinf);

template <>
struct FieldTable<DeltaEvaluation> {
  using S = DeltaEvaluation;
  static constexpr auto fields = std::make_tuple(
      field("hinf", &S::hinf, kReported), field("peak_frequency", &S::peak_frequency, kReported),
      field("stable", &S::stable, kReported), field("well_posed", &S::well_posed, kReported),
      field("status", &S::status, kReported), field("spectral_abscissa", &S::spectral_abscissa, kReported),
      field("block_norms", &S::block_norms, kReported), field("within_bounds", &S::within_bounds, kReported));
};

}  // namespace dyra
