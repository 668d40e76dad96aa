#pragma once
// The robust stability margin of a config along one of its parameters, as dyra margin and the
// Python module run it: every value is the config changed in memory (Config::with), the file read once.

#include <optional>
#include <string>
#include <vector>

#include "dyra/core/report.hpp"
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

// The KEY=VALUE overrides that give `base` at `value` of the axis (a scale is relative to the base's
// bounds, which may carry a scale already), for the witness file and dyra eval.
std::vector<std::string> margin_overrides_at(const Config& base, ParameterKey key, double value);

// dyra margin --json's keys after the config's provenance: axis, from, to, status, lower, upper,
// margin (the upper end when bracketed, else NaN), relative_tolerance, witness_abscissa,
// lower_certified, lower_certificate_value, witness and witness_bounds (null without a witness),
// eval_overrides (the --set flags that reproduce the upper end), delta_file (null when none was
// written), evaluations, searches, seconds, seed, version.
ReportValue margin_report(const Config& base, ParameterKey key, const MarginSummary& m, const std::string& delta_file);

}  // namespace dyra
