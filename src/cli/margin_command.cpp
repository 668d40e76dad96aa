// dyra margin: the robust stability margin along one parameter, with the witness at its upper end.

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <iostream>
#include <limits>

#include "common.hpp"
#include "dyra/core/version.hpp"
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
  fmt::print("dyra margin  {} along {}\n", label(base), request.axis);
  switch (m.status) {
    case MarginStatus::kBracketed:
      fmt::print("  margin        {} in [{:.10g}, {:.10g}] (relative width {:.1e})\n", request.axis, m.lower, m.upper,
                 (m.upper - m.lower) / m.upper);
      fmt::print("  upper end     a destabilizing Delta exists at {:.10g} (witness abscissa {:.3e})\n", m.upper,
                 m.witness_abscissa);
      if (m.lower_certified)
        fmt::print(
            "  lower end     robustly stable at {:.10g}, proven: scaled small gain {:.6g} < 1 (time-varying\n"
            "                Delta too), so the margin lies in the bracket for certain\n",
            m.lower, m.lower_certificate_value);
      else
        fmt::print(
            "  lower end     no destabilizing Delta found at {:.10g} (a search result, not a proof: the\n"
            "                scaled small-gain test gives {:.6g} >= 1)\n",
            m.lower, m.lower_certificate_value);
      break;
    case MarginStatus::kUnstableAtFrom:
      fmt::print("  margin        <= {:.10g}: a destabilizing Delta exists already at --from\n", m.upper);
      break;
    case MarginStatus::kNotFound:
      fmt::print("  margin        none found up to {:.10g}: no destabilizing Delta turned up{}\n", m.lower,
                 m.lower_certified ? "; robust stability there is proven (scaled small gain)"
                                   : " (a search result, not a proof of robust stability)");
      break;
    case MarginStatus::kNotRun:
      break;
  }
  if (m.witness.size() > 0 && !request.out_delta.empty()) {
    fmt::print("  witness       {} (check: dyra eval --config {}{} --delta {})\n", request.out_delta, base.path, sets,
               request.out_delta);
  }
  fmt::print("  searches      {} parameter values, {} abscissa evaluations\n", m.searches, m.evaluations);
  fmt::print("  time          {:.3f} s\n", m.seconds);
  return 0;
}

}  // namespace dyra::cli
