#pragma once
// The gamma a study or design config names by source: "upper", the certified upper bound of dyra
// certify on the config, or "hat", Algorithm 1's Monte-Carlo estimate (not a certificate).

#include <string>

#include "dyra/core/dual_youla.hpp"
#include "dyra/io/config.hpp"

namespace dyra {

// Throws ConfigError, naming `origin` (the study or design file) and `config.path`, when the source
// gives no finite gamma: no certified bound (K0 not certified robustly stabilizing), or a sample
// that destabilizes.
double resolve_gamma(const std::string& source, const DualYoulaModel& model, const Config& config,
                     const std::string& origin);

}  // namespace dyra
