// dyra simulate: the true robot under its inner loop and the outer loop K(Q) (K0 when no Q is given),
// tracking a task trajectory: a tidy CSV time series, the error norms and a stability verdict.

#include <fmt/format.h>

#include <iostream>

#include "common.hpp"
#include "dyra/io/simulation_setup.hpp"

namespace dyra::cli {

int run_simulate(const CommonOptions& common, const SimulationRequest& request) {
  const Config config = load(common, nullptr);
  const DualYoulaModel model = config.make_model();
  const SimulationRun run = run_simulation_request(config, model, request, OptionSpelling::kFlag);
  if (common.json)
    print_json(simulation_json(config, request, run));
  else
    fmt::print("{}", simulation_text(config, request, run));
  return 0;
}

}  // namespace dyra::cli
