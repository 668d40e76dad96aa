#pragma once
// dyra controller as one library call: K(Q) from a config (K0, the plant) and a Q file, ||Q||_inf,
// and whether K(Q) is in the certified set K_R (Theorem 3 with gamma_upper) and in the probabilistic
// one (gamma_hat); the CLI and the Python module print the same report.

#include <optional>
#include <string>
#include <vector>

#include "dyra/core/montecarlo.hpp"
#include "dyra/core/report.hpp"
#include "dyra/core/state_space.hpp"
#include "dyra/io/config.hpp"
#include "dyra/io/network_file.hpp"
#include "dyra/io/q_file.hpp"
#include "dyra/io/request_options.hpp"
#include "dyra/search/certify.hpp"

namespace dyra {

struct ControllerRequest {
  std::string q_file;
  // The discrete K(Q)'s sampling time, in (0, kMaxSamplingTime] s; unset: a discrete Q's own, and no
  // discrete K(Q) for a continuous Q.
  std::optional<double> ts;
};
// --q (required) and --ts, as a front end fills them.
std::vector<BoundOption> bind_controller_request(ControllerRequest& request);

struct ControllerCheck {
  QFile q;                             // a linear Q file (empty for a network)
  std::optional<NetworkFile> network;  // a network Q file: q_norm is its recorded gain bound gamma_Q
  double q_norm = 0.0;
  StateSpace continuous;  // K(Q) (a continuous Q)
  StateSpace discrete;    // K(Q) at ts (ts > 0)
  double ts = 0.0;
  CertifySummary certificate;
  MonteCarloSummary monte_carlo;
  double loop_norm_upper = 0.0, loop_norm_hat = 0.0;  // ||Q||_inf gamma_upper and ||Q||_inf gamma_hat
  // K(Q) in K_R for the config's radii (Theorem 3 is continuous-time: never for a discrete Q), and
  // end to end only when the radii themselves are proven from the robot model.
  bool certified_for_radii = false, certified = false;
  bool in_probabilistic_set = false;  // gamma_hat finite and loop_norm_hat < 1
};

// Throws ConfigError naming the Q file or the ts and what was expected.
// Messages name the options as `spelling` spells them.
ControllerCheck check_controller(const Config& config, const DualYoulaModel& model, const ControllerRequest& request,
                                 OptionSpelling spelling = OptionSpelling::kFlag);

// For a network Q file the small-gain argument of docs/learning-inside-the-certified-set.md: certified
// when gamma_Q gamma_upper < 1 (J and the network run in continuous time; no realization, no --ts).
//
// dyra controller --json's keys after the config's provenance: q_file, q_hash, q_kind ("linear" or
// "network"; a network adds `network`: gain_bound, computed_gain, lipschitz, filter_norm), q_order, q_discrete,
// q_ts (null for a continuous Q), q_norm, order, realization (A, B, C, D, states; a continuous Q),
// discrete_realization and ts (when ts > 0), gamma_upper, loop_norm_upper, gamma_hat,
// gamma_hat_samples, seed, loop_norm_hat, certified, certified_for_radii, in_probabilistic_set,
// version.
ReportValue controller_report(const ControllerCheck& check);

}  // namespace dyra
