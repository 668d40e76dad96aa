#include "dyra/io/analysis_requests.hpp"

#include <fmt/format.h>

#include "dyra/io/input_error.hpp"

namespace dyra {

const RequestOptions<SamplingRequest>& sampling_request_options() {
  using R = SamplingRequest;
  static const RequestOptions<R> options = {
      {{.flag = "--samples",
        .keyword = "samples",
        .help = "explicit sample count (overrides p, delta; default: the config's)",
        .min = 1,
        .max = static_cast<double>(kMaxSamples)},
       &R::samples},
      {{.flag = "--threads",
        .keyword = "threads",
        .help = "worker threads (0: all cores)",
        .min = 0,
        .max = kMaxThreads},
       &R::threads},
      {{.flag = "--seed", .keyword = "seed", .help = "random seed (default: the config's)"}, &R::seed},
      {{.flag = "--reference",
        .keyword = "reference",
        .help = "compute every sample's norm (the exactness reference; same results, slower)"},
       &R::reference},
      {{.flag = "--stop-at-first-unstable",
        .keyword = "stop_at_first_unstable",
        .help = "stop at the first destabilizing sample (gamma_hat = inf is final; unstable fraction not counted)"},
       &R::stop_at_first_unstable},
  };
  return options;
}

Config with_sampling(Config config, const SamplingRequest& sampling, const std::vector<std::string>& overrides,
                     OptionSpelling spelling) {
  SamplingRequest named = sampling;
  const std::vector<BoundOption> bound = bind_options(named, sampling_request_options());
  check_options(bound, spelling);
  const auto overridden = [&](const std::string& key) {
    for (const std::string& o : overrides) {
      const std::string left = o.substr(0, o.find('='));
      const std::size_t end = left.find_last_not_of(' ');
      if (end != std::string::npos && left.substr(0, end + 1) == key) return true;
    }
    return false;
  };
  const auto both = [&](const auto* member, const char* key) {
    return ConfigError(fmt::format("{} and --set {}: give one (both set the sample {})",
                                   option_name(bound, member, spelling), key,
                                   std::string(key) == "sampling.seed" ? "seed" : "count"));
  };
  if (sampling.samples && overridden("sampling.samples")) throw both(&named.samples, "sampling.samples");
  if (sampling.seed && overridden("sampling.seed")) throw both(&named.seed, "sampling.seed");
  if (sampling.samples) config.monte_carlo.samples = *sampling.samples;
  if (sampling.seed) config.monte_carlo.seed = *sampling.seed;
  config.monte_carlo.threads = sampling.threads;
  if (sampling.reference) config.monte_carlo.method = MonteCarloMethod::kReference;
  if (sampling.stop_at_first_unstable) config.monte_carlo.stop_at_first_unstable = true;
  return config;
}

std::vector<BoundOption> bind_refine_request(RefineRequest& request) {
  static const RequestOptions<RefineOptions> search = {
      {{.flag = "--starts",
        .keyword = "starts",
        .help = "local searches from the best samples, per objective",
        .min = 0,
        .max = 1000},
       &RefineOptions::starts},
      {{.flag = "--random-starts",
        .keyword = "random_starts",
        .help = "plus searches from fresh samples",
        .min = 0,
        .max = 1000},
       &RefineOptions::random_starts},
  };
  static const RequestOptions<RefineRequest> files = {
      {{.flag = "--out-delta", .keyword = "out_delta", .help = "write the witness Delta (eval format)"},
       &RefineRequest::out_delta},
      {{.flag = "--force", .keyword = "force", .help = "replace an existing --out-delta file"}, &RefineRequest::force},
  };
  std::vector<BoundOption> bound = bind_options(request.options, search);
  const std::vector<BoundOption> more = bind_options(request, files);
  bound.insert(bound.end(), more.begin(), more.end());
  return bound;
}

std::vector<BoundOption> bind_margin_request(MarginRequest& request) {
  static const RequestOptions<MarginRequest> margin = {
      {{.flag = "--axis", .keyword = "axis", .help = "config key, e.g. uncertainty.alpha_M", .required = true},
       &MarginRequest::axis},
      {{.flag = "--seed", .keyword = "seed", .help = "random seed of the screening samples (default: the config's)"},
       &MarginRequest::seed},
      {{.flag = "--out-delta",
        .keyword = "out_delta",
        .help = "write the witness Delta at the upper end (eval format)"},
       &MarginRequest::out_delta},
      {{.flag = "--force", .keyword = "force", .help = "replace an existing --out-delta file"}, &MarginRequest::force},
  };
  static const RequestOptions<ConfigMarginOptions> range = {
      {{.flag = "--from", .keyword = "from_", .help = "start of the search (default 0 for bounds)"},
       &ConfigMarginOptions::from},
      {{.flag = "--to", .keyword = "to", .help = "end of the search (default: bracket by doubling)"},
       &ConfigMarginOptions::to},
  };
  static const RequestOptions<MarginOptions> search = {
      {{.flag = "--tolerance",
        .keyword = "tolerance",
        .help = "relative width of the final bracket",
        .min = 1e-12,
        .max = 0.5},
       &MarginOptions::relative_tolerance},
      {{.flag = "--screening-samples",
        .keyword = "screening_samples",
        .help = "uniform samples screened per value for search starts",
        .min = 0,
        .max = 100000000},
       &MarginOptions::screening_samples},
      {{.flag = "--starts", .keyword = "starts", .help = "local searches per value", .min = 1, .max = 1000},
       &MarginOptions::starts},
      {{.flag = "--threads",
        .keyword = "threads",
        .help = "worker threads (0: all cores)",
        .min = 0,
        .max = kMaxThreads},
       &MarginOptions::threads},
  };
  std::vector<BoundOption> bound = bind_options(request, margin);
  for (const std::vector<BoundOption>& more :
       {bind_options(request.options.search, search), bind_options(request.options, range)})
    bound.insert(bound.begin() + 1, more.begin(), more.end());
  return bound;
}

ParameterKey margin_axis(const MarginRequest& request, OptionSpelling spelling) {
  MarginRequest named = request;
  const std::vector<BoundOption> bound = bind_margin_request(named);
  check_options(bound, spelling);
  ParameterKey key{};
  if (!from_string(request.axis, &key))
    throw ConfigError(fmt::format("{} '{}': expected a numeric config key, one of {}",
                                  option_name(bound, &named.axis, spelling), request.axis, name_list(ParameterKey{})));
  return key;
}

}  // namespace dyra
