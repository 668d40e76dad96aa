#pragma once
// What the dyra subcommands share: the config flags, config loading with the sampling options, JSON
// output, and each command's entry point.

#include <fmt/format.h>

#include <cstdio>
#include <string>
#include <vector>

#include "dyra/core/report.hpp"
#include "dyra/core/version.hpp"
#include "dyra/io/analysis_requests.hpp"
#include "dyra/io/bounds_setup.hpp"
#include "dyra/io/config.hpp"
#include "dyra/io/controller_check.hpp"
#include "dyra/io/delta_file.hpp"
#include "dyra/io/design_setup.hpp"
#include "dyra/io/report_json.hpp"
#include "dyra/io/simulation_setup.hpp"
#include "dyra/io/study_setup.hpp"

namespace dyra::cli {

inline constexpr int kExitUsage = 2;

// --config, --set, --json, --force.
struct CommonOptions {
  std::string config;
  std::vector<std::string> overrides;
  bool json = false;
  bool force = false;  // replace existing output files (never the command's inputs)
};

// The config with --set's overrides and, when given, the sampling options.
inline Config load(const CommonOptions& common, const SamplingRequest* sampling) {
  Config config = load_config(common.config, common.overrides);
  return sampling ? with_sampling(std::move(config), *sampling, common.overrides, OptionSpelling::kFlag) : config;
}

inline std::string label(const Config& config) { return config_label(config); }

// One JSON object on one line (pretty with `indent`), after the config's provenance when given.
inline void print_json(const ReportValue& report, const Config* provenance = nullptr, int indent = -1) {
  ReportValue j = provenance ? provenance->provenance() : ReportValue::object();
  j.merge(report);
  fmt::print("{}\n", report_json(j, indent));
}

// A witness Delta file (refine, margin) with the command that re-checks it.
inline void write_witness(const std::string& path, const Matrix& delta, const Config& config, const std::string& what,
                          const std::string& sets = "") {
  if (path.empty()) return;
  write_delta_file(path, delta,
                   fmt::format("dyra {} {}\nconfig {} (hash {})\ncheck: dyra eval --config {}{} --delta {}", version(),
                               what, config.path, config.hash, config.path, sets, path));
}

int run_gamma(const CommonOptions& common, const SamplingRequest& sampling, const std::string& worst_delta);
// gamma --bracket: refinement's lower bound, Algorithm 1, the certified upper bound and the unstable
// fraction with its Clopper-Pearson interval, together.
int run_bracket(const CommonOptions& common, const SamplingRequest& sampling);
int run_eval(const CommonOptions& common, const std::string& delta_path);
int run_certify(const CommonOptions& common);
// One row per config: Algorithm 1, and with `bracket` the bracket too.
int run_table(const std::vector<std::string>& configs, const std::vector<std::string>& overrides,
              const SamplingRequest& sampling, bool bracket, const std::string& out, bool force);

struct SweepCliOptions {
  std::string out;
  bool resume = false, quiet = false, progress = false;
};
int run_sweep(const CommonOptions& common, const SamplingRequest& sampling, const SweepCliOptions& cli);
int run_plot(const std::string& csv, const std::string& png, const std::string& title, bool force);

int run_refine(const CommonOptions& common, const SamplingRequest& sampling, const RefineRequest& request);
int run_margin(const CommonOptions& common, const MarginRequest& request);
int run_controller(const CommonOptions& common, const SamplingRequest& sampling, const ControllerRequest& request);
int run_bounds(const BoundsRequest& request, bool json_output);
int run_simulate(const CommonOptions& common, const SimulationRequest& request);

// --quiet, --progress and --json of the long runs.
struct ProgressFlags {
  bool quiet = false, progress = false, json = false;
};
int run_study(const StudyRequest& request, const ProgressFlags& flags);

int run_design(const DesignRequest& request, const ProgressFlags& flags);

}  // namespace dyra::cli
