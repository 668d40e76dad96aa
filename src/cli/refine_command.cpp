// dyra refine: the worst Delta, with its witness file.

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <iostream>
#include <limits>

#include "common.hpp"
#include "dyra/core/version.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/delta_file.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/search/refine.hpp"

namespace dyra::cli {

namespace {

RefineOptions refine_options(const RefineCliOptions& cli, const GammaOptions& gamma) {
  RefineOptions o;
  o.starts = cli.starts;
  o.random_starts = cli.random_starts;
  o.threads = gamma.threads;
  std::string error;
  if (!o.IsValid(&error)) throw ConfigError(fmt::format("--starts/--random-starts: {}", error));
  return o;
}

}  // namespace

int run_refine(const CommonOptions& common, const GammaOptions& gamma, const RefineCliOptions& cli) {
  check_output_path("--out-delta", cli.out_delta, common.force, {common.config});
  const Config config = load(common, &gamma);
  const RefineOptions options = refine_options(cli, gamma);
  const DualYoulaModel model = config.make_model();
  const RefineSummary r = refine_worst_case(model, config.bounds, config.monte_carlo, options);
  const MonteCarloSummary& mc = r.monte_carlo;
  write_witness(cli.out_delta, r.delta, config,
                r.destabilizing ? "refine: destabilizing Delta"
                                : fmt::format("refine: Delta with ||S||_inf = {:.17g}", r.gamma_lower));
  if (common.json) {
    json j = provenance_json(config);
    j["seed"] = mc.options.seed;
    j["samples"] = mc.samples;
    j["unstable_samples"] = mc.unstable;
    add_reported_fields(j, r);
    j["delta_file"] = cli.out_delta.empty() ? json(nullptr) : json(cli.out_delta);
    j["starts"] = options.starts;
    j["random_starts"] = options.random_starts;
    j["version"] = version();
    std::cout << j.dump() << "\n";
    return 0;
  }
  fmt::print("dyra refine  {}\n", label(config));
  fmt::print("  bounds        {}\n", describe_bounds(model.uncertainty(), config.bounds));
  if (mc.status == MonteCarloStatus::kUnstable) {
    fmt::print("  sampling      gamma_hat = inf: {} of {} samples destabilize (seed {})\n", mc.unstable, mc.samples,
               mc.options.seed);
  } else {
    fmt::print("  sampling      gamma_hat = {:.10g} from {} samples (seed {})\n", r.gamma_mc, mc.samples,
               mc.options.seed);
  }
  fmt::print("  searches      {} L-BFGS ascents from the best samples, {} evaluations\n", r.local_searches,
             r.evaluations);
  if (r.destabilizing) {
    fmt::print("  result        a destabilizing Delta inside the bounds{}: gamma_S = inf, no Q is robustly\n",
               mc.status == MonteCarloStatus::kUnstable ? " (already sampled)" : ", which sampling missed");
    fmt::print("                stabilizing for these bounds\n");
  } else {
    fmt::print("  gamma_lower   {:.10g} at {:.6g} rad/s{}: gamma_S >= gamma_lower for certain (the witness\n",
               r.gamma_lower, r.peak_frequency, r.improved ? "" : " (the best sample; no search improved it)");
    fmt::print("                attains it), so ||Q||_inf < {:.6g} is necessary for this guarantee\n",
               1.0 / r.gamma_lower);
  }
  fmt::print("  max Re(eig)   {:.6g} (largest spectral abscissa of A_bar found; > 0 is unstable)\n", r.max_real_part);
  if (!cli.out_delta.empty()) {
    fmt::print("  witness       {} (check: dyra eval --config {} --delta {})\n", cli.out_delta, config.path,
               cli.out_delta);
  } else {
    fmt::print("  witness       pass --out-delta FILE to save it for dyra eval\n");
  }
  fmt::print("  time          {:.3f} s\n", r.seconds);
  return 0;
}

}  // namespace dyra::cli
