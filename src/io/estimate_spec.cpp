#include "dyra/io/estimate_spec.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "dyra/io/csv.hpp"

namespace dyra {

namespace {

double spec_number(const std::string& spec, const std::string& key, const std::string& text) {
  double value = 0.0;
  if (dyra::parse_number(text, &value) && std::isfinite(value)) return value;
  throw ConfigError(fmt::format("--estimate '{}': {} = '{}': expected a number", spec, key, text));
}

bool is_file_spec(const std::string& text) {
  return text.ends_with(".toml") || text.ends_with(".urdf") || text.ends_with(".xml") ||
         std::filesystem::is_regular_file(text);
}

// SPEC: PFL | SID[:diag=d1,d2,..] | DS[:diag=..] | GC | NID | [AID:]FILE |
//       payload[:nominal=KG,min=KG,max=KG,offset=M]  (offset along the last link's z axis)
}  // namespace

Estimate parse_estimate(const std::string& spec, const RobotFile& robot) {
  Estimate e;
  e.spec = spec;
  const std::size_t colon = spec.find(':');
  const std::string head = spec.substr(0, colon);
  const std::string rest = colon == std::string::npos ? std::string() : spec.substr(colon + 1);
  if (head == "payload") {
    PayloadRange range;
    bool nominal_given = robot.has_payload;
    if (robot.has_payload) {
      range.nominal = robot.payload_mass;
      range.offset = robot.payload_offset;
    }
    for (const std::string& item : split_text(rest, ',')) {
      if (item.empty()) continue;
      const std::size_t eq = item.find('=');
      if (eq == std::string::npos)
        throw ConfigError(fmt::format("--estimate '{}': '{}': expected KEY=VALUE", spec, item));
      const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
      if (key == "nominal")
        range.nominal = spec_number(spec, key, value), nominal_given = true;
      else if (key == "min")
        range.min = spec_number(spec, key, value);
      else if (key == "max")
        range.max = spec_number(spec, key, value);
      else if (key == "offset")
        range.offset = Eigen::Vector3d(0.0, 0.0, spec_number(spec, key, value));
      else
        throw ConfigError(
            fmt::format("--estimate '{}': unknown key '{}'; expected nominal, min, max or offset", spec, key));
    }
    // Without a nominal (here or in the model's [payload]) the controller assumes the middle of the range.
    if (!nominal_given) range.nominal = 0.5 * (range.min + range.max);
    e.loop = InnerLoop::kAID;
    e.payload = range;
  } else if (head == "AID" && !rest.empty()) {
    e.loop = InnerLoop::kAID;
    e.model = load_robot_file(rest).robot;
  } else if (from_string(head, &e.loop)) {
    if (e.loop == InnerLoop::kAID)
      throw ConfigError(fmt::format(
          "--estimate '{}': AID is an explicit estimate; give its model (AID:FILE or FILE) or payload:...", spec));
    if (!rest.empty()) {
      if (!rest.starts_with("diag=") || (e.loop != InnerLoop::kSID && e.loop != InnerLoop::kDS))
        throw ConfigError(
            fmt::format("--estimate '{}': expected {} alone{}", spec, head,
                        e.loop == InnerLoop::kSID || e.loop == InnerLoop::kDS ? " or with diag=d1,d2,..." : ""));
      const auto parts = split_text(rest.substr(5), ',');
      e.diagonal.resize(static_cast<Index>(parts.size()));
      for (std::size_t i = 0; i < parts.size(); ++i) e.diagonal(i) = spec_number(spec, "diag", parts[i]);
    }
  } else if (is_file_spec(spec)) {
    e.loop = InnerLoop::kAID;
    e.model = load_robot_file(spec).robot;
  } else {
    throw ConfigError(fmt::format(
        "--estimate '{}': expected PFL, SID, DS, GC, NID, a model file (AID:FILE), or payload:nominal=..,min=..,max=..",
        spec));
  }
  std::string error;
  if (!e.IsValid(robot.robot.dof(), &error)) throw ConfigError(fmt::format("--estimate '{}': {}", spec, error));
  return e;
}

RobotDescription bounds_truth(const RobotFile& robot, const Estimate& estimate) {
  return estimate.payload ? robot.robot : robot_with_file_payload(robot);
}

}  // namespace dyra
