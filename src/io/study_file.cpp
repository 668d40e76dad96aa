#include "dyra/io/study_file.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "dyra/io/input_error.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/io/toml_reader.hpp"

namespace dyra {

StudyFile load_study_file(const std::string& path) {
  return parse_study_file(read_text_file(path, "study config"), path);
}

StudyFile parse_study_file(const std::string& text, const std::string& path) {
  StudyFile f;
  f.text = text;
  f.hash = fnv1a_hex(f.text);
  TomlReader r(f.text, path);
  r.check_keys({"study.name",
                "study.config",
                "study.gamma",
                "study.seed",
                "study.thresholds",
                "study.runs_per_threshold",
                "study.order",
                "study.payload",
                "study.v_max",
                "scenario.model",
                "scenario.estimate",
                "scenario.trajectory",
                "scenario.q0",
                "scenario.q0_deg",
                "scenario.duration",
                "scenario.ts",
                "scenario.continuous_controller",
                "scenario.speed_limit",
                "scenario.joint_limits",
                "scenario.coulomb_smoothing",
                "scenario.rtol",
                "scenario.atol"});
  f.name = r.string("study.name", path);
  if (const int ch = first_control_character(f.name); ch >= 0)
    throw ConfigError(fmt::format("{}: study.name '{}': a control character (code {}); expected one line", path,
                                  printable(f.name), ch));
  f.config_path = r.string("study.config");
  if (r.has("study.gamma")) {
    try {
      f.gamma = r.number("study.gamma");
      f.gamma_source = "given";
      if (!(f.gamma > 0.0)) r.fail("study.gamma", "a number > 0, \"upper\" or \"hat\"");
    } catch (const ConfigError&) {
      const std::string source = r.string("study.gamma");
      if (source != "upper" && source != "hat") r.fail("study.gamma", "a number > 0, \"upper\" (certify) or \"hat\"");
      f.gamma_source = source;
    }
  } else {
    f.gamma_source = "upper";
  }
  QStudyOptions& o = f.options;
  o.seed = static_cast<std::uint64_t>(r.integer("study.seed", 1));
  const Vector thresholds = r.numbers("study.thresholds");
  o.thresholds.assign(thresholds.data(), thresholds.data() + thresholds.size());
  o.runs_per_threshold = static_cast<int>(r.integer("study.runs_per_threshold", 50));
  const Vector order = r.has("study.order") ? r.numbers("study.order", 2) : Vector(Eigen::Vector2d(1, 10));
  if (order(0) != std::floor(order(0)) || order(1) != std::floor(order(1)))
    r.fail("study.order", "[min, max] as whole numbers");
  o.order_min = static_cast<int>(order(0));
  o.order_max = static_cast<int>(order(1));
  const Vector payload = r.has("study.payload") ? r.numbers("study.payload", 2) : Vector(Eigen::Vector2d(0, 0));
  o.payload_min = payload(0);
  o.payload_max = payload(1);
  o.v_max = r.number("study.v_max", 10.0);
  f.model = r.string("scenario.model");
  f.estimate = r.string("scenario.estimate");
  f.trajectory = r.string("scenario.trajectory");
  if (r.has("scenario.q0") && r.has("scenario.q0_deg")) r.fail("scenario.q0_deg", "only one of q0 and q0_deg");
  if (r.has("scenario.q0")) f.q0 = r.numbers("scenario.q0");
  if (r.has("scenario.q0_deg")) f.q0 = r.numbers("scenario.q0_deg") * (std::numbers::pi / 180.0);
  if (r.has("scenario.duration")) f.duration = r.number("scenario.duration");
  SimulationOptions& s = o.simulation;
  s.ts = r.number("scenario.ts", 0.005);
  s.continuous_controller = r.boolean("scenario.continuous_controller", false);
  s.speed_limit = r.number("scenario.speed_limit", 50.0);
  s.check_joint_limits = r.boolean("scenario.joint_limits", true);
  s.integrator.relative_tolerance = r.number("scenario.rtol", 1e-6);
  s.integrator.absolute_tolerance = r.number("scenario.atol", 1e-8);
  f.coulomb_smoothing = r.number("scenario.coulomb_smoothing", 1e-3);
  return f;
}

}  // namespace dyra
