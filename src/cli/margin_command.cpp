// dyra margin: the robust stability margin along one parameter, with the witness at its upper end.

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <iostream>
#include <limits>

#include "common.hpp"
#include "dyra/core/version.hpp"
#include "dyra/io/analysis_text.hpp"
#include "dyra/io/config_margin.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/delta_file.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/search/margin.hpp"
#include "dyra/search/refine.hpp"

namespace dyra::cli {

int run_margin(const CommonOptions& common, const MarginRequest& request) {
  const ParameterKey key = margin_axis(request, OptionSpelling::kFlag);
  check_output_path("--out-delta", request.out_delta, request.force, {common.config});
  SamplingRequest sampling;
  sampling.seed = request.seed;
  const Config base = load(common, &sampling);
  const MarginSummary m = find_config_margin(base, key, request.options);
  std::string sets;  // the --set flags that reproduce the upper end
  if (m.witness.size() > 0) {
    std::vector<std::string> all = common.overrides;
    for (const std::string& o : margin_overrides_at(base, key, m.upper)) {
      all.push_back(o);
      sets += " --set " + o;
    }
    // The witness records the config it holds for, so that one is read with its overrides.
    write_witness(request.out_delta, m.witness, load_config(common.config, all),
                  fmt::format("margin: destabilizing Delta at {} = {:.17g}", request.axis, m.upper), sets);
  }
  if (common.json) {
    print_json(margin_report(base, key, m, request.out_delta), &base);
    return 0;
  }
  fmt::print("{}", margin_text(base, request.axis, m, request.out_delta, sets));
  return 0;
}

}  // namespace dyra::cli
