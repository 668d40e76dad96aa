#pragma once
// The options of the analyses of a config (gamma, refine, margin, gamma --bracket, controller, table,
// sweep), each listed once as a RequestOptions table that the CLI binds as flags and the Python module
// as keywords; the initializers are the defaults, most of them the library's own option structs'.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dyra/io/config.hpp"
#include "dyra/io/config_margin.hpp"
#include "dyra/io/request_options.hpp"
#include "dyra/search/refine.hpp"

namespace dyra {

// Algorithm 1's run-time options: --samples, --seed, --threads, --reference, --stop-at-first-unstable.
struct SamplingRequest {
  std::optional<std::uint64_t> samples, seed;  // unset: the config's
  int threads = 0;                             // 0: every hardware thread; results do not depend on it
  bool reference = false, stop_at_first_unstable = false;
};
const RequestOptions<SamplingRequest>& sampling_request_options();

// `config` with the request's options set. A count or seed given both here and as an override of the
// config's own key (`overrides`, --set's TABLE.KEY=VALUE) is a ConfigError: neither silently wins.
Config with_sampling(Config config, const SamplingRequest& sampling, const std::vector<std::string>& overrides,
                     OptionSpelling spelling);

// dyra refine: the local searches (RefineOptions' starts and random_starts) and the witness file.
struct RefineRequest {
  RefineOptions options;  // its threads are the sampling request's
  std::string out_delta;
  bool force = false;
};
std::vector<BoundOption> bind_refine_request(RefineRequest& request);

// dyra margin: the axis, its range and the search (ConfigMarginOptions), and the witness file.
struct MarginRequest {
  std::string axis;  // a numeric config key, e.g. uncertainty.alpha_M
  ConfigMarginOptions options;
  std::optional<std::uint64_t> seed;  // of the screening samples (unset: the config's sampling.seed)
  std::string out_delta;
  bool force = false;
};
std::vector<BoundOption> bind_margin_request(MarginRequest& request);
// The axis as a key; a ConfigError naming the option and the keys otherwise.
ParameterKey margin_axis(const MarginRequest& request, OptionSpelling spelling);

}  // namespace dyra
