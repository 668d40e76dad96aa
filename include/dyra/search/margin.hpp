#pragma once
// The robust stability margin along one parameter: bracketing and bisection on the destabilization
// search (b) of refine.hpp, with the Delta that destabilizes at the upper end.

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>

#include "dyra/core/montecarlo.hpp"
#include "dyra/search/refine.hpp"

namespace dyra {

// The robust stability margin along one parameter: the smallest value at which a destabilizing
// Delta is found. The builder maps a parameter value to its model and bounds.
using MarginProblemBuilder = std::function<AnalysisPoint(double value)>;

struct MarginOptions {
  double from = 0.0;
  std::optional<double> to;          // unset: bracket by doubling
  std::optional<double> initial;     // first value doubled (unset: 2 from, or 1)
  double relative_tolerance = 1e-4;  // stop when upper - lower <= relative_tolerance * upper
  int screening_samples = 2000;      // uniform samples whose largest abscissae start each search
  int starts = 32;                   // 6 missed the P560 worst case for some seeds; 32 found it for all
  int max_doublings = 40;
  std::uint64_t seed = 1;
  int threads = 0;
  LocalSearchOptions local;
  // Try to prove the lower end robustly stable with the scaled small-gain test (certify.hpp): when
  // it passes, no Delta in the balls destabilizes there, constant or time-varying.
  bool certify_lower = true;

  bool IsValid(std::string* error) const;
};

enum class MarginStatus {
  kNotRun,
  kBracketed,       // destabilizing at `upper` (witness), none found at `lower`
  kUnstableAtFrom,  // destabilizing already at `from`: the margin is <= from
  kNotFound,        // none found up to `upper` (a search result, not a proof)
};
const char* to_string(MarginStatus status);

struct MarginSummary {
  MarginStatus status = MarginStatus::kNotRun;
  double lower = std::numeric_limits<double>::quiet_NaN();
  double upper = std::numeric_limits<double>::quiet_NaN();
  Matrix witness;  // destabilizing at `upper`
  double witness_abscissa = std::numeric_limits<double>::quiet_NaN();
  UncertaintyBounds witness_bounds;
  // The lower end proven robustly stable (scaled small gain; for time-varying Delta too), and the
  // test's value min_d ||D A T11 D^-1||_inf there (< 1 proves it).
  bool lower_certified = false;
  double lower_certificate_value = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t evaluations = 0;  // abscissa evaluations: screening plus local searches
  int searches = 0;               // parameter values examined
  double seconds = 0.0;
  MarginOptions options;
};

MarginSummary find_stability_margin(const MarginProblemBuilder& build, const MarginOptions& options);

}  // namespace dyra
