#include "dyra/io/robot_file.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <regex>
#include <set>
#include <sstream>

#include "dyra/io/input_file.hpp"
#include "dyra/io/mjcf_file.hpp"
#include "io/model_file_checks.hpp"

namespace dyra {

using namespace model_file_checks;

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Standard DH (Corke's convention): Rz(theta) Tz(d) Tx(a) Rx(alpha) after the joint.
Eigen::Isometry3d dh_after(double a, double alpha, double d, double theta) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.rotate(Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()));
  t.translate(Eigen::Vector3d(0, 0, d));
  t.translate(Eigen::Vector3d(a, 0, 0));
  t.rotate(Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()));
  return t;
}

// ---------------------------------------------------------------- TOML

class LinkReader {
 public:
  LinkReader(const std::string& path, const toml::table& table, std::string where)
      : path_(path), table_(table), where_(std::move(where)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& expected) const {
    throw ConfigError(fmt::format("{}: {}: key '{}': expected {}", path_, where_, key, expected));
  }
  bool has(const std::string& key) const { return table_.contains(key); }
  double number(const std::string& key, std::optional<double> fallback) const {
    const toml::node* node = table_.get(key);
    if (!node) {
      if (fallback) return *fallback;
      fail(key, "a number (missing)");
    }
    const auto value = node->value<double>();
    if (!value || !std::isfinite(*value)) fail(key, "a finite number");
    return *value;
  }
  std::string text(const std::string& key, const std::string& fallback) const {
    const toml::node* node = table_.get(key);
    if (!node) return fallback;
    if (!node->is_string()) fail(key, "a string");
    return node->value<std::string>().value();
  }
  std::vector<double> numbers(const std::string& key, std::size_t count) const {
    const toml::array* array = table_.get_as<toml::array>(key);
    if (!array) fail(key, fmt::format("an array of {} numbers{}", count, has(key) ? "" : " (missing)"));
    std::vector<double> values;
    for (const toml::node& node : *array) {
      const auto v = node.value<double>();
      if (!v || !std::isfinite(*v)) fail(key, fmt::format("an array of {} finite numbers", count));
      values.push_back(*v);
    }
    if (values.size() != count) fail(key, fmt::format("an array of {} numbers, got {}", count, values.size()));
    return values;
  }
  void check_keys(const std::set<std::string>& allowed) const {
    for (const auto& [key, node] : table_) {
      if (!allowed.count(std::string(key.str())))
        throw ConfigError(fmt::format("{}: {}: unknown key '{}'; expected one of {}", path_, where_, key.str(),
                                      name_list_of({allowed.begin(), allowed.end()}, 40)));
    }
  }

 private:
  const std::string& path_;
  const toml::table& table_;
  std::string where_;
};

// The actuator and friction keys of a link (DH) or joint (overlay): the reflected inertia as
// `inertia_key` (joint side) or motor_inertia with gear_ratio (G^2 Jm), viscous / coulomb at the
// joint and motor_viscous / motor_coulomb at the motor (G^2 B, |G| Tc), velocity_limit. Keys given
// replace the link's values; absent ones leave them.
void read_actuator(const LinkReader& named, const std::string& inertia_key, LinkDescription& link) {
  const double gear = named.number("gear_ratio", 1.0);
  if (named.has("gear_ratio") && !named.has("motor_inertia") && !named.has("motor_viscous") &&
      !named.has("motor_coulomb"))
    named.fail("gear_ratio", "motor_inertia, motor_viscous or motor_coulomb with it (it scales motor-side values)");
  if (named.has(inertia_key) && named.has("motor_inertia"))
    named.fail("motor_inertia", fmt::format("only one of {} (joint side) and motor_inertia (motor side)", inertia_key));
  for (const char* key : {"motor_inertia", "motor_viscous", "viscous", "velocity_limit"})
    if (named.has(key) && named.number(key, 0.0) < 0.0) named.fail(key, "a value >= 0");
  if (named.has(inertia_key) && named.number(inertia_key, 0.0) < 0.0) named.fail(inertia_key, "a value >= 0");
  if (named.has("motor_inertia"))
    link.rotor_inertia = gear * gear * named.number("motor_inertia", 0.0);
  else if (named.has(inertia_key))
    link.rotor_inertia = named.number(inertia_key, 0.0);
  if (named.has("viscous") || named.has("motor_viscous"))
    link.viscous = named.number("viscous", 0.0) + gear * gear * named.number("motor_viscous", 0.0);
  if (named.has("coulomb") || named.has("motor_coulomb")) {
    link.coulomb_positive = link.coulomb_negative = 0.0;
    if (named.has("coulomb")) {
      const auto c = named.numbers("coulomb", 2);
      link.coulomb_positive += c[0];
      link.coulomb_negative += c[1];
    }
    if (named.has("motor_coulomb")) {
      const auto c = named.numbers("motor_coulomb", 2);
      link.coulomb_positive += std::abs(gear) * c[0];
      link.coulomb_negative += std::abs(gear) * c[1];
    }
  }
  if (link.coulomb_positive < 0.0 || link.coulomb_negative > 0.0)
    named.fail("coulomb", "[torque for q' > 0 (>= 0), torque for q' < 0 (<= 0)]");
  if (named.has("velocity_limit")) link.velocity_limit = named.number("velocity_limit", 0.0);
}

// limits = [lower, upper] (rad or m) or limits_deg; false when neither is given.
bool read_limits(const LinkReader& named, LinkDescription& link) {
  if (named.has("limits") && named.has("limits_deg")) named.fail("limits_deg", "only one of limits and limits_deg");
  if (named.has("limits_deg")) {
    if (link.type == JointType::kPrismatic)
      named.fail("limits_deg", "limits = [lower, upper] in metres (a prismatic joint)");
    const auto l = named.numbers("limits_deg", 2);
    link.lower = l[0] * std::numbers::pi / 180.0;
    link.upper = l[1] * std::numbers::pi / 180.0;
  } else if (named.has("limits")) {
    const auto l = named.numbers("limits", 2);
    link.lower = l[0];
    link.upper = l[1];
  } else {
    return false;
  }
  link.continuous = false;
  if (link.lower > link.upper)
    named.fail(named.has("limits") ? "limits" : "limits_deg", "[lower, upper] with lower <= upper");
  return true;
}

LinkDescription read_toml_link(const std::string& path, const toml::table& table, int index, bool modified) {
  LinkReader in(path, table, fmt::format("[[link]] #{}", index + 1));
  in.check_keys({"name",          "joint",         "type",       "a",       "alpha",   "d",
                 "theta",         "limits",        "limits_deg", "mass",    "com",     "inertia",
                 "rotor_inertia", "motor_inertia", "gear_ratio", "viscous", "coulomb", "motor_viscous",
                 "motor_coulomb", "velocity_limit"});
  LinkDescription link;
  link.name = in.text("name", fmt::format("link{}", index + 1));
  LinkReader named(path, table, fmt::format("link '{}'", link.name));
  link.joint = named.text("joint", link.name);
  const std::string type = named.text("type", "");
  if (type == "revolute")
    link.type = JointType::kRevolute;
  else if (type == "prismatic")
    link.type = JointType::kPrismatic;
  else
    named.fail("type", fmt::format("\"revolute\" or \"prismatic\", got \"{}\"", type));
  const double a = named.number("a", 0.0), alpha = named.number("alpha", 0.0), d = named.number("d", 0.0),
               theta = named.number("theta", 0.0);
  if (modified) {
    // Modified DH (Craig): Rx(alpha) Tx(a) before the joint, Rz(theta) Tz(d) after it.
    link.before_joint = Eigen::Isometry3d::Identity();
    link.before_joint.rotate(Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()));
    link.before_joint.translate(Eigen::Vector3d(a, 0, 0));
    link.after_joint = dh_after(0.0, 0.0, d, theta);
  } else {
    link.after_joint = dh_after(a, alpha, d, theta);
  }
  if (read_limits(named, link)) {
  } else if (link.type == JointType::kRevolute) {
    link.lower = -std::numbers::pi;
    link.upper = std::numbers::pi;
    link.continuous = true;
  } else {
    named.fail("limits", "[lower, upper] in metres for a prismatic joint (missing)");
  }
  if (link.lower > link.upper) named.fail("limits", "lower <= upper");
  if (!named.has("mass") || !named.has("inertia"))
    throw ConfigError(fmt::format(
        "{}: link '{}': missing inertial parameters; expected mass, com = [x, y, z] and inertia = [Ixx, Iyy, Izz, "
        "Ixy, Iyz, Ixz]",
        path, link.name));
  link.inertial.mass = named.number("mass", std::nullopt);
  if (named.has("com")) {
    const auto c = named.numbers("com", 3);
    link.inertial.com = Eigen::Vector3d(c[0], c[1], c[2]);
  }
  const auto I = named.numbers("inertia", 6);
  link.inertial.inertia << I[0], I[3], I[5], I[3], I[1], I[4], I[5], I[4], I[2];
  read_actuator(named, "rotor_inertia", link);
  return link;
}

toml::table parse_toml(const std::string& path, const std::string& text) {
  try {
    return toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw ConfigError(fmt::format("{}:{}:{}: TOML parse error: {}", path, e.source().begin.line,
                                  e.source().begin.column, e.description()));
  }
}

}  // namespace

RobotFile load_robot_toml(const std::string& path) { return parse_robot_toml(read_text(path), path); }

void read_payload(const std::string& path, const toml::table& table, RobotFile& file) {
  LinkReader in(path, table, "[payload]");
  in.check_keys({"mass", "offset"});
  file.has_payload = true;
  file.payload_mass = in.number("mass", std::nullopt);
  if (file.payload_mass < 0.0) in.fail("mass", "a mass >= 0");
  const auto o = in.numbers("offset", 3);
  file.payload_offset = Eigen::Vector3d(o[0], o[1], o[2]);
}

// A URDF or MJCF arm and what it cannot carry: [urdf] or [mjcf] file (relative to the overlay), name,
// source, root, tip, freeze = { joint = value }; [[joint]] name with the actuator keys (armature for
// G^2 Jm); [payload].
RobotFile parse_overlay(const toml::table& root, const std::string& text, const std::string& path) {
  const bool mjcf = root.contains("mjcf");
  const std::string base = mjcf ? "mjcf" : "urdf";
  const std::string table_name = "[" + base + "]";
  const char* format = mjcf ? "MJCF" : "URDF";
  if (root.contains("mjcf") && root.contains("urdf"))
    throw ConfigError(fmt::format("{}: both [urdf] and [mjcf]; an overlay names one model file", path));
  for (const auto& [key, node] : root)
    if (key.str() != base && key.str() != "joint" && key.str() != "payload")
      throw ConfigError(fmt::format("{}: unknown table '{}' in a {} overlay; expected {}, [[joint]] and [payload]",
                                    path, key.str(), format, table_name));
  const toml::table* urdf_table = root[base].as_table();
  if (!urdf_table) throw ConfigError(fmt::format("{}: {} is not a table", path, table_name));
  LinkReader in(path, *urdf_table, table_name);
  in.check_keys({"file", "name", "source", "root", "tip", "freeze"});
  const std::string file_key = in.text("file", "");
  if (file_key.empty()) in.fail("file", fmt::format("the {}'s path, relative to this file (missing)", format));
  const std::filesystem::path urdf_path = std::filesystem::path(file_key).is_absolute()
                                              ? std::filesystem::path(file_key)
                                              : std::filesystem::path(path).parent_path() / file_key;
  if (!std::filesystem::exists(urdf_path))
    in.fail("file", fmt::format("an existing {} file; '{}' does not exist", format, urdf_path.string()));
  if (!std::filesystem::is_regular_file(urdf_path))
    in.fail("file", fmt::format("a {} file; '{}' is not a regular file (a directory, FIFO or device)", format,
                                urdf_path.string()));
  UrdfChain chain;
  chain.root = in.text("root", "");
  chain.tip = in.text("tip", "");
  if (const toml::node* freeze = urdf_table->get("freeze")) {
    const toml::table* t = freeze->as_table();
    if (!t) in.fail("freeze", "a table { joint = value, ... }");
    for (const auto& [joint, value] : *t) {
      const auto v = value.value<double>();
      if (!v || !std::isfinite(*v)) in.fail("freeze", fmt::format("a finite value for joint '{}'", joint.str()));
      chain.freeze[std::string(joint.str())] = *v;
    }
  }
  RobotFile file = mjcf ? load_robot_mjcf(urdf_path.string(), chain) : load_robot_urdf(urdf_path.string(), chain);
  file.path = path;
  file.hash = fnv1a_hex(text + "\n" + file.hash);  // the overlay and the URDF it names
  if (in.has("name")) file.robot.name = in.text("name", "");
  file.robot.source = in.text("source", urdf_path.string());
  if (const toml::node* joints = root.get("joint")) {
    const toml::array* list = joints->as_array();
    if (!list) throw ConfigError(fmt::format("{}: joint must be [[joint]] tables", path));
    std::set<std::string> seen;
    int index = 0;
    for (const toml::node& node : *list) {
      const toml::table* table = node.as_table();
      if (!table) throw ConfigError(fmt::format("{}: [[joint]] #{} is not a table", path, index + 1));
      LinkReader entry(path, *table, fmt::format("[[joint]] #{}", ++index));
      const std::string name = entry.text("name", "");
      LinkReader(path, *table, name.empty() ? fmt::format("[[joint]] #{}", index) : fmt::format("[[joint]] '{}'", name))
          .check_keys({"name", "armature", "motor_inertia", "gear_ratio", "viscous", "coulomb", "motor_viscous",
                       "motor_coulomb", "velocity_limit", "limits", "limits_deg"});
      auto it = std::find_if(file.robot.links.begin(), file.robot.links.end(),
                             [&](const LinkDescription& l) { return l.joint == name; });
      if (it == file.robot.links.end()) {
        std::vector<std::string> names;
        for (const LinkDescription& l : file.robot.links) names.push_back(l.joint);
        entry.fail("name", fmt::format("a joint of the chain, one of {}; got '{}'", name_list_of(names, 40), name));
      }
      if (!seen.insert(name).second) entry.fail("name", fmt::format("each joint once; '{}' is listed twice", name));
      const LinkReader named(path, *table, fmt::format("[[joint]] '{}'", name));
      read_actuator(named, "armature", *it);
      if (read_limits(named, *it))
        std::erase_if(file.warnings,
                      [&](const ModelWarning& w) { return w.joint == name && w.kind == ModelWarning::kPositionLimit; });
      if (named.has("velocity_limit"))
        std::erase_if(file.warnings,
                      [&](const ModelWarning& w) { return w.joint == name && w.kind == ModelWarning::kVelocityLimit; });
    }
  }
  if (const toml::table* payload = root["payload"].as_table()) read_payload(path, *payload, file);
  check_robot(path, file.robot);
  return file;
}

RobotFile parse_robot_toml(const std::string& text, const std::string& path) {
  toml::table root = parse_toml(path, text);
  if (root.contains("urdf") || root.contains("mjcf")) return parse_overlay(root, text, path);
  for (const auto& [key, node] : root)
    if (key.str() != "robot" && key.str() != "link" && key.str() != "payload")
      throw ConfigError(
          fmt::format("{}: unknown table '{}'; expected [robot], [[link]] and [payload]", path, key.str()));
  RobotFile file;
  file.path = path;
  file.hash = fnv1a_hex(text);
  bool modified = false;
  if (const toml::table* robot = root["robot"].as_table()) {
    LinkReader in(path, *robot, "[robot]");
    in.check_keys({"name", "source", "convention", "gravity"});
    file.robot.name = in.text("name", "");
    file.robot.source = in.text("source", "");
    const std::string convention = in.text("convention", "dh");
    if (convention == "mdh")
      modified = true;
    else if (convention != "dh")
      in.fail("convention", fmt::format("\"dh\" (standard) or \"mdh\" (modified), got \"{}\"", convention));
    if (in.has("gravity")) {
      const auto g = in.numbers("gravity", 3);
      file.robot.gravity = Eigen::Vector3d(g[0], g[1], g[2]);
    }
  }
  const toml::array* links = root["link"].as_array();
  if (!links || links->empty()) throw ConfigError(fmt::format("{}: no [[link]] tables; expected one per joint", path));
  int index = 0;
  for (const toml::node& node : *links) {
    const toml::table* table = node.as_table();
    if (!table) throw ConfigError(fmt::format("{}: [[link]] #{} is not a table", path, index + 1));
    file.robot.links.push_back(read_toml_link(path, *table, index++, modified));
  }
  if (const toml::table* payload = root["payload"].as_table()) read_payload(path, *payload, file);
  check_robot(path, file.robot);
  return file;
}

RobotFile load_robot_file(const std::string& path, const UrdfChain& chain) {
  if (ends_with(path, ".urdf")) return load_robot_urdf(path, chain);
  if (ends_with(path, ".xml") || ends_with(path, ".mjcf"))
    return is_mjcf_text(read_text(path)) ? load_robot_mjcf(path, chain) : load_robot_urdf(path, chain);
  if (!chain.empty())
    throw ConfigError(
        fmt::format("{}: --root, --tip and --freeze select a URDF's or MJCF's chain; this is a TOML model (an "
                    "overlay names its model's chain in its [urdf] or [mjcf] table)",
                    path));
  return load_robot_toml(path);
}

SinusoidTrajectory load_trajectory_toml(const std::string& path, int dof) {
  return parse_trajectory_toml(read_text(path), path, dof);
}

SinusoidTrajectory parse_trajectory_toml(const std::string& text, const std::string& path, int dof) {
  toml::table root = parse_toml(path, text);
  const toml::table* table = root["trajectory"].as_table();
  if (!table) throw ConfigError(fmt::format("{}: no [trajectory] table", path));
  LinkReader in(path, *table, "[trajectory]");
  in.check_keys({"q0", "q0_deg", "amplitude", "amplitude_deg", "frequency_hz", "duration"});
  auto vector = [&](const std::string& key) -> Vector {
    const bool deg = in.has(key + "_deg");
    if (deg && in.has(key)) in.fail(key + "_deg", fmt::format("only one of {} and {}_deg", key, key));
    if (!deg && !in.has(key)) in.fail(key, fmt::format("an array of {} numbers (missing)", dof));
    const auto values = in.numbers(deg ? key + "_deg" : key, static_cast<std::size_t>(dof));
    Vector v(dof);
    for (int i = 0; i < dof; ++i) v(i) = deg ? values[i] * std::numbers::pi / 180.0 : values[i];
    return v;
  };
  SinusoidTrajectory t;
  t.q0 = vector("q0");
  t.amplitude = vector("amplitude");
  const auto f = in.numbers("frequency_hz", static_cast<std::size_t>(dof));
  t.frequency = Eigen::Map<const Vector>(f.data(), dof);
  t.duration = in.number("duration", 10.0);
  std::string error;
  if (!t.IsValid(dof, &error)) throw ConfigError(fmt::format("{}: {}", path, error));
  return t;
}

RobotDescription robot_with_file_payload(const RobotFile& file) {
  if (!file.has_payload) return file.robot;
  return with_payload(file.robot, file.payload_mass, file.payload_offset);
}

}  // namespace dyra
