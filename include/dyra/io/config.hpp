#pragma once
// The TOML run configuration: parsing, --set overrides, validation with precise errors, and the
// canonical form that every output records.

#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "dyra/core/controller.hpp"
#include "dyra/core/dual_youla.hpp"
#include "dyra/core/montecarlo.hpp"
#include "dyra/core/plant.hpp"
#include "dyra/core/report.hpp"
#include "dyra/core/sampling.hpp"
#include "dyra/io/input_error.hpp"
#include "dyra/search/sweep.hpp"

namespace dyra {

enum class ControllerType { kPd, kPdFiltered, kStateSpace };
const char* to_string(ControllerType type);
bool from_string(std::string_view text, ControllerType* type);  // false for an unknown name
std::string name_list(ControllerType);                          // the names, for messages

// model.type: the manipulator of Appendix C built from [model], or any generalized plant given by
// its matrices in [plant] and its blocks in [[uncertainty.block]] (Remark 3).
enum class ModelType { kManipulator, kGeneralizedPlant };
const char* to_string(ModelType type);
bool from_string(std::string_view text, ModelType* type);  // false for an unknown name
std::string name_list(ModelType);                          // the names, for messages

struct Config;
// How outputs name a config: its model.name, or its path without one.
std::string config_label(const Config& config);

struct Config {
  std::string path;  // where it was read from
  std::string name;  // model.name, a label for tables and plots
  ModelType model_type = ModelType::kManipulator;
  PlantOptions plant;              // the manipulator's
  GeneralizedPlant general_plant;  // model.type = "generalized_plant"
  UncertaintyBounds bounds;        // one radius per block, uncertainty.scale applied
  double bound_scale = 1.0;        // uncertainty.scale
  // Where alpha_M and alpha_Psi come from (uncertainty.source, as dyra bounds --emit-config writes
  // it): "proven" (interval branch-and-bound, upper bounds for certain), "searched" (global-search
  // maxima, lower estimates) or "given" (typed in, or changed by --set, a sweep or a scale < 1).
  std::string radii_source = "given";
  std::string radii_model, radii_model_hash;  // uncertainty.source_model, source_hash
  ControllerType controller_type = ControllerType::kPd;
  PdGains gains;     // pd and pd_filtered
  double tau = 0.0;  // pd_filtered
  Controller controller;
  std::optional<Matrix> FG, FK;
  MonteCarloOptions monte_carlo;
  SweepGrid sweep;               // [[sweep.axis]] tables; empty when there are none
  bool sweep_warm_start = true;  // sweep.warm_start
  bool sweep_refine = false;     // sweep.refine: worst-case refinement at every point
  bool sweep_certify = false;    // sweep.certify: the certified upper bound at every point
  std::string canonical;         // the resolved configuration as TOML, overrides applied
  std::string hash;              // FNV-1a 64 of `canonical`, hex

  // "proven from MODEL (fnv1a HASH)", "searched from MODEL (fnv1a HASH)" or "given": for reports.
  std::string radii_provenance() const;
  // What every report starts with: the config (path, hash, name, model type) and, unless the
  // command does not use them (simulate), its radii by block name and where they came from.
  ReportValue provenance(bool with_radii = true) const;

  // Builds the model; a K0 that does not stabilize the nominal loop becomes a ConfigError.
  DualYoulaModel make_model() const;
  // The blocks of Delta of the model make_model builds.
  UncertaintyStructure uncertainty() const;
  // Throws ConfigError unless this is a manipulator config; `what` names the command that needs one.
  void require_manipulator(std::string_view what) const;

  // This config with the sweep coordinates (axis order of `sweep`) applied. Throws ConfigError.
  Config at(const std::vector<double>& coordinates) const;
  // This config with one parameter set in memory, as --set KEY=value would (Kp, Kd, Kff set every
  // joint; scale multiplies both bounds). `canonical` and `hash` stay the base's. Throws ConfigError
  // for a value the key does not take.
  Config with(ParameterKey key, double value) const;
  // The parameter's current value (the largest joint's for per-joint gains; 1 for scale).
  double value(ParameterKey key) const;
};

// Reads `path` and applies each "table.key=value" override (value in TOML syntax; a bare word is
// taken as a string). Throws ConfigError.
Config load_config(const std::string& path, const std::vector<std::string>& overrides = {});

// The same, from TOML text (for tests); `origin` names it in messages.
Config parse_config(const std::string& text, const std::string& origin, const std::vector<std::string>& overrides = {});

}  // namespace dyra
