// dyra controller: K(Q) from a config (K0, the plant) and a Q file, ||Q||_inf, and whether K(Q) is in
// the certified set K_R (Theorem 3 with gamma_upper) and in the probabilistic one (gamma_hat).

#include <fmt/format.h>

#include <iostream>

#include "common.hpp"
#include "dyra/io/analysis_text.hpp"
#include "dyra/io/controller_check.hpp"

namespace dyra::cli {

int run_controller(const CommonOptions& common, const SamplingRequest& sampling, const ControllerRequest& request) {
  const Config config = load(common, &sampling);
  const DualYoulaModel model = config.make_model();
  const ControllerCheck check = check_controller(config, model, request);
  if (common.json) {
    print_json(controller_report(check), &config);
    return 0;
  }
  fmt::print("{}", controller_text(config, model, check));
  return 0;
}

}  // namespace dyra::cli
