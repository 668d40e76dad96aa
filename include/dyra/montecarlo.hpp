#pragma once
// Algorithm 1: gamma_hat = max over n_S uniform samples Delta of ||S(Delta)||_inf.

#include <cstdint>
#include <limits>
#include <string>

#include "dyra/dual_youla.hpp"
#include "dyra/hinf.hpp"
#include "dyra/sampling.hpp"

namespace dyra {

// n_S = ceil(ln(1/delta) / ln(1/p)) of Proposition 5, with ln(1/p) = -log1p(-(1 - p)).
// Throws std::invalid_argument unless 0 < p < 1 and 0 < delta < 1.
std::uint64_t required_samples(double p, double delta);

struct MonteCarloOptions {
  double p = 0.9999;          // probability level
  double delta = 1e-4;        // confidence 1 - delta
  std::uint64_t samples = 0;  // explicit sample count; 0 means n_S from (p, delta)
  std::uint64_t seed = 1;
  int threads = 0;  // 0 means every hardware thread
  HinfOptions hinf;

  bool IsValid(std::string* error) const;
  std::uint64_t sample_count() const { return samples > 0 ? samples : required_samples(p, delta); }
};

enum class MonteCarloStatus {
  kNotRun,
  kFinite,    // every sample stable: gamma_hat is finite
  kUnstable,  // at least one sample destabilizes (or is ill posed): gamma_hat = inf
};
const char* to_string(MonteCarloStatus status);

struct MonteCarloSummary {
  MonteCarloStatus status = MonteCarloStatus::kNotRun;
  double gamma_hat = std::numeric_limits<double>::quiet_NaN();
  double q_bound = std::numeric_limits<double>::quiet_NaN();  // 1/gamma_hat (Theorem 3), 0 if inf
  double peak_frequency = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t samples = 0;
  std::uint64_t unstable = 0;     // samples with unstable S(Delta), ill-posed ones included
  std::uint64_t ill_posed = 0;    // samples where I - Delta M is singular
  std::uint64_t failed = 0;       // norms that did not converge (their lower bound is used)
  std::uint64_t worst_index = 0;  // the largest norm's sample, or the first unstable one
  Matrix worst_delta;
  double seconds = 0.0;
  int threads = 0;
  UncertaintyBounds bounds;
  MonteCarloOptions options;  // the options actually used
};

// What one Delta does: stability first (on A_bar alone), then the norm.
struct SampleEvaluation {
  bool stable = false;
  AssemblyStatus assembly = AssemblyStatus::kOk;
  HinfSummary hinf;
};

// Per-thread state for evaluating samples; sized once.
struct SampleWorkspace {
  SampleWorkspace(const DualYoulaModel& model, const HinfOptions& options);

  DualYoulaWorkspace dual_youla;
  HinfSolver hinf;
  SamplerWorkspace sampler;
  Matrix delta;
};

SampleEvaluation evaluate_sample(const DualYoulaModel& model, ConstMatrixRef delta, SampleWorkspace& workspace);

MonteCarloSummary run_monte_carlo(const DualYoulaModel& model, const UncertaintyBounds& bounds,
                                  const MonteCarloOptions& options);

}  // namespace dyra
