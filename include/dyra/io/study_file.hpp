#pragma once
// Study configs for dyra qstudy (configs/fig9*.toml): which K0 and gamma, which robot scenario, and
// the random-Q options. Paths inside are relative to the working directory, as on the command line.
//
//   [study]     name, config (a dyra config: K0 and the bounds), gamma = number | "upper" (dyra
//               certify on config, the default) | "hat" (Algorithm 1 on config), seed, thresholds,
//               runs_per_threshold (50), order = [min, max] ([1, 10]), payload = [min, max] kg, v_max (10)
//   [scenario]  model, estimate (as dyra simulate's --estimate), trajectory, q0 or q0_deg (default:
//               the trajectory's q0), qdot0 or qdot0_deg (default 0), duration (default: the trajectory's), ts (0.005),
//               continuous_controller (false), speed_limit (50), joint_limits (true: leaving the model's
//               joint range ends a run), coulomb_smoothing (1e-3),
//               rtol (1e-6), atol (1e-8)

#include <optional>
#include <string>

#include "dyra/robot/q_study.hpp"

namespace dyra {

struct StudyFile {
  std::string name, config_path, gamma_source, model, estimate, trajectory, hash, text;
  double gamma = 0.0;  // when gamma_source is "given"
  QStudyOptions options;
  std::optional<Vector> q0, qdot0;  // rad, rad/s (q0_deg, qdot0_deg in the file)
  std::optional<double> duration;
  double coulomb_smoothing = 1e-3;
};

// Throws ConfigError naming the file, the key and what was expected.
StudyFile load_study_file(const std::string& path);
StudyFile parse_study_file(const std::string& text, const std::string& origin);

}  // namespace dyra
