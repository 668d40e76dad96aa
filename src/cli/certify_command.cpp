// dyra certify and dyra gamma --bracket: the deterministic upper bound, and all bounds together.

#include <fmt/format.h>

#include "common.hpp"
#include "dyra/io/analysis_reports.hpp"
#include "dyra/io/analysis_text.hpp"
#include "dyra/search/bracket.hpp"
#include "dyra/search/certify.hpp"

namespace dyra::cli {

int run_certify(const CommonOptions& common) {
  const Config config = load(common, nullptr);
  const DualYoulaModel model = config.make_model();
  const CertifySummary s = certify_upper_bound(model, config.bounds);
  if (common.json)
    print_json(certify_report(model.uncertainty(), s), &config);
  else
    fmt::print("{}", certify_text(config, model.uncertainty(), s));
  return 0;
}

int run_bracket(const CommonOptions& common, const SamplingRequest& sampling) {
  const Config config = load(common, &sampling);
  const DualYoulaModel model = config.make_model();
  BracketOptions options;
  options.monte_carlo = config.monte_carlo;
  options.refine.threads = sampling.threads;
  const BracketSummary b = bracket_gamma(model, config.bounds, options);
  if (common.json)
    print_json(bracket_report(model.uncertainty(), b), &config);
  else
    fmt::print("{}", bracket_text(config, model.uncertainty(), b));
  return 0;
}

}  // namespace dyra::cli
