// dyra refine: the worst Delta, with its witness file.

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <iostream>
#include <limits>

#include "common.hpp"
#include "dyra/io/analysis_reports.hpp"
#include "dyra/core/version.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/delta_file.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/search/refine.hpp"

namespace dyra::cli {


int run_refine(const CommonOptions& common, const SamplingRequest& sampling, const RefineRequest& request) {
  check_output_path("--out-delta", request.out_delta, request.force, {common.config});
  const Config config = load(common, &sampling);
  RefineOptions options = request.options;
  options.threads = sampling.threads;
  if (std::string error; !options.IsValid(&error)) throw ConfigError(fmt::format("--starts/--random-starts: {}", error));
  const DualYoulaModel model = config.make_model();
  const RefineSummary r = refine_worst_case(model, config.bounds, config.monte_carlo, options);
  const MonteCarloSummary& mc = r.monte_carlo;
  write_witness(request.out_delta, r.delta, config,
                r.destabilizing ? "refine: destabilizing Delta"
                                : fmt::format("refine: Delta with ||S||_inf = {:.17g}", r.gamma_lower));
  if (common.json) {
    print_json(refine_report(r, options, request.out_delta), &config);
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
  if (!request.out_delta.empty()) {
    fmt::print("  witness       {} (check: dyra eval --config {} --delta {})\n", request.out_delta, config.path,
               request.out_delta);
  } else {
    fmt::print("  witness       pass --out-delta FILE to save it for dyra eval\n");
  }
  fmt::print("  time          {:.3f} s\n", r.seconds);
  return 0;
}

}  // namespace dyra::cli
