#pragma once
// gamma_S bracketed, with what each bound guarantees: worst-case refinement's witness below
// (gamma_S >= gamma_lower for certain), Algorithm 1's gamma_hat (probabilistic), the certified
// upper bound above (gamma_S <= gamma_upper, constant or time-varying Delta), and the admissible
// ||Q||_inf that each gives through Theorem 3.

#include <array>
#include <cstdint>
#include <limits>
#include <string>

#include "dyra/core/dual_youla.hpp"
#include "dyra/core/fields.hpp"
#include "dyra/core/montecarlo.hpp"
#include "dyra/core/sampling.hpp"
#include "dyra/search/certify.hpp"
#include "dyra/search/refine.hpp"

namespace dyra {

struct BracketOptions {
  MonteCarloOptions monte_carlo;  // Algorithm 1, which also seeds the refinement
  RefineOptions refine;
  CertifyOptions certify;

  bool IsValid(std::string* error) const;
};

struct BracketSummary {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double gamma_lower = kNaN;  // +inf when a destabilizing Delta was found
  bool destabilizing = false;
  double gamma_hat = kNaN;    // Algorithm 1
  double gamma_upper = kNaN;  // +inf when no certificate exists
  std::uint64_t unstable = 0, samples_checked = 0;
  double unstable_fraction = kNaN;
  std::array<double, 2> unstable_fraction_ci95{kNaN, kNaN};  // Clopper-Pearson, two-sided
  double q_bound_certified = kNaN;                           // 1/gamma_upper (0 when none): certain
  double q_bound_probabilistic = kNaN;                       // 1/gamma_hat: only in Algorithm 1's (p, delta) sense
  double q_bound_limit = kNaN;                               // 1/gamma_lower: Theorem 3 never certifies more
  // gamma_hat < gamma_lower: the sampled maximum missed the worst case, so the probabilistic
  // ||Q|| bound is too large.
  bool sampling_underestimates = false;
  double seconds = 0.0;
  RefineSummary refine;  // refine.monte_carlo is Algorithm 1's run
  CertifySummary certify;
};

BracketSummary bracket_gamma(const DualYoulaModel& model, const UncertaintyBounds& bounds,
                             const BracketOptions& options);

template <>
struct FieldTable<BracketSummary> {
  using S = BracketSummary;
  static constexpr unsigned kResult = kCompared | kReported;
  static constexpr auto fields = std::make_tuple(
      field("gamma_lower", &S::gamma_lower, kResult), field("destabilizing", &S::destabilizing, kResult),
      field("gamma_hat", &S::gamma_hat, kResult), field("gamma_upper", &S::gamma_upper, kResult),
      field("unstable", &S::unstable, kResult), field("samples_checked", &S::samples_checked, kResult),
      field("unstable_fraction", &S::unstable_fraction, kResult),
      field("unstable_fraction_ci95", &S::unstable_fraction_ci95, kResult),
      field("q_bound_certified", &S::q_bound_certified, kResult),
      field("q_bound_probabilistic", &S::q_bound_probabilistic, kResult),
      field("q_bound_limit", &S::q_bound_limit, kResult),
      field("sampling_underestimates", &S::sampling_underestimates, kResult));
};

}  // namespace dyra
