#pragma once
// Design configs for dyra design (configs/design_*.toml): which K0 and gamma, the robot scenario, the
// parameterization of Q and the search. Paths inside are relative to the working directory.
//
//   [design]    name, config (a dyra config: K0 and the bounds), gamma = "upper" (dyra certify on
//               config, the default) | "hat" (Algorithm 1; not a certificate, said in the output) |
//               a number, rho = a number or a list (one design each: a Pareto study; 0.95),
//               uncertified (false: rho >= 1 is an error), order (1), structure ("decentralized" |
//               "full"), method ("multistart" | "global"), budget (evaluations, 1000), starts (4),
//               seed (1), poles = [min, max] rad/s ([0.5, 200]), train_payloads, test_payloads (kg;
//               default [0]), train_trajectories and test_trajectories (trajectory files; default:
//               the scenario's trajectory for both),
//               v_max (10 rad/s: the bounds' speed limit; faster held-out runs are counted),
//               compare_q (a Q file run as it is on the test payloads, e.g. Figure 9's best random Q),
//               reference_labels and reference_gammas (other gammas drawn on the Pareto plot),
//               family ("linear", the default, or "network": a network Q with its gain bound,
//               network_family.hpp, with hidden (6 tanh units), filter_pole (50 rad/s) and
//               network_inputs ("all" | "feedback") instead of order, structure and poles)
//   [scenario]  as in a study config (study_file.hpp)

#include <optional>
#include <string>
#include <vector>

#include "dyra/robot/q_design.hpp"

namespace dyra {

struct DesignFile {
  std::string name, config_path, gamma_source, model, estimate, trajectory, compare_q, hash, text;
  double gamma = 0.0;  // when gamma_source is "given"
  std::vector<double> rho;
  QDesignOptions options;           // everything but gamma, rho and the comparison Q
  std::optional<Vector> q0, qdot0;  // rad, rad/s (q0_deg, qdot0_deg in the file)
  std::optional<double> duration;
  double coulomb_smoothing = 1e-3;
  std::vector<std::string> train_trajectories, test_trajectories;
  std::vector<std::string> reference_labels;
  std::vector<double> reference_gammas;
};

// Throws ConfigError naming the file, the key and what was expected.
DesignFile load_design_file(const std::string& path);
DesignFile parse_design_file(const std::string& text, const std::string& origin);

}  // namespace dyra
