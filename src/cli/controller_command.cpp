// dyra controller: K(Q) from a config (K0, the plant) and a Q file, ||Q||_inf, and whether K(Q) is in
// the certified set K_R (Theorem 3 with gamma_upper) and in the probabilistic one (gamma_hat).

#include <fmt/format.h>

#include <iostream>

#include "common.hpp"
#include "dyra/core/discrete.hpp"
#include "dyra/core/montecarlo.hpp"
#include "dyra/core/version.hpp"
#include "dyra/core/youla_controller.hpp"
#include "dyra/io/q_file.hpp"
#include "dyra/search/certify.hpp"

namespace dyra::cli {

namespace {
json system_json(const StateSpace& k) {
  json j;
  j["A"] = matrix_json(k.A);
  j["B"] = matrix_json(k.B);
  j["C"] = matrix_json(k.C);
  j["D"] = matrix_json(k.D);
  j["states"] = k.states();
  return j;
}
}  // namespace

int run_controller(const CommonOptions& common, const GammaOptions& gamma, const ControllerCliOptions& cli) {
  const Config config = load(common, &gamma);
  const DualYoulaModel model = config.make_model();
  const QFile qf = load_q_file(cli.q, model);
  const YoulaParameter& q = qf.q;
  if (cli.ts && !(std::isfinite(*cli.ts) && *cli.ts > 0.0 && *cli.ts <= kMaxSamplingTime))
    throw ConfigError(fmt::format("--ts {}: expected a sampling time in (0, {}] s", *cli.ts, kMaxSamplingTime));
  const double ts = cli.ts.value_or(q.is_discrete() ? q.ts : 0.0);
  StateSpace continuous, discrete;
  if (!q.is_discrete()) continuous = augmented_controller(model, q);
  if (ts > 0.0) {
    try {
      discrete = discrete_augmented_controller(model, q, ts);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(fmt::format("{}: {}", cli.q, e.what()));
    }
  }
  const double q_norm = parameter_norm(q);
  const CertifySummary cert = certify_upper_bound(model, config.bounds);
  const MonteCarloSummary mc = run_monte_carlo(model, config.bounds, config.monte_carlo);
  const double loop_upper = q_norm * cert.gamma_upper;
  const double loop_hat = q_norm * mc.gamma_hat;
  // Theorem 3 is a continuous-time statement: a discrete Q is reported, not certified.
  const bool certified_for_radii = !q.is_discrete() && cert.status == CertifyStatus::kCertified && loop_upper < 1.0;
  // End to end only when the radii themselves are proven from the robot model.
  const bool certified = certified_for_radii && config.radii_source == "proven";
  const bool probabilistic = mc.status == MonteCarloStatus::kFinite && loop_hat < 1.0;

  if (common.json) {
    json j = provenance_json(config);
    j["q_file"] = qf.path;
    j["q_hash"] = qf.hash;
    j["q_order"] = q.order();
    j["q_discrete"] = q.is_discrete();
    j["q_ts"] = q.is_discrete() ? json(q.ts) : json(nullptr);
    j["q_norm"] = json_number(q_norm);
    j["order"] = q.is_discrete() ? discrete.states() : continuous.states();
    if (!q.is_discrete()) j["realization"] = system_json(continuous);
    if (ts > 0.0) {
      j["discrete_realization"] = system_json(discrete);
      j["ts"] = ts;
    }
    j["gamma_upper"] = json_number(cert.gamma_upper);
    j["loop_norm_upper"] = json_number(loop_upper);
    j["gamma_hat"] = json_number(mc.gamma_hat);
    j["gamma_hat_samples"] = mc.samples;
    j["seed"] = mc.options.seed;
    j["loop_norm_hat"] = json_number(loop_hat);
    j["certified"] = certified;
    j["certified_for_radii"] = certified_for_radii;
    j["in_probabilistic_set"] = probabilistic;
    j["version"] = version();
    std::cout << j.dump() << "\n";
    return 0;
  }
  fmt::print("dyra controller  {}  Q from {}\n", label(config), qf.path);
  fmt::print("  Q             order {}, {}, ||Q||_inf = {:.10g}\n", q.order(),
             q.is_discrete() ? fmt::format("discrete at ts = {} s", q.ts) : std::string("continuous"), q_norm);
  if (!q.is_discrete())
    fmt::print("  K(Q)          {} states (x_a {}, K0 {}, Q {}); inputs y ({}), outputs u ({})\n", continuous.states(),
               model.plant().states(), model.controller().states(), q.order(), continuous.inputs(),
               continuous.outputs());
  if (ts > 0.0)
    fmt::print("  discrete K(Q) {} states at ts = {} s (J on the ZOH-sampled double integrator)\n", discrete.states(),
               ts);
  if (cert.status == CertifyStatus::kCertified)
    fmt::print("  certified     ||Q||_inf gamma_upper = {:.6g} (gamma_upper = {:.10g}): {}\n", loop_upper,
               cert.gamma_upper,
               certified ? std::string("K(Q) is in K_R, robustly stabilizing for certain")
               : certified_for_radii
                   ? fmt::format("K(Q) is in K_R for these radii, which are {}: certified only if they bound the "
                                 "robot's uncertainty (dyra bounds --proven on proves them)",
                                 config.radii_source)
                   : std::string(q.is_discrete() ? "a discrete Q is outside Theorem 3 (continuous time); not certified"
                                                 : "not in the certified set"));
  else
    fmt::print("  certified     no certificate for these bounds (gamma_upper = inf)\n");
  fmt::print("  radii         alpha_M, alpha_Psi {}\n", config.radii_provenance());
  if (mc.status == MonteCarloStatus::kFinite)
    fmt::print("  probabilistic ||Q||_inf gamma_hat = {:.6g} (gamma_hat = {:.10g}, {} samples): {}\n", loop_hat,
               mc.gamma_hat, mc.samples, probabilistic ? "< 1" : ">= 1");
  else
    fmt::print("  probabilistic gamma_hat = inf: a sample destabilizes the loop\n");
  fmt::print("  realization   dyra controller --json prints A, B, C, D\n");
  return 0;
}

}  // namespace dyra::cli
