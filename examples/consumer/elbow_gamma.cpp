// gamma_hat of Algorithm 1 for the planar elbow of the paper's section 5.1 (inner loop AID of Table
// C1, PD gains (43)), built in code: no config file, only dyra::core.
//   elbow_gamma [samples]      prints gamma_hat, the status and the worst sample
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "dyra/core/controller.hpp"
#include "dyra/core/dual_youla.hpp"
#include "dyra/core/montecarlo.hpp"
#include "dyra/core/plant.hpp"
#include "dyra/core/version.hpp"

int main(int argc, char** argv) {
  try {
    dyra::PlantOptions plant;
    plant.dof = 2;
    plant.structure = dyra::Structure::kRevolute;
    dyra::PdGains gains;
    gains.Kp = dyra::Vector::Constant(2, 1000.0);
    gains.Kd = dyra::Vector::Constant(2, 63.3);
    gains.Kff = dyra::Vector::Zero(2);
    const dyra::DualYoulaModel model(dyra::make_manipulator_plant(plant), dyra::make_pd(gains));

    dyra::UncertaintyBounds bounds;
    bounds.alpha_M() = 0.2523;
    bounds.alpha_Psi() = 9.092;
    dyra::MonteCarloOptions options;
    options.seed = 1;
    if (argc > 1) options.samples = std::strtoull(argv[1], nullptr, 10);
    const dyra::MonteCarloSummary summary = dyra::run_monte_carlo(model, bounds, options);
    std::printf("dyra %s\n", dyra::version());
    std::printf("gamma_hat %.17g\n", summary.gamma_hat);
    std::printf("status %s\n", dyra::to_string(summary.status));
    std::printf("worst_sample %llu\n", static_cast<unsigned long long>(summary.worst_index));
    return summary.status == dyra::MonteCarloStatus::kNotRun ? 1 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "elbow_gamma: %s\n", e.what());
    return 2;
  }
}
