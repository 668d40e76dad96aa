#include "dyra/io/design_file.hpp"

#include <fmt/format.h>

#include <cmath>

#include "dyra/io/input_error.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/io/toml_reader.hpp"
#include "io/scenario_table.hpp"

namespace dyra {

DesignFile load_design_file(const std::string& path) {
  return parse_design_file(read_text_file(path, "design config"), path);
}

namespace {
std::vector<double> list_of(const Vector& v) { return std::vector<double>(v.data(), v.data() + v.size()); }
}  // namespace

DesignFile parse_design_file(const std::string& text, const std::string& path) {
  DesignFile f;
  f.text = text;
  f.hash = fnv1a_hex(f.text);
  TomlReader r(f.text, path);
  std::set<std::string> keys;
  for (const char* key : {"name",
                          "config",
                          "gamma",
                          "rho",
                          "uncertified",
                          "family",
                          "hidden",
                          "filter_pole",
                          "network_inputs",
                          "order",
                          "structure",
                          "method",
                          "budget",
                          "starts",
                          "seed",
                          "poles",
                          "train_payloads",
                          "test_payloads",
                          "train_trajectories",
                          "test_trajectories",
                          "compare_q",
                          "reference_labels",
                          "reference_gammas",
                          "v_max"})
    keys.insert(std::string("design.") + key);
  detail::add_scenario_keys(keys);
  r.check_keys(keys);
  f.name = r.string("design.name", path);
  if (const int ch = first_control_character(f.name); ch >= 0)
    throw ConfigError(fmt::format("{}: design.name '{}': a control character (code {}); expected one line", path,
                                  printable(f.name), ch));
  f.config_path = r.string("design.config");
  detail::read_gamma(r, "design.gamma", &f.gamma, &f.gamma_source);
  if (!r.has("design.rho")) {
    f.rho = {0.95};
  } else {
    try {
      f.rho = {r.number("design.rho")};
    } catch (const ConfigError&) {
      f.rho = list_of(r.numbers("design.rho"));
      if (f.rho.empty()) r.fail("design.rho", "a number > 0 or a non-empty list of them");
    }
  }
  for (double rho : f.rho)
    if (!(rho > 0.0)) r.fail("design.rho", "numbers > 0 (loop norms ||Q||_inf gamma)");
  QDesignOptions& o = f.options;
  o.allow_uncertified = r.boolean("design.uncertified", false);
  QParameterization& p = o.parameterization;
  const std::int64_t order = r.integer("design.order", 1);
  if (order < 0 || order > 20) r.fail("design.order", "a whole number from 0 to 20");
  p.order = static_cast<int>(order);
  const std::string structure = r.string("design.structure", "decentralized");
  if (!from_string(structure, &p.structure)) r.fail("design.structure", name_list(QStructure{}));
  const std::string family = r.string("design.family", "linear");
  if (!from_string(family, &o.family)) r.fail("design.family", name_list(DesignFamily{}));
  const std::int64_t hidden = r.integer("design.hidden", 6);
  if (hidden < 1 || hidden > 256) r.fail("design.hidden", "a number of hidden units from 1 to 256");
  o.network.hidden = static_cast<int>(hidden);
  o.network.filter_pole = r.number("design.filter_pole", 50.0);
  if (!(o.network.filter_pole > 0.0)) r.fail("design.filter_pole", "a pole in rad/s > 0");
  const std::string inputs = r.string("design.network_inputs", "all");
  if (inputs != "all" && inputs != "feedback")
    r.fail("design.network_inputs", "\"all\" (r_fb and r_ff) or \"feedback\" (r_fb)");
  o.network.feedback_only = inputs == "feedback";
  if (o.family == DesignFamily::kNetwork)
    for (const char* key : {"design.order", "design.structure", "design.poles"})
      if (r.has(key))
        r.fail(key, "no linear parameterization with family = \"network\" (hidden, filter_pole, network_inputs)");
  const std::string method = r.string("design.method", "multistart");
  if (!from_string(method, &o.method)) r.fail("design.method", name_list(DesignMethod{}));
  const std::int64_t budget = r.integer("design.budget", 1000), starts = r.integer("design.starts", 4);
  if (budget < 1 || budget > 10000000) r.fail("design.budget", "a number of evaluations from 1 to 1e7");
  if (starts < 1 || starts > budget) r.fail("design.starts", "a whole number from 1 to the budget");
  o.budget = static_cast<int>(budget);
  o.starts = static_cast<int>(starts);
  const std::int64_t seed = r.integer("design.seed", 1);
  if (seed < 0) r.fail("design.seed", "a whole number >= 0");
  o.seed = static_cast<std::uint64_t>(seed);
  if (r.has("design.poles")) {
    const Vector poles = r.numbers("design.poles", 2);
    if (!(poles(0) > 0.0 && poles(0) <= poles(1))) r.fail("design.poles", "[min, max] rad/s with 0 < min <= max");
    p.pole_min = poles(0);
    p.pole_max = poles(1);
  }
  p.gain = 0.0;  // 2 rho / gamma
  o.train_payloads = r.has("design.train_payloads") ? list_of(r.numbers("design.train_payloads")) : std::vector{0.0};
  o.test_payloads = r.has("design.test_payloads") ? list_of(r.numbers("design.test_payloads")) : std::vector{0.0};
  if (r.has("design.train_trajectories")) f.train_trajectories = r.strings("design.train_trajectories");
  if (r.has("design.test_trajectories")) f.test_trajectories = r.strings("design.test_trajectories");
  f.compare_q = r.string("design.compare_q", "");
  o.v_max = r.number("design.v_max", 10.0);
  if (!(o.v_max > 0.0)) r.fail("design.v_max", "a speed > 0 (rad/s)");
  if (r.has("design.reference_labels") || r.has("design.reference_gammas")) {
    f.reference_labels = r.strings("design.reference_labels");
    f.reference_gammas = list_of(r.numbers("design.reference_gammas", static_cast<Index>(f.reference_labels.size())));
    for (double g : f.reference_gammas)
      if (!(g > 0.0)) r.fail("design.reference_gammas", "numbers > 0");
  }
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
