#pragma once
// The robust stability margin of a config along one of its parameters, as dyra margin and the
// Python module run it: every value is the config changed in memory (Config::with), the file read once.

#include <optional>

#include "dyra/io/config.hpp"
#include "dyra/search/margin.hpp"

namespace dyra {

struct ConfigMarginOptions {
  std::optional<double> from;  // unset: 0 for a bound, a hundredth of the current value otherwise
  std::optional<double> to;    // unset: bracket by doubling, starting from the current value
  MarginOptions search;        // its from, to, initial and seed are set here (seed: the config's)
};

// Throws ConfigError for a range the search does not take or a value the key does not take (the
// message names the key).
MarginSummary find_config_margin(const Config& base, ParameterKey key, const ConfigMarginOptions& options);

}  // namespace dyra
