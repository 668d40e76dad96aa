// dyra refine: the worst Delta, with its witness file.

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <iostream>
#include <limits>

#include "common.hpp"
#include "dyra/core/version.hpp"
#include "dyra/io/analysis_reports.hpp"
#include "dyra/io/analysis_text.hpp"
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
  if (std::string error; !options.IsValid(&error))
    throw ConfigError(fmt::format("--starts/--random-starts: {}", error));
  const DualYoulaModel model = config.make_model();
  const RefineSummary r = refine_worst_case(model, config.bounds, config.monte_carlo, options);
  write_witness(request.out_delta, r.delta, config,
                r.destabilizing ? "refine: destabilizing Delta"
                                : fmt::format("refine: Delta with ||S||_inf = {:.17g}", r.gamma_lower));
  if (common.json) {
    print_json(refine_report(r, options, request.out_delta), &config);
    return 0;
  }
  fmt::print("{}", refine_text(config, model.uncertainty(), r, request.out_delta));
  return 0;
}

}  // namespace dyra::cli
