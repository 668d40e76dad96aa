// dyra controller: K(Q) from a config (K0, the plant) and a Q file, ||Q||_inf, and whether K(Q) is in
// the certified set K_R (Theorem 3 with gamma_upper) and in the probabilistic one (gamma_hat).

#include <fmt/format.h>

#include <iostream>

#include "common.hpp"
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
  const QFile& qf = check.q;
  const YoulaParameter& q = qf.q;
  const StateSpace &continuous = check.continuous, &discrete = check.discrete;
  const CertifySummary& cert = check.certificate;
  const MonteCarloSummary& mc = check.monte_carlo;
  const double q_norm = check.q_norm, ts = check.ts, loop_upper = check.loop_norm_upper, loop_hat = check.loop_norm_hat;
  const bool certified = check.certified, certified_for_radii = check.certified_for_radii,
             probabilistic = check.in_probabilistic_set;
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
