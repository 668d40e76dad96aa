#include "dyra/io/gamma_source.hpp"

#include <fmt/format.h>

#include "dyra/core/montecarlo.hpp"
#include "dyra/io/input_error.hpp"
#include "dyra/search/certify.hpp"

namespace dyra {

double resolve_gamma(const std::string& source, const DualYoulaModel& model, const Config& config,
                     const std::string& origin) {
  if (source == "upper") {
    const CertifySummary c = certify_upper_bound(model, config.bounds);
    if (c.status != CertifyStatus::kCertified)
      throw ConfigError(fmt::format("{}: {} has no certified gamma_upper (K0 is not certified robustly stabilizing)",
                                    origin, config.path));
    return c.gamma_upper;
  }
  const MonteCarloSummary mc = run_monte_carlo(model, config.bounds, config.monte_carlo);
  if (mc.status != MonteCarloStatus::kFinite)
    throw ConfigError(fmt::format("{}: gamma_hat of {} is inf (a sample destabilizes)", origin, config.path));
  return mc.gamma_hat;
}

}  // namespace dyra
