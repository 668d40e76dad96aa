// URDF models: the link tree checked, the arm's chain picked (root, tip, frozen branches) and read
// into a RobotDescription, fixed and frozen links merged into the moving link they hang from.

#include "dyra/io/urdf_file.hpp"

#include <console_bridge/console.h>
#include <fmt/format.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <regex>
#include <set>
#include <sstream>

#include "dyra/io/input_file.hpp"
#include "io/model_file_checks.hpp"

namespace dyra {

using namespace model_file_checks;

namespace {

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
      if (link_inertial(*child, &part)) *inertial = combine_inertials(*inertial, moved_inertial(part, child_pose));
      stack.emplace_back(child.get(), child_pose);
    }
  }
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
                RobotDescription& robot, std::vector<ModelWarning>* warnings) {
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
  std::vector<std::string> off;
  for (const auto& [n, j] : model.joints_)
    if (j && movable(*j) && !chain_names.count(n)) off.push_back(n);
  const std::string off_list = off.empty() ? std::string("none") : name_list_of(off, 40);
  auto freeze_error = [&](const std::string& name, const std::string& problem) {
    return ConfigError(fmt::format("{}: --freeze: joint '{}' {}", path, name, problem));
  };
  for (const auto& [name, value] : chain.freeze) {
    const urdf::JointConstSharedPtr joint = model.getJoint(name);
    if (!joint) throw freeze_error(name, "does not exist; the moving joints off the chain are " + off_list);
    if (chain_names.count(name))
      throw freeze_error(name, fmt::format("is on the chain '{}' -> '{}'; only joints off it are frozen (the moving "
                                           "joints off the chain are {})",
                                           root, tip, off_list));
    if (!movable(*joint))
      throw freeze_error(name, fmt::format("has type {}; expected a revolute, continuous or prismatic joint",
                                           urdf_type_name(joint->type)));
    if (!std::isfinite(value) || (joint->type != urdf::Joint::CONTINUOUS && joint->limits &&
                                  (value < joint->limits->lower || value > joint->limits->upper)))
      throw freeze_error(
          name, fmt::format("at {}: expected a value within its limits [{}, {}]", value,
                            joint->limits ? joint->limits->lower : 0.0, joint->limits ? joint->limits->upper : 0.0));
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
      if (link_inertial(*child, &part)) current() = combine_inertials(current(), moved_inertial(part, pose));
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
      if (moving && link_inertial(*child, &part))
        current() = combine_inertials(current(), moved_inertial(part, pending));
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
    // <limit lower="0" upper="0"> (the URDF's defaults, which exporters leave as placeholders) is no
    // range: a revolute joint is then searched over one full turn and a prismatic one refused;
    // velocity="0" is no velocity limit. Each is a warning naming the joint.
    const bool placeholder =
        next->type == urdf::Joint::REVOLUTE && next->limits && next->limits->lower == next->limits->upper;
    if (next->type == urdf::Joint::PRISMATIC && next->limits && next->limits->lower == next->limits->upper)
      throw ConfigError(
          fmt::format("{}: joint '{}' (prismatic) has <limit lower=\"{}\" upper=\"{}\">: no range to search; expected "
                      "lower < upper, here or in an overlay's [[joint]] limits",
                      path, next->name, next->limits->lower, next->limits->upper));
    if (next->type == urdf::Joint::CONTINUOUS || !next->limits || placeholder) {
      out.lower = -std::numbers::pi;
      out.upper = std::numbers::pi;
      out.continuous = next->type != urdf::Joint::PRISMATIC;
    } else {
      out.lower = next->limits->lower;
      out.upper = next->limits->upper;
    }
    if (placeholder)
      warnings->push_back({ModelWarning::kPositionLimit, next->name,
                           fmt::format("joint '{}': <limit lower=\"{}\" upper=\"{}\"> is no range (the URDF defaults); "
                                       "read as one full turn, [-pi, pi]; give its limits in an overlay's [[joint]]",
                                       next->name, next->limits->lower, next->limits->upper)});
    if (next->limits && next->limits->velocity > 0.0) out.velocity_limit = next->limits->velocity;
    if (next->type != urdf::Joint::FIXED && next->limits && next->limits->velocity == 0.0)
      warnings->push_back({ModelWarning::kVelocityLimit, next->name,
                           fmt::format("joint '{}': velocity=\"0\" read as no velocity limit (v_max then falls back to "
                                       "its default); give velocity_limit in an overlay's [[joint]]",
                                       next->name)});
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

}  // namespace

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

  walk_chain(path, *model, chain, file.robot, &file.warnings);
  check_robot(path, file.robot);
  return file;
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

const RequestOptions<UrdfChain>& urdf_chain_options() {
  static const RequestOptions<UrdfChain> options = {
      {{.flag = "--root",
        .keyword = "root",
        .help = "URDF or MJCF model: the chain's first link or body (default: the root, MJCF's world)"},
       &UrdfChain::root},
      {{.flag = "--tip",
        .keyword = "tip",
        .help = "URDF or MJCF model: the chain's last link or body (default: the end of the only moving chain)"},
       &UrdfChain::tip},
      {{.flag = "--freeze",
        .keyword = "freeze",
        .help = "URDF or MJCF model: joints off the chain at these values, joint=value,... (rad or m; default 0, MJCF: "
                "the joint's ref)"},
       &UrdfChain::freeze},
  };
  return options;
}

}  // namespace dyra
