#pragma once
// What the dyra subcommands share: common options, config loading with the sampling flags, and
// JSON number formatting.

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "dyra/io/config.hpp"
#include "dyra/io/delta_file.hpp"
#include "dyra/io/design_setup.hpp"
#include "dyra/io/robot_file.hpp"
#include "dyra/montecarlo.hpp"
#include "dyra/version.hpp"

namespace dyra::cli {

using nlohmann::json;

inline constexpr int kExitUsage = 2;

// Numbers in JSON: finite as numbers, infinities as the string "inf", NaN as null.
inline json json_number(double value) {
  if (std::isnan(value)) return nullptr;
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return value;
}

template <class S>
void add_reported_fields(json& j, const S& s);

// A described field's JSON value: numbers (inf and NaN as json_number writes them), counts, flags,
// enums by name, vectors as lists, matrices as lists of rows, described structs as objects.
template <class T>
json json_value(const T& value) {
  if constexpr (std::is_floating_point_v<T>) {
    return json_number(value);
  } else if constexpr (std::is_enum_v<T>) {
    return to_string(value);  // found by ADL where the enum is declared
  } else if constexpr (std::is_same_v<T, dyra::Vector>) {
    json list = json::array();
    for (dyra::Index i = 0; i < value.size(); ++i) list.push_back(json_number(value(i)));
    return list;
  } else if constexpr (std::is_same_v<T, dyra::Matrix>) {
    json rows = json::array();
    for (dyra::Index i = 0; i < value.rows(); ++i) {
      json row = json::array();
      for (dyra::Index k = 0; k < value.cols(); ++k) row.push_back(json_number(value(i, k)));
      rows.push_back(row);
    }
    return rows;
  } else if constexpr (requires { dyra::FieldTable<T>::fields; }) {
    json j = json::object();
    add_reported_fields(j, value);
    return j;
  } else if constexpr (requires {
                         value.begin();
                         value.size();
                       } &&
                       !std::is_same_v<T, std::string>) {
    json list = json::array();
    for (const auto& each : value) list.push_back(json_value(each));
    return list;
  } else {
    return value;
  }
}

// Writes every reported field of `s` (its FieldTable) into `j` under its name; an inlined struct's
// fields go into `j` itself.
template <class S>
void add_reported_fields(json& j, const S& s) {
  dyra::for_each_field<S>([&](const auto& f) {
    using T = typename std::decay_t<decltype(f)>::Type;
    if (!(f.roles & dyra::kReported)) return;
    if constexpr (requires { dyra::FieldTable<T>::fields; }) {
      if (f.roles & dyra::kInlined) {
        add_reported_fields(j, s.*f.member);
        return;
      }
    }
    j[std::string(f.name)] = json_value(s.*f.member);
  });
}

struct CommonOptions {
  std::string config;
  std::vector<std::string> overrides;
  bool json = false;
  bool force = false;  // replace existing output files (never the command's inputs)
};

struct GammaOptions {
  std::optional<std::uint64_t> samples, seed;
  int threads = 0;
  bool reference = false;
  bool stop_at_first_unstable = false;
  std::string worst_delta;
};

inline Config load(const CommonOptions& common, const GammaOptions* gamma) {
  Config config = load_config(common.config, common.overrides);
  if (gamma) {
    if (gamma->samples) config.monte_carlo.samples = *gamma->samples;
    if (gamma->seed) config.monte_carlo.seed = *gamma->seed;
    config.monte_carlo.threads = gamma->threads;
    if (gamma->reference) config.monte_carlo.method = MonteCarloMethod::kReference;
    if (gamma->stop_at_first_unstable) config.monte_carlo.stop_at_first_unstable = true;
  }
  return config;
}

inline std::string label(const Config& config) { return config.name.empty() ? config.path : config.name; }

// What every JSON output starts with: the config that produced it and its bounds.
inline json provenance_json(const Config& config) {
  json j;
  j["config"] = config.path;
  j["config_hash"] = config.hash;
  j["name"] = config.name;
  j["model_type"] = to_string(config.model_type);
  const UncertaintyStructure blocks = config.uncertainty();
  for (std::size_t k = 0; k < blocks.size(); ++k) j[radius_name(blocks.blocks[k])] = config.bounds.radius[k];
  j["radii_source"] = config.radii_source;
  j["radii_provenance"] = config.radii_provenance();
  return j;
}

int run_gamma(const CommonOptions& common, const GammaOptions& options);
int run_eval(const CommonOptions& common, const std::string& delta_path);
// One row per config: Algorithm 1, and with `bracket` the bracket too.
int run_table(const std::vector<std::string>& configs, const std::vector<std::string>& overrides,
              const GammaOptions& options, bool bracket, const std::string& out, bool force);

struct SweepCliOptions {
  std::string out;
  bool resume = false, quiet = false, progress = false;
};

int run_sweep(const CommonOptions& common, const GammaOptions& options, const SweepCliOptions& cli);
int run_plot(const std::string& csv, const std::string& png, const std::string& title, bool force);

// A witness Delta file (refine, margin) with the command that re-checks it.
inline void write_witness(const std::string& path, const Matrix& delta, const Config& config, const std::string& what,
                          const std::string& sets = "") {
  if (path.empty()) return;
  write_delta_file(path, delta,
                   fmt::format("dyra {} {}\nconfig {} (hash {})\ncheck: dyra eval --config {}{} --delta {}", version(),
                               what, config.path, config.hash, config.path, sets, path));
}

struct RefineCliOptions {
  int starts = 8, random_starts = 4;
  std::string out_delta;
};
int run_refine(const CommonOptions& common, const GammaOptions& gamma, const RefineCliOptions& options);

struct MarginCliOptions {
  std::string axis;
  std::optional<double> from, to;
  double tolerance = 1e-4;
  int screening_samples = 2000;
  int starts = 32;
  std::string out_delta;
};
int run_margin(const CommonOptions& common, const GammaOptions& gamma, const MarginCliOptions& options);

int run_certify(const CommonOptions& common);
// gamma --bracket: refinement's lower bound, Algorithm 1, the certified upper bound and the unstable
// fraction with its Clopper-Pearson interval, together.
int run_bracket(const CommonOptions& common, const GammaOptions& gamma);

// --root, --tip, --freeze: the chain of a URDF --model.
struct ChainCliOptions {
  std::string root, tip, freeze;
  UrdfChain chain() const {
    UrdfChain c;
    c.root = root;
    c.tip = tip;
    if (!freeze.empty()) c.freeze = parse_freeze_list(freeze, "--freeze");
    return c;
  }
};

struct BoundsCliOptions {
  std::string model, estimate, emit_config, name, plot;
  ChainCliOptions chain;
  std::optional<double> v_max;
  std::string trajectory;
  std::string structure = "revolute", psi_method = "tightest-minv", psi_joints, psi_velocities;
  int points = 1 << 14, starts = 8;
  double kp = 1000.0;
  std::optional<double> kd;
  bool json = false, force = false;
  // The proven bounds: "on", "off" or "auto"; gap tolerance and budgets.
  std::string proven = "off";
  double gap = 0.01, proven_seconds = 900.0;
  long proven_boxes = 4000000;
  int threads = 0;
};
int run_bounds(const BoundsCliOptions& options);

}  // namespace dyra::cli

namespace dyra::cli {

inline json matrix_json(const Matrix& m) {
  json rows = json::array();
  for (Index i = 0; i < m.rows(); ++i) {
    json row = json::array();
    for (Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

struct ControllerCliOptions {
  std::string q;
  std::optional<double> ts;
};
int run_controller(const CommonOptions& common, const GammaOptions& gamma, const ControllerCliOptions& options);

struct SimulateCliOptions {
  std::string model, estimate, trajectory, q, out, plot, q0;
  ChainCliOptions chain;
  std::optional<double> payload, duration;
  double ts = 0.005, speed_limit = 50.0, rtol = 1e-6, atol = 1e-8, coulomb_smoothing = 1e-3;
  bool continuous = false, no_joint_limits = false, force = false;
};
int run_simulate(const CommonOptions& common, const SimulateCliOptions& options);

struct StudyCliOptions {
  std::string config, out, plot, best_q;
  int threads = 0;
  bool force = false, quiet = false, progress = false, json = false, resume = false;
};
int run_study(const StudyCliOptions& options);

struct DesignCliOptions {
  std::string config, out_q, out, plot;
  DesignOverrides overrides;  // --order, --budget, --rho, --method, --threads
  bool force = false, quiet = false, progress = false, json = false, resume = false;
};
int run_design(const DesignCliOptions& options);

}  // namespace dyra::cli
