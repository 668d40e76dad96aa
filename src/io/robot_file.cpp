#include "dyra/io/robot_file.hpp"

#include <console_bridge/console.h>
#include <fmt/format.h>
#include <toml++/toml.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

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

namespace dyra {

namespace {

std::string read_text(const std::string& path) { return read_text_file(path, "robot model or trajectory file"); }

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
        throw ConfigError(fmt::format("{}: {}: unknown key '{}'", path_, where_, key.str()));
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
  if (named.has("limits") && named.has("limits_deg")) named.fail("limits_deg", "only one of limits and limits_deg");
  if (named.has("limits_deg")) {
    const auto l = named.numbers("limits_deg", 2);
    link.lower = l[0] * std::numbers::pi / 180.0;
    link.upper = l[1] * std::numbers::pi / 180.0;
  } else if (named.has("limits")) {
    const auto l = named.numbers("limits", 2);
    link.lower = l[0];
    link.upper = l[1];
  } else if (link.type == JointType::kRevolute) {
    link.lower = -std::numbers::pi;
    link.upper = std::numbers::pi;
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

void check_robot(const std::string& path, const RobotDescription& robot) {
  if (const int ch = first_control_character(robot.name); ch >= 0)
    throw ConfigError(fmt::format("{}: robot name '{}' has a control character (code {}); expected one line", path,
                                  printable(robot.name), ch));
  std::string error;
  if (!robot.IsValid(&error)) throw ConfigError(fmt::format("{}: {}", path, error));
}

// ---------------------------------------------------------------- URDF

Eigen::Isometry3d to_eigen(const urdf::Pose& pose) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z));
  t.rotate(Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z).normalized());
  return t;
}

// The link's inertial in its own frame; false when it has none.
bool link_inertial(const urdf::Link& link, LinkInertial* out) {
  if (!link.inertial) return false;
  const urdf::Inertial& in = *link.inertial;
  const Eigen::Isometry3d origin = to_eigen(in.origin);
  Eigen::Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  out->mass = in.mass;
  out->com = origin.translation();
  out->inertia = origin.linear() * I * origin.linear().transpose();
  return true;
}

// `part` (in a frame placed at `pose` in the link frame) expressed in the link frame.
LinkInertial moved(const LinkInertial& part, const Eigen::Isometry3d& pose) {
  LinkInertial out;
  out.mass = part.mass;
  out.com = pose * part.com;
  out.inertia = pose.linear() * part.inertia * pose.linear().transpose();
  return out;
}

// Whether a moving joint lies below `link` (iterative: a validated tree of bounded size).
bool has_moving_joint(const urdf::Link& link) {
  std::vector<const urdf::Link*> stack = {&link};
  while (!stack.empty()) {
    const urdf::Link* l = stack.back();
    stack.pop_back();
    for (const auto& joint : l->child_joints)
      if (joint->type != urdf::Joint::FIXED) return true;
    for (const auto& c : l->child_links) stack.push_back(c.get());
  }
  return false;
}

urdf::LinkConstSharedPtr child_of(const urdf::Link& link, const urdf::Joint& joint) {
  for (const auto& c : link.child_links)
    if (c->name == joint.child_link_name) return c;
  return nullptr;
}

// The URDF must be one tree of bounded size: one root, one parent joint per link, no joint that is its
// own parent, every link reachable from the root (a cycle is not). Checked without recursion, before
// anything walks it.
constexpr std::size_t kMaxUrdfLinks = 10000;
void validate_urdf_graph(const std::string& path, const urdf::ModelInterface& model) {
  if (model.links_.size() > kMaxUrdfLinks)
    throw ConfigError(
        fmt::format("{}: {} links; dyra reads URDFs of at most {} links", path, model.links_.size(), kMaxUrdfLinks));
  std::map<std::string, std::string> parent_joint;           // child link -> its joint
  std::map<std::string, std::vector<std::string>> children;  // parent link -> child links
  for (const auto& [name, joint] : model.joints_) {
    if (!joint) continue;
    const std::string& parent = joint->parent_link_name;
    const std::string& child = joint->child_link_name;
    if (parent == child)
      throw ConfigError(
          fmt::format("{}: joint '{}' has link '{}' as both its parent and its child", path, name, parent));
    for (const std::string* l : {&parent, &child})
      if (!model.links_.count(*l))
        throw ConfigError(fmt::format("{}: joint '{}' names link '{}', which does not exist", path, name, *l));
    const auto [it, inserted] = parent_joint.emplace(child, name);
    if (!inserted)
      throw ConfigError(fmt::format("{}: link '{}' has two parent joints ('{}', '{}'); expected a tree", path, child,
                                    it->second, name));
    children[parent].push_back(child);
  }
  std::vector<std::string> roots;
  for (const auto& [name, link] : model.links_)
    if (!parent_joint.count(name)) roots.push_back(name);
  if (roots.size() != 1)
    throw ConfigError(fmt::format(
        "{}: {} root links ({}); expected exactly one link without a parent joint", path, roots.size(),
        roots.empty() ? std::string("every link has a parent: a cycle") : fmt::format("{}", fmt::join(roots, ", "))));
  std::set<std::string> seen = {roots[0]};
  std::vector<std::string> stack = {roots[0]};
  while (!stack.empty()) {
    const std::string l = stack.back();
    stack.pop_back();
    for (const std::string& c : children[l])
      if (seen.insert(c).second) stack.push_back(c);
  }
  if (seen.size() != model.links_.size()) {
    std::vector<std::string> lost;
    for (const auto& [name, link] : model.links_)
      if (!seen.count(name) && lost.size() < 5) lost.push_back(name);
    throw ConfigError(
        fmt::format("{}: links {} cannot be reached from the root '{}' (a cycle of joints); expected a tree", path,
                    fmt::join(lost, ", "), roots[0]));
  }
}

const char* urdf_type_name(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    case urdf::Joint::FIXED:
      return "fixed";
  }
  return "unknown";
}

bool movable(const urdf::Joint& joint) {
  return joint.type == urdf::Joint::REVOLUTE || joint.type == urdf::Joint::CONTINUOUS ||
         joint.type == urdf::Joint::PRISMATIC;
}

// The joint's motion at `value` (rad or m): the child frame in the joint frame.
Eigen::Isometry3d joint_motion(const urdf::Joint& joint, double value) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d axis(joint.axis.x, joint.axis.y, joint.axis.z);
  if (value == 0.0 || axis.norm() == 0.0) return t;
  if (joint.type == urdf::Joint::PRISMATIC)
    t.translate(value * axis.normalized());
  else if (joint.type == urdf::Joint::REVOLUTE || joint.type == urdf::Joint::CONTINUOUS)
    t.rotate(Eigen::AngleAxisd(value, axis.normalized()));
  return t;
}

// Adds every link below `link` to `inertial`, each joint fixed, or frozen at its value in `freeze`
// (0 when absent). `pose` is the pose of `link` in the frame `inertial` is expressed in. Iterative.
void merge_subtree(const urdf::Link& link, const Eigen::Isometry3d& pose, const std::map<std::string, double>& freeze,
                   LinkInertial* inertial) {
  std::vector<std::pair<const urdf::Link*, Eigen::Isometry3d>> stack = {{&link, pose}};
  while (!stack.empty()) {
    const auto [l, l_pose] = stack.back();
    stack.pop_back();
    for (const auto& joint : l->child_joints) {
      const auto child = child_of(*l, *joint);
      if (!child) continue;
      const auto frozen = freeze.find(joint->name);
      const Eigen::Isometry3d child_pose = l_pose * to_eigen(joint->parent_to_joint_origin_transform) *
                                           joint_motion(*joint, frozen == freeze.end() ? 0.0 : frozen->second);
      LinkInertial part;
      if (link_inertial(*child, &part)) *inertial = combine_inertials(*inertial, moved(part, child_pose));
      stack.emplace_back(child.get(), child_pose);
    }
  }
}

template <class Names>
std::string name_list_of(const Names& names, std::size_t most = 12) {
  std::vector<std::string> shown;
  for (const auto& n : names) {
    if (shown.size() == most) {
      shown.push_back(fmt::format("... ({} in all)", names.size()));
      break;
    }
    shown.push_back("'" + std::string(n) + "'");
  }
  return fmt::format("{}", fmt::join(shown, ", "));
}

// The links that end a moving chain below `root`: reached through at least one moving joint, with
// no moving joint below them, and moved by their own parent joint.
std::vector<std::string> candidate_tips(const urdf::Link& root) {
  std::vector<std::string> tips;
  std::vector<const urdf::Link*> stack = {&root};
  while (!stack.empty()) {
    const urdf::Link* l = stack.back();
    stack.pop_back();
    for (const auto& joint : l->child_joints) {
      const auto child = child_of(*l, *joint);
      if (!child) continue;
      if (joint->type != urdf::Joint::FIXED && !has_moving_joint(*child)) tips.push_back(child->name);
      stack.push_back(child.get());
    }
  }
  std::sort(tips.begin(), tips.end());
  return tips;
}

// The joints from `root` down to `tip`, in order.
std::vector<urdf::JointConstSharedPtr> chain_joints(const std::string& path, const urdf::ModelInterface& model,
                                                    const std::string& root, const std::string& tip) {
  std::vector<urdf::JointConstSharedPtr> joints;
  std::string at = tip;
  while (at != root) {
    const urdf::LinkConstSharedPtr link = model.getLink(at);
    if (!link || !link->parent_joint)
      throw ConfigError(
          fmt::format("{}: tip link '{}' is not below root link '{}'; expected a tip in the root's "
                      "subtree (candidates: {})",
                      path, tip, root, name_list_of(candidate_tips(*model.getLink(root)))));
    joints.push_back(link->parent_joint);
    at = link->parent_joint->parent_link_name;
  }
  std::reverse(joints.begin(), joints.end());
  return joints;
}

// Reads the chain root -> tip into `robot`: one LinkDescription per moving joint. Links fixed to a
// chain link, and every branch off the chain with its joints frozen, are merged into the moving link
// they hang from (what hangs before the first moving joint is on the ground).
void walk_chain(const std::string& path, const urdf::ModelInterface& model, const UrdfChain& chain,
                RobotDescription& robot) {
  auto all_links = [&] {
    std::vector<std::string> names;
    for (const auto& [name, link] : model.links_) names.push_back(name);
    return names;
  };
  const std::string root = chain.root.empty() ? model.getRoot()->name : chain.root;
  if (!model.getLink(root))
    throw ConfigError(
        fmt::format("{}: root link '{}' does not exist; the links are {}", path, root, name_list_of(all_links(), 40)));
  std::string tip = chain.tip;
  if (tip.empty()) {
    const std::vector<std::string> tips = candidate_tips(*model.getLink(root));
    if (tips.empty()) throw ConfigError(fmt::format("{}: no moving joints below link '{}'", path, root));
    if (tips.size() > 1)
      throw ConfigError(fmt::format(
          "{}: the tree below '{}' has {} moving chains, ending at {}; expected a serial chain: pick the arm's with "
          "--tip LINK (or tip in an overlay's [urdf] table); the joints off it are frozen (--freeze joint=value, "
          "default 0) and their links merged into the chain",
          path, root, tips.size(), name_list_of(tips)));
    tip = tips.front();
  } else if (!model.getLink(tip)) {
    throw ConfigError(
        fmt::format("{}: tip link '{}' does not exist; the links are {}", path, tip, name_list_of(all_links(), 40)));
  }
  const std::vector<urdf::JointConstSharedPtr> on_chain = chain_joints(path, model, root, tip);
  std::set<std::string> chain_names;
  for (const auto& j : on_chain) chain_names.insert(j->name);
  for (const auto& [name, value] : chain.freeze) {
    const urdf::JointConstSharedPtr joint = model.getJoint(name);
    std::vector<std::string> off;
    for (const auto& [n, j] : model.joints_)
      if (j && movable(*j) && !chain_names.count(n)) off.push_back(n);
    if (!joint)
      throw ConfigError(fmt::format("{}: --freeze: joint '{}' does not exist; the moving joints off the chain are {}",
                                    path, name, off.empty() ? std::string("none") : name_list_of(off, 40)));
    if (chain_names.count(name))
      throw ConfigError(
          fmt::format("{}: --freeze: joint '{}' is on the chain '{}' -> '{}'; only joints off it are "
                      "frozen (the moving joints off the chain are {})",
                      path, name, root, tip, off.empty() ? std::string("none") : name_list_of(off, 40)));
    if (!movable(*joint))
      throw ConfigError(
          fmt::format("{}: --freeze: joint '{}' has type {}; expected a revolute, continuous or "
                      "prismatic joint",
                      path, name, urdf_type_name(joint->type)));
    if (!std::isfinite(value) || (joint->type != urdf::Joint::CONTINUOUS && joint->limits &&
                                  (value < joint->limits->lower || value > joint->limits->upper)))
      throw ConfigError(fmt::format("{}: --freeze: joint '{}' at {}: expected a value within its limits [{}, {}]", path,
                                    name, value, joint->limits ? joint->limits->lower : 0.0,
                                    joint->limits ? joint->limits->upper : 0.0));
  }

  std::optional<std::size_t> moving;  // the last moving link; none: still on the ground
  auto current = [&]() -> LinkInertial& { return robot.links[*moving].inertial; };
  Eigen::Isometry3d pending = Eigen::Isometry3d::Identity();  // the current link's frame in current's
  auto merge_branches = [&](const urdf::Link& link, const urdf::Joint* next) {
    if (!moving) return;
    for (const auto& joint : link.child_joints) {
      if (joint.get() == next) continue;
      const auto child = child_of(link, *joint);
      if (!child) continue;
      const auto frozen = chain.freeze.find(joint->name);
      const Eigen::Isometry3d pose = pending * to_eigen(joint->parent_to_joint_origin_transform) *
                                     joint_motion(*joint, frozen == chain.freeze.end() ? 0.0 : frozen->second);
      LinkInertial part;
      if (link_inertial(*child, &part)) current() = combine_inertials(current(), moved(part, pose));
      merge_subtree(*child, pose, chain.freeze, &current());
    }
  };
  urdf::LinkConstSharedPtr link = model.getLink(root);
  for (const urdf::JointConstSharedPtr& next : on_chain) {
    merge_branches(*link, next.get());
    const auto child = child_of(*link, *next);
    if (!child) throw ConfigError(fmt::format("{}: joint '{}' has no child link", path, next->name));
    const Eigen::Isometry3d origin = to_eigen(next->parent_to_joint_origin_transform);
    link = child;
    if (next->type == urdf::Joint::FIXED) {
      pending = pending * origin;
      LinkInertial part;
      if (moving && link_inertial(*child, &part)) current() = combine_inertials(current(), moved(part, pending));
      continue;
    }
    if (!movable(*next))
      throw ConfigError(
          fmt::format("{}: joint '{}' (link '{}') has type {}; expected revolute, continuous, prismatic "
                      "or fixed",
                      path, next->name, child->name, urdf_type_name(next->type)));
    LinkDescription out;
    out.name = child->name;
    out.joint = next->name;
    out.type = next->type == urdf::Joint::PRISMATIC ? JointType::kPrismatic : JointType::kRevolute;
    out.before_joint = pending * origin;
    out.axis = Eigen::Vector3d(next->axis.x, next->axis.y, next->axis.z);
    if (out.axis.norm() < 1e-12)
      throw ConfigError(fmt::format("{}: joint '{}' (link '{}'): the axis is zero", path, next->name, child->name));
    out.axis.normalize();
    if (!link_inertial(*child, &out.inertial))
      throw ConfigError(
          fmt::format("{}: link '{}' has no <inertial> block; expected <mass> and <inertia> for every "
                      "link moved by a joint",
                      path, child->name));
    if (next->type == urdf::Joint::CONTINUOUS || !next->limits) {
      out.lower = -std::numbers::pi;
      out.upper = std::numbers::pi;
    } else {
      out.lower = next->limits->lower;
      out.upper = next->limits->upper;
    }
    if (next->limits && next->limits->velocity > 0.0) out.velocity_limit = next->limits->velocity;
    if (next->dynamics) {
      out.viscous = next->dynamics->damping;
      out.coulomb_positive = next->dynamics->friction;
      out.coulomb_negative = -next->dynamics->friction;
    }
    robot.links.push_back(out);
    moving = robot.links.size() - 1;
    pending = Eigen::Isometry3d::Identity();
  }
  merge_branches(*link, nullptr);
  if (robot.links.empty())
    throw ConfigError(fmt::format("{}: the chain '{}' -> '{}' has no moving joints", path, root, tip));
}

// Collects urdfdom's console messages so a parse failure can quote them in one error.
class CollectMessages : public console_bridge::OutputHandler {
 public:
  CollectMessages() { console_bridge::useOutputHandler(this); }
  ~CollectMessages() override { console_bridge::restorePreviousOutputHandler(); }
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) messages_ += (messages_.empty() ? "" : "; ") + text;
  }
  const std::string& messages() const { return messages_; }

 private:
  std::string messages_;
};

// urdfdom rejects a joint type it does not know without saying which link; find it ourselves.
std::string diagnose_urdf(const std::string& text, const std::string& messages) {
  if (text.find("<!ENTITY") != std::string::npos || text.find("<!DOCTYPE") != std::string::npos)
    return "the URDF has a <!DOCTYPE> or <!ENTITY> declaration, which URDF readers do not expand; expected plain "
           "XML (expand the entities first)";
  if (text.find("xmlns:xacro") != std::string::npos || text.find("<xacro:") != std::string::npos)
    return "this is a xacro file, not a URDF; expected its expansion (xacro FILE > robot.urdf)";
  static const std::set<std::string> known = {"revolute", "continuous", "prismatic", "floating", "planar", "fixed"};
  const std::regex joint_re(R"(<joint\b([^>]*)>([\s\S]*?)</joint>)");
  const std::regex name_re(R"(\bname\s*=\s*["']([^"']*)["'])");
  const std::regex type_re(R"(\btype\s*=\s*["']([^"']*)["'])");
  const std::regex child_re(R"(<child\b[^>]*\blink\s*=\s*["']([^"']*)["'])");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), joint_re); it != std::sregex_iterator(); ++it) {
    const std::string attributes = (*it)[1], body = (*it)[2];
    std::smatch name, type, child;
    std::regex_search(attributes, name, name_re);
    if (!std::regex_search(attributes, type, type_re)) continue;
    if (known.count(type[1])) continue;
    std::regex_search(body, child, child_re);
    return fmt::format(
        "joint '{}' (link '{}') has unknown type \"{}\"; expected revolute, continuous, prismatic or "
        "fixed",
        name.size() > 1 ? std::string(name[1]) : "?", child.size() > 1 ? std::string(child[1]) : "?",
        std::string(type[1]));
  }
  return "the URDF does not parse" + (messages.empty() ? std::string() : " (urdfdom: " + messages + ")");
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

// A URDF and what it cannot carry: [urdf] file (relative to the overlay), name, source, root, tip,
// freeze = { joint = value }; [[joint]] name with the actuator keys (armature for G^2 Jm); [payload].
RobotFile parse_overlay(const toml::table& root, const std::string& text, const std::string& path) {
  for (const auto& [key, node] : root)
    if (key.str() != "urdf" && key.str() != "joint" && key.str() != "payload")
      throw ConfigError(fmt::format(
          "{}: unknown table '{}' in a URDF overlay; expected [urdf], [[joint]] and [payload]", path, key.str()));
  const toml::table* urdf_table = root["urdf"].as_table();
  if (!urdf_table) throw ConfigError(fmt::format("{}: [urdf] is not a table", path));
  LinkReader in(path, *urdf_table, "[urdf]");
  in.check_keys({"file", "name", "source", "root", "tip", "freeze"});
  const std::string file_key = in.text("file", "");
  if (file_key.empty()) in.fail("file", "the URDF's path, relative to this file (missing)");
  const std::filesystem::path urdf_path = std::filesystem::path(file_key).is_absolute()
                                              ? std::filesystem::path(file_key)
                                              : std::filesystem::path(path).parent_path() / file_key;
  if (!std::filesystem::is_regular_file(urdf_path))
    in.fail("file", fmt::format("an existing URDF file; '{}' does not exist", urdf_path.string()));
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
  RobotFile file = load_robot_urdf(urdf_path.string(), chain);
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
      entry.check_keys({"name", "armature", "motor_inertia", "gear_ratio", "viscous", "coulomb", "motor_viscous",
                        "motor_coulomb", "velocity_limit"});
      const std::string name = entry.text("name", "");
      auto it = std::find_if(file.robot.links.begin(), file.robot.links.end(),
                             [&](const LinkDescription& l) { return l.joint == name; });
      if (it == file.robot.links.end()) {
        std::vector<std::string> names;
        for (const LinkDescription& l : file.robot.links) names.push_back(l.joint);
        entry.fail("name", fmt::format("a joint of the chain, one of {}; got '{}'", name_list_of(names, 40), name));
      }
      if (!seen.insert(name).second) entry.fail("name", fmt::format("each joint once; '{}' is listed twice", name));
      read_actuator(LinkReader(path, *table, fmt::format("[[joint]] '{}'", name)), "armature", *it);
    }
  }
  if (const toml::table* payload = root["payload"].as_table()) read_payload(path, *payload, file);
  check_robot(path, file.robot);
  return file;
}

RobotFile parse_robot_toml(const std::string& text, const std::string& path) {
  toml::table root = parse_toml(path, text);
  if (root.contains("urdf")) return parse_overlay(root, text, path);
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

RobotFile load_robot_urdf(const std::string& path, const UrdfChain& chain) {
  return parse_robot_urdf(read_text(path), path, chain);
}

RobotFile parse_robot_urdf(const std::string& text, const std::string& path, const UrdfChain& chain) {
  // urdfdom builds (and frees) the link tree recursively: bound its size before it sees the text.
  std::size_t link_elements = 0;
  for (std::size_t at = text.find("<link"); at != std::string::npos; at = text.find("<link", at + 5)) ++link_elements;
  if (link_elements > kMaxUrdfLinks)
    throw ConfigError(fmt::format("{}: {} <link> elements; dyra reads URDFs of at most {} links", path, link_elements,
                                  kMaxUrdfLinks));
  urdf::ModelInterfaceSharedPtr model;
  std::string messages;
  {
    CollectMessages collect;
    model = urdf::parseURDF(text);
    messages = collect.messages();
  }
  if (!model || !model->getRoot()) throw ConfigError(fmt::format("{}: {}", path, diagnose_urdf(text, messages)));
  try {
    // urdfdom logs some errors and carries on: a bad <inertia> value or a missing <mass> becomes 0.
    if (!messages.empty()) {
      const bool xacro = text.find("xmlns:xacro") != std::string::npos || text.find("<xacro:") != std::string::npos;
      throw ConfigError(fmt::format(
          "{}: {}", path,
          xacro ? diagnose_urdf(text, messages) : fmt::format("the URDF has errors (urdfdom: {})", messages)));
    }
    validate_urdf_graph(path, *model);
  } catch (const ConfigError&) {
    // urdfdom links children by shared_ptr: a cycle in a rejected graph would keep its links alive.
    for (auto& [name, link] : model->links_)
      if (link) link->child_links.clear(), link->child_joints.clear();
    throw;
  }
  RobotFile file;
  file.path = path;
  file.hash = fnv1a_hex(text);
  file.robot.name = model->getName();
  file.robot.source = path;
  file.robot.gravity = Eigen::Vector3d(0.0, 0.0, -9.81);  // URDF has no gravity; the usual z-up world

  walk_chain(path, *model, chain, file.robot);
  check_robot(path, file.robot);
  return file;
}

RobotFile load_robot_file(const std::string& path, const UrdfChain& chain) {
  if (ends_with(path, ".urdf") || ends_with(path, ".xml")) return load_robot_urdf(path, chain);
  if (!chain.empty())
    throw ConfigError(
        fmt::format("{}: --root, --tip and --freeze select a URDF's chain; this is a TOML model (an "
                    "overlay names its URDF's chain in its [urdf] table)",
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

std::map<std::string, double> parse_freeze_list(const std::string& text, const std::string& option) {
  std::map<std::string, double> freeze;
  std::size_t start = 0;
  while (start <= text.size() && !text.empty()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string part = text.substr(start, comma - start);
    const std::size_t eq = part.find('=');
    double value = 0.0;
    std::size_t used = 0;
    bool ok = eq != std::string::npos && eq > 0 && eq + 1 < part.size();
    if (ok) {
      try {
        value = std::stod(part.substr(eq + 1), &used);
        ok = used == part.size() - eq - 1 && std::isfinite(value);
      } catch (const std::exception&) {
        ok = false;
      }
    }
    if (!ok) throw ConfigError(fmt::format("{} '{}': '{}': expected joint=value (rad or m)", option, text, part));
    if (!freeze.emplace(part.substr(0, eq), value).second)
      throw ConfigError(fmt::format("{} '{}': joint '{}' listed twice", option, text, part.substr(0, eq)));
    start = comma + 1;
  }
  return freeze;
}

RobotDescription robot_with_file_payload(const RobotFile& file) {
  if (!file.has_payload) return file.robot;
  return with_payload(file.robot, file.payload_mass, file.payload_offset);
}

}  // namespace dyra
