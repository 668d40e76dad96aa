#include "dyra/io/controller_check.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "dyra/core/discrete.hpp"
#include "dyra/core/version.hpp"
#include "dyra/core/youla_controller.hpp"
#include "dyra/io/input_error.hpp"
#include "dyra/io/input_file.hpp"

namespace dyra {

std::vector<BoundOption> bind_controller_request(ControllerRequest& request) {
  static const RequestOptions<ControllerRequest> options = {
      {{.flag = "--q",
        .keyword = "q",
        .help = "Q file (TOML [q] with A, B, C, D; ts for a discrete Q) or a network Q file ([network])",
        .required = true},
       &ControllerRequest::q_file},
      {{.flag = "--ts", .keyword = "ts", .help = "also give the discrete implementation at this sampling time (s)"},
       &ControllerRequest::ts},
  };
  return bind_options(request, options);
}

ControllerCheck check_controller(const Config& config, const DualYoulaModel& model, const ControllerRequest& request,
                                 OptionSpelling spelling) {
  ControllerRequest named = request;
  const std::vector<BoundOption> bound = bind_controller_request(named);
  check_options(bound, spelling);
  ControllerCheck c;
  if (request.ts && !(std::isfinite(*request.ts) && *request.ts > 0.0 && *request.ts <= kMaxSamplingTime))
    throw ConfigError(fmt::format("{} {}: expected a sampling time in (0, {}] s",
                                  option_name(bound, &named.ts, spelling), *request.ts, kMaxSamplingTime));
  const std::string text = read_text_file(request.q_file, "Q file");
  if (is_network_file_text(text, request.q_file)) {
    if (request.ts)
      throw ConfigError(
          fmt::format("{} with the network Q file {}: a network Q runs in continuous time with J; it "
                      "has no discrete implementation",
                      option_name(bound, &named.ts, spelling), request.q_file));
    c.network = parse_network_file(text, request.q_file, model);
    c.q.path = c.network->path;
    c.q.hash = c.network->hash;
    c.q.q = zero_parameter(model);
    c.q_norm = c.network->recorded_bound;
  } else {
    c.q = parse_q_file(text, request.q_file, model);
  }
  const YoulaParameter& q = c.q.q;
  if (c.network) {
    c.certificate = certify_upper_bound(model, config.bounds);
    c.monte_carlo = run_monte_carlo(model, config.bounds, config.monte_carlo);
    c.loop_norm_upper = c.q_norm * c.certificate.gamma_upper;
    c.loop_norm_hat = c.q_norm * c.monte_carlo.gamma_hat;
    c.certified_for_radii = c.certificate.status == CertifyStatus::kCertified && c.loop_norm_upper < 1.0;
    c.certified = c.certified_for_radii && config.radii_source == "proven";
    c.in_probabilistic_set = c.monte_carlo.status == MonteCarloStatus::kFinite && c.loop_norm_hat < 1.0;
    return c;
  }
  c.ts = request.ts.value_or(q.is_discrete() ? q.ts : 0.0);
  if (!q.is_discrete()) c.continuous = augmented_controller(model, q);
  if (c.ts > 0.0) {
    try {
      c.discrete = discrete_augmented_controller(model, q, c.ts);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(fmt::format("{}: {}", request.q_file, e.what()));
    }
  }
  c.q_norm = parameter_norm(q);
  c.certificate = certify_upper_bound(model, config.bounds);
  c.monte_carlo = run_monte_carlo(model, config.bounds, config.monte_carlo);
  c.loop_norm_upper = c.q_norm * c.certificate.gamma_upper;
  c.loop_norm_hat = c.q_norm * c.monte_carlo.gamma_hat;
  c.certified_for_radii =
      !q.is_discrete() && c.certificate.status == CertifyStatus::kCertified && c.loop_norm_upper < 1.0;
  c.certified = c.certified_for_radii && config.radii_source == "proven";
  c.in_probabilistic_set = c.monte_carlo.status == MonteCarloStatus::kFinite && c.loop_norm_hat < 1.0;
  return c;
}

namespace {

ReportValue realization(const StateSpace& k) {
  ReportValue r = ReportValue::object();
  r.set("A", report_value(k.A));
  r.set("B", report_value(k.B));
  r.set("C", report_value(k.C));
  r.set("D", report_value(k.D));
  r.set("states", report_value(k.states()));
  return r;
}

}  // namespace

ReportValue controller_report(const ControllerCheck& c) {
  const YoulaParameter& q = c.q.q;
  ReportValue r = ReportValue::object();
  r.set("q_file", report_value(c.q.path));
  r.set("q_hash", report_value(c.q.hash));
  r.set("q_kind", report_value(std::string(c.network ? "network" : "linear")));
  if (c.network) {
    ReportValue n = ReportValue::object();
    n.set("gain_bound", report_value(c.network->recorded_bound));
    n.set("computed_gain", report_value(c.network->bound.gain));
    n.set("lipschitz", report_value(c.network->bound.lipschitz));
    n.set("filter_norm", report_value(c.network->bound.filter_norm));
    n.set("layers", report_value(static_cast<Index>(c.network->q.layers.size())));
    r.set("network", n);
  }
  r.set("q_order", report_value(c.network ? c.network->q.states() : q.order()));
  r.set("q_discrete", report_value(q.is_discrete()));
  r.set("q_ts", q.is_discrete() ? report_value(q.ts) : ReportValue{});
  r.set("q_norm", report_value(c.q_norm));
  if (!c.network) {
    r.set("order", report_value(q.is_discrete() ? c.discrete.states() : c.continuous.states()));
    if (!q.is_discrete()) r.set("realization", realization(c.continuous));
  }
  if (c.ts > 0.0) {
    r.set("discrete_realization", realization(c.discrete));
    r.set("ts", report_value(c.ts));
  }
  r.set("gamma_upper", report_value(c.certificate.gamma_upper));
  r.set("loop_norm_upper", report_value(c.loop_norm_upper));
  r.set("gamma_hat", report_value(c.monte_carlo.gamma_hat));
  r.set("gamma_hat_samples", report_value(c.monte_carlo.samples));
  r.set("seed", report_value(c.monte_carlo.options.seed));
  r.set("loop_norm_hat", report_value(c.loop_norm_hat));
  r.set("certified", report_value(c.certified));
  r.set("certified_for_radii", report_value(c.certified_for_radii));
  r.set("in_probabilistic_set", report_value(c.in_probabilistic_set));
  r.set("version", report_value(version()));
  return r;
}

}  // namespace dyra
