// What a loaded config gives besides its fields: the model it builds, its provenance for reports,
// and its numeric parameters read and set by key (the sweep axes, dyra margin, Config::at).

#include <fmt/format.h>

#include <cmath>

#include "dyra/io/config.hpp"
#include "dyra/io/input_error.hpp"

namespace dyra {

DualYoulaModel Config::make_model() const {
  try {
    GeneralizedPlant p = model_type == ModelType::kGeneralizedPlant ? general_plant : make_manipulator_plant(plant);
    if (FG || FK) {
      StabilizingGains g;
      if (FG) {
        g.FG = *FG;
      } else {
        g.FG = default_stabilizing_gains(p, controller).FG;
      }
      g.FK = FK ? *FK : Matrix::Zero(p.measurements(), controller.states());
      return DualYoulaModel(std::move(p), controller, std::move(g));
    }
    return DualYoulaModel(std::move(p), controller);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(fmt::format("{}: {}", path, e.what()));
  }
}

UncertaintyStructure Config::uncertainty() const {
  return model_type == ModelType::kGeneralizedPlant ? general_plant.uncertainty
                                                    : make_manipulator_plant(plant).uncertainty;
}

ReportValue Config::provenance(bool with_radii) const {
  ReportValue r = ReportValue::object();
  r.set("config", report_value(path));
  r.set("config_hash", report_value(hash));
  r.set("name", report_value(name));
  r.set("model_type", report_value(model_type));
  if (!with_radii) return r;
  const UncertaintyStructure blocks = uncertainty();
  for (std::size_t k = 0; k < blocks.size(); ++k) r.set(radius_name(blocks.blocks[k]), report_value(bounds.radius[k]));
  r.set("radii_source", report_value(radii_source));
  r.set("radii_provenance", report_value(radii_provenance()));
  return r;
}

std::string Config::radii_provenance() const {
  if (radii_source == "given") return "given";
  return fmt::format("{} from {} (fnv1a {})", radii_source, radii_model, radii_model_hash);
}

void Config::require_manipulator(std::string_view what) const {
  if (model_type != ModelType::kManipulator)
    throw ConfigError(
        fmt::format("{}: model.type = \"{}\": {} needs a manipulator config (model.type = \"manipulator\")", path,
                    to_string(model_type), what));
}

double Config::value(ParameterKey key) const {
  auto top = [](const Vector& v) { return v.size() ? v.maxCoeff() : 0.0; };
  switch (key) {
    case ParameterKey::kAlphaM:
      return bounds.alpha_M();
    case ParameterKey::kAlphaPsi:
      return bounds.alpha_Psi();
    case ParameterKey::kKp:
      return top(gains.Kp);
    case ParameterKey::kKd:
      return top(gains.Kd);
    case ParameterKey::kKff:
      return top(gains.Kff);
    case ParameterKey::kTau:
      return tau;
    case ParameterKey::kScale:
      return 1.0;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

Config Config::with(ParameterKey key, double v) const {
  auto refuse = [&](const char* expected) {
    return ConfigError(fmt::format("{}: {} = {}: expected {}", path, to_string(key), v, expected));
  };
  if (!std::isfinite(v)) throw refuse("a finite number");
  if (is_bound(key) && !(v >= 0.0)) throw refuse("a bound >= 0");
  if ((key == ParameterKey::kAlphaM || key == ParameterKey::kAlphaPsi) && model_type != ModelType::kManipulator)
    throw refuse("a manipulator config: a generalized plant's blocks are scaled with uncertainty.scale");
  if (is_gain(key) && controller_type == ControllerType::kStateSpace)
    throw refuse("a PD controller (controller.type \"pd\" or \"pd_filtered\"), not a state-space one");
  if ((key == ParameterKey::kKp || key == ParameterKey::kKd || key == ParameterKey::kTau) && !(v > 0.0))
    throw refuse(key == ParameterKey::kTau ? "a time constant > 0 in seconds" : "a gain > 0");
  if (key == ParameterKey::kTau && controller_type != ControllerType::kPdFiltered)
    throw refuse("controller.type \"pd_filtered\" (tau is its filter's time constant)");
  Config c = *this;
  if (key == ParameterKey::kAlphaM || key == ParameterKey::kAlphaPsi || (key == ParameterKey::kScale && v < 1.0))
    c.radii_source = "given";
  switch (key) {
    case ParameterKey::kAlphaM:
      c.bounds.alpha_M() = v;
      break;
    case ParameterKey::kAlphaPsi:
      c.bounds.alpha_Psi() = v;
      break;
    case ParameterKey::kScale:
      c.bounds = bounds.scaled(v);
      c.bound_scale = v * bound_scale;
      break;
    case ParameterKey::kKp:
      c.gains.Kp.setConstant(v);
      break;
    case ParameterKey::kKd:
      c.gains.Kd.setConstant(v);
      break;
    case ParameterKey::kKff:
      c.gains.Kff.setConstant(v);
      break;
    case ParameterKey::kTau:
      c.tau = v;
      break;
  }
  if (is_gain(key))
    c.controller =
        c.controller_type == ControllerType::kPdFiltered ? make_filtered_pd(c.gains, c.tau) : make_pd(c.gains);
  return c;
}

Config Config::at(const std::vector<double>& coordinates) const {
  if (coordinates.size() != sweep.axes.size())
    throw ConfigError(
        fmt::format("{}: expected {} sweep coordinates, got {}", path, sweep.axes.size(), coordinates.size()));
  Config c = *this;
  for (std::size_t k = 0; k < coordinates.size(); ++k) {
    // A custom F_G was designed for the base gains; the defaults follow the gains.
    if (is_gain(sweep.axes[k].key) && FG)
      throw ConfigError(fmt::format(
          "{}: controller.FG is fixed, so the controller cannot be swept; drop FG to use the default F_G", path));
    c = c.with(sweep.axes[k].key, coordinates[k]);
  }
  return c;
}

}  // namespace dyra
