#include "dyra/io/study_file.hpp"

#include <fmt/format.h>

#include <cmath>

#include "dyra/io/input_error.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/io/toml_reader.hpp"
#include "io/scenario_table.hpp"

namespace dyra {

StudyFile load_study_file(const std::string& path) {
  return parse_study_file(read_text_file(path, "study config"), path);
}

StudyFile parse_study_file(const std::string& text, const std::string& path) {
  StudyFile f;
  f.text = text;
  f.hash = fnv1a_hex(f.text);
  TomlReader r(f.text, path);
  std::set<std::string> keys = {"study.name",  "study.config",     "study.gamma",
                                "study.seed",  "study.thresholds", "study.runs_per_threshold",
                                "study.order", "study.payload",    "study.v_max"};
  detail::add_scenario_keys(keys);
  r.check_keys(keys);
  f.name = r.string("study.name", path);
  if (const int ch = first_control_character(f.name); ch >= 0)
    throw ConfigError(fmt::format("{}: study.name '{}': a control character (code {}); expected one line", path,
                                  printable(f.name), ch));
  f.config_path = r.string("study.config");
  detail::read_gamma(r, "study.gamma", &f.gamma, &f.gamma_source);
  QStudyOptions& o = f.options;
  const std::int64_t seed = r.integer("study.seed", 1);
  if (seed < 0) r.fail("study.seed", "a whole number >= 0");
  o.seed = static_cast<std::uint64_t>(seed);
  const Vector thresholds = r.numbers("study.thresholds");
  o.thresholds.assign(thresholds.data(), thresholds.data() + thresholds.size());
  const std::int64_t runs = r.integer("study.runs_per_threshold", 50);
  if (runs < 1 || runs > 10000000) r.fail("study.runs_per_threshold", "a whole number from 1 to 1e7");
  o.runs_per_threshold = static_cast<int>(runs);
  const Vector order = r.has("study.order") ? r.numbers("study.order", 2) : Vector(Eigen::Vector2d(1, 10));
  // Checked before the cast: a double outside int's range does not convert.
  for (Index k = 0; k < 2; ++k)
    if (order(k) != std::floor(order(k)) || order(k) < 1.0 || order(k) > 100.0)
      r.fail("study.order", "[min, max] as whole numbers from 1 to 100");
  o.order_min = static_cast<int>(order(0));
  o.order_max = static_cast<int>(order(1));
  const Vector payload = r.has("study.payload") ? r.numbers("study.payload", 2) : Vector(Eigen::Vector2d(0, 0));
  o.payload_min = payload(0);
  o.payload_max = payload(1);
  o.v_max = r.number("study.v_max", 10.0);
  const detail::ScenarioTable scenario = detail::read_scenario_table(r);
  f.model = scenario.model;
  f.estimate = scenario.estimate;
  f.trajectory = scenario.trajectory;
  f.q0 = scenario.q0;
  f.qdot0 = scenario.qdot0;
  f.duration = scenario.duration;
  o.simulation = scenario.simulation;
  f.coulomb_smoothing = scenario.coulomb_smoothing;
  return f;
}

}  // namespace dyra
