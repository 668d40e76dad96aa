#include "dyra/search/bracket.hpp"

#include <chrono>
#include <stdexcept>

namespace dyra {

bool BracketOptions::IsValid(std::string* error) const {
  return monte_carlo.IsValid(error) && refine.IsValid(error) && certify.IsValid(error);
}

BracketSummary bracket_gamma(const DualYoulaModel& model, const UncertaintyBounds& bounds,
                             const BracketOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("BracketOptions: " + error);
  const auto start = std::chrono::steady_clock::now();
  BracketSummary s;
  s.refine = refine_worst_case(model, bounds, options.monte_carlo, options.refine);
  s.certify = certify_upper_bound(model, bounds, options.certify);
  const MonteCarloSummary& mc = s.refine.monte_carlo;
  s.gamma_lower = s.refine.gamma_lower;
  s.destabilizing = s.refine.destabilizing;
  s.gamma_hat = mc.gamma_hat;
  s.gamma_upper = s.certify.gamma_upper;
  s.unstable = mc.unstable;
  s.samples_checked = mc.samples_checked;
  s.unstable_fraction = static_cast<double>(mc.unstable) / static_cast<double>(mc.samples_checked);
  const ProportionInterval ci = clopper_pearson(mc.unstable, mc.samples_checked);
  s.unstable_fraction_ci95 = {ci.lower, ci.upper};
  s.q_bound_certified = s.certify.q_bound;
  s.q_bound_probabilistic = mc.q_bound;
  s.q_bound_limit = s.destabilizing ? 0.0 : 1.0 / s.gamma_lower;
  s.sampling_underestimates =
      !s.destabilizing && mc.status == MonteCarloStatus::kFinite && s.gamma_lower > mc.gamma_hat;
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return s;
}

}  // namespace dyra
