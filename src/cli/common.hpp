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

#include "dyra/core/montecarlo.hpp"
#include "dyra/core/report.hpp"
#include "dyra/core/version.hpp"
#include "dyra/io/bounds_setup.hpp"
#include "dyra/io/config.hpp"
#include "dyra/io/delta_file.hpp"
#include "dyra/io/design_setup.hpp"
#include "dyra/io/robot_file.hpp"
#include "dyra/io/simulation_setup.hpp"
#include "dyra/search/margin.hpp"

namespace dyra::cli {

using nlohmann::json;

inline constexpr int kExitUsage = 2;

// Numbers in JSON: finite as numbers, infinities as the string "inf", NaN as null.
inline json json_number(double value) {
  if (std::isnan(value)) return nullptr;
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return value;
}

// A report as JSON: numbers as json_number writes them, matrices as lists of rows.
inline json to_json(const ReportValue& v) {
  using K = ReportValue::Kind;
  switch (v.kind) {
    case K::kNull:
      return nullptr;
    case K::kBool:
      return v.boolean;
    case K::kInteger:
      return v.integer;
    case K::kUnsigned:
      return v.unsigned_integer;
    case K::kNumber:
      return json_number(v.number);
    case K::kString:
      return v.text;
    case K::kList: {
      json list = json::array();
      for (const ReportValue& each : v.items) list.push_back(to_json(each));
      return list;
    }
    case K::kObject: {
      json j = json::object();
      for (std::size_t k = 0; k < v.keys.size(); ++k) j[v.keys[k]] = to_json(v.items[k]);
      return j;
    }
    case K::kMatrix: {
      json rows = json::array();
      for (dyra::Index i = 0; i < v.matrix.rows(); ++i) {
        json row = json::array();
        for (dyra::Index k = 0; k < v.matrix.cols(); ++k) row.push_back(json_number(v.matrix(i, k)));
        rows.push_back(row);
      }
      return rows;
    }
  }
  return nullptr;
}

template <class T>
json json_value(const T& value) {
  return to_json(report_value(value));
}

// Writes every reported field of `s` (its FieldTable) into `j` under its name.
template <class S>
void add_reported_fields(json& j, const S& s) {
  const json fields = to_json(report_of(s));
  for (auto it = fields.begin(); it != fields.end(); ++it) j[it.key()] = it.value();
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

inline std::string label(const Config& config) { return config_label(config); }

// What every JSON output starts with: the config that produced it and its bounds.
inline json provenance_json(const Config& config) { return to_json(config.provenance()); }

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
  double tolerance = MarginOptions{}.relative_tolerance;
  int screening_samples = MarginOptions{}.screening_samples;
  int starts = MarginOptions{}.starts;
  std::string out_delta;
};
int run_margin(const CommonOptions& common, const GammaOptions& gamma, const MarginCliOptions& options);

int run_certify(const CommonOptions& common);
// gamma --bracket: refinement's lower bound, Algorithm 1, the certified upper bound and the unstable
// fraction with its Clopper-Pearson interval, together.
int run_bracket(const CommonOptions& common, const GammaOptions& gamma);

int run_bounds(const BoundsRequest& request, bool json_output);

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

int run_simulate(const CommonOptions& common, const SimulationRequest& request);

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
