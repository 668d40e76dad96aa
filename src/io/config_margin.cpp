#include "dyra/io/config_margin.hpp"

#include <fmt/format.h>

#include <string>

namespace dyra {

MarginSummary find_config_margin(const Config& base, ParameterKey key, const ConfigMarginOptions& in) {
  const double current = base.value(key);
  MarginOptions options = in.search;
  options.from = in.from ? *in.from : (is_bound(key) ? 0.0 : current / 100.0);
  options.to = in.to;
  options.initial = !in.to && current > options.from ? std::optional<double>(current) : std::nullopt;
  options.seed = base.monte_carlo.seed;
  std::string error;
  if (!options.IsValid(&error)) throw ConfigError(fmt::format("margin along {}: {}", to_string(key), error));
  if (is_bound(key) && options.from < 0.0)
    throw ConfigError(fmt::format("margin from {}: expected a bound >= 0 for {}", options.from, to_string(key)));
  (void)base.with(key, options.from).make_model();  // a bad value fails here, with its key and what it takes
  return find_stability_margin(
      [&](double value) {
        const Config c = base.with(key, value);
        return AnalysisPoint{c.make_model(), c.bounds};
      },
      options);
}

}  // namespace dyra
