#include "dyra/io/config_margin.hpp"

#include <fmt/format.h>

#include <cmath>
#include <string>

#include "dyra/core/version.hpp"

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

std::vector<std::string> margin_overrides_at(const Config& base, ParameterKey key, double value) {
  return {fmt::format("{}={:.17g}", to_string(key), key == ParameterKey::kScale ? value * base.bound_scale : value)};
}

ReportValue margin_report(const Config& base, ParameterKey key, const MarginSummary& m, const std::string& delta_file) {
  const bool witness = m.witness.size() > 0;
  std::string sets;
  if (witness)
    for (const std::string& o : margin_overrides_at(base, key, m.upper)) sets += " --set " + o;
  ReportValue r = ReportValue::object();
  r.set("axis", report_value(to_string(key)));
  r.set("from", report_value(m.options.from));
  r.set("to", m.options.to ? report_value(*m.options.to) : ReportValue{});
  r.set("status", report_value(m.status));
  r.set("lower", report_value(m.lower));
  r.set("upper", report_value(m.upper));
  r.set("margin", report_value(m.status == MarginStatus::kBracketed ? m.upper : std::nan("")));
  r.set("relative_tolerance", report_value(m.options.relative_tolerance));
  r.set("witness_abscissa", report_value(m.witness_abscissa));
  r.set("lower_certified", report_value(m.lower_certified));
  r.set("lower_certificate_value", report_value(m.lower_certificate_value));
  r.set("witness", witness ? report_value(m.witness) : ReportValue{});
  r.set("witness_bounds", witness ? report_value(m.witness_bounds.radius) : ReportValue{});
  r.set("eval_overrides", report_value(sets));
  r.set("delta_file", delta_file.empty() || !witness ? ReportValue{} : report_value(delta_file));
  r.set("evaluations", report_value(m.evaluations));
  r.set("searches", report_value(m.searches));
  r.set("seconds", report_value(m.seconds));
  r.set("seed", report_value(m.options.seed));
  r.set("version", report_value(version()));
  return r;
}

}  // namespace dyra
