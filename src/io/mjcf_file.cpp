// MJCF arms: MuJoCo compiles the file, then the chain root -> tip is read from the compiled model
// (frames, inertials, joints) into a RobotDescription, welded bodies and frozen branches merged into
// the moving link they hang from, as for a URDF.

#include "dyra/io/mjcf_file.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <optional>
#include <set>

#include "dyra/io/input_file.hpp"
#include "io/model_file_checks.hpp"
#include "robot/mujoco_model.hpp"

namespace dyra {

using namespace model_file_checks;

namespace {

Eigen::Isometry3d pose(const mjtNum* pos, const mjtNum* quat) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(pos[0], pos[1], pos[2]));
  t.rotate(Eigen::Quaterniond(quat[0], quat[1], quat[2], quat[3]).normalized());
  return t;
}

Eigen::Isometry3d body_pose(const mjModel& m, int b) { return pose(m.body_pos + 3 * b, m.body_quat + 4 * b); }

Eigen::Isometry3d translation(const Eigen::Vector3d& v) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(v);
  return t;
}

Eigen::Vector3d vec3(const mjtNum* v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

// The body's inertial in its own frame.
LinkInertial body_inertial(const mjModel& m, int b) {
  LinkInertial out;
  out.mass = m.body_mass[b];
  const Eigen::Isometry3d frame = pose(m.body_ipos + 3 * b, m.body_iquat + 4 * b);
  out.com = frame.translation();
  out.inertia = frame.linear() * vec3(m.body_inertia + 3 * b).asDiagonal() * frame.linear().transpose();
  return out;
}

// The body frame after joint j moved by `value` from its reference: MuJoCo's hinge turns about the
// axis through the anchor pos by value - qpos0, a slide moves along the axis by as much.
Eigen::Isometry3d joint_motion(const mjModel& m, int j, double value) {
  const double by = value - m.qpos0[m.jnt_qposadr[j]];
  const Eigen::Vector3d axis = vec3(m.jnt_axis + 3 * j).normalized();
  if (m.jnt_type[j] == mjJNT_SLIDE) return translation(by * axis);
  const Eigen::Vector3d anchor = vec3(m.jnt_pos + 3 * j);
  return translation(anchor) * Eigen::AngleAxisd(by, axis) * translation(-anchor);
}

const char* joint_type_name(int type) {
  switch (type) {
    case mjJNT_FREE:
      return "free";
    case mjJNT_BALL:
      return "ball";
    case mjJNT_SLIDE:
      return "slide";
    case mjJNT_HINGE:
      return "hinge";
  }
  return "unknown";
}

class MjcfChain {
 public:
  MjcfChain(const std::string& path, const mjModel& m, const UrdfChain& chain) : path_(path), m_(m), chain_(chain) {
    children_.resize(m.nbody);
    for (int b = 1; b < m.nbody; ++b) children_[m.body_parentid[b]].push_back(b);
  }

  void read(RobotDescription& robot, std::vector<ModelWarning>* warnings) {
    const int root = find_root();
    const int tip = find_tip(root);
    if (tip == root)
      throw ConfigError(fmt::format("{}: tip body '{}' is the root; expected a body below it", path_, body(root)));
    std::vector<int> on_chain;  // tip up to (not including) root, then reversed
    for (int b = tip; b != root; b = m_.body_parentid[b]) {
      if (b == 0)
        throw ConfigError(
            fmt::format("{}: tip body '{}' is not below root body '{}'; expected a tip in the root's "
                        "subtree (candidates: {})",
                        path_, body(tip), body(root), name_list_of(candidate_tips(root))));
      on_chain.push_back(b);
    }
    std::reverse(on_chain.begin(), on_chain.end());
    std::set<int> chain_bodies(on_chain.begin(), on_chain.end());
    for (int b : on_chain)
      for (int k = 0; k < m_.body_jntnum[b]; ++k) chain_joints_.insert(m_.body_jntadr[b] + k);
    check_joints(root);
    check_freeze();
    check_couplings(root);
    robot.gravity = gravity_in(root);

    std::optional<std::size_t> moving;
    Eigen::Isometry3d pending = Eigen::Isometry3d::Identity();  // the body frame in the current link's
    auto merge = [&](int b, const Eigen::Isometry3d& at) {
      if (moving)
        robot.links[*moving].inertial =
            combine_inertials(robot.links[*moving].inertial, moved_inertial(body_inertial(m_, b), at));
    };
    auto merge_branches = [&](int b, int next) {
      for (int c : children_[b])
        if (c != next) merge_frozen_subtree(c, pending, moving ? &robot.links[*moving].inertial : nullptr);
    };
    merge_branches(root, on_chain.front());
    for (std::size_t i = 0; i < on_chain.size(); ++i) {
      const int b = on_chain[i];
      const int next = i + 1 < on_chain.size() ? on_chain[i + 1] : -1;
      pending = pending * body_pose(m_, b);
      if (m_.body_jntnum[b] == 0) {
        merge(b, pending);
        merge_branches(b, next);
        continue;
      }
      for (int k = 0; k < m_.body_jntnum[b]; ++k) {
        const int j = m_.body_jntadr[b] + k;
        robot.links.push_back(link(b, j, pending));
        moving = robot.links.size() - 1;
        pending = Eigen::Isometry3d::Identity();
      }
      merge(b, pending);
      merge_branches(b, next);
    }
    if (robot.links.empty())
      throw ConfigError(
          fmt::format("{}: the chain '{}' -> '{}' has no hinge or slide joints", path_, body(root), body(tip)));
    (void)warnings;
  }

 private:
  std::string body(int b) const { return mujoco::name_of(m_, mjOBJ_BODY, b); }
  std::string joint(int j) const { return mujoco::name_of(m_, mjOBJ_JOINT, j); }

  std::vector<std::string> all_bodies() const {
    std::vector<std::string> names;
    for (int b = 0; b < m_.nbody; ++b) names.push_back(body(b));
    return names;
  }

  bool in_subtree(int b, int root) const {
    for (; b > 0; b = m_.body_parentid[b])
      if (b == root) return true;
    return b == root;
  }

  // Whether a joint moves the body: one on it or on a body above it.
  bool moved_by_joints(int b) const {
    for (; b > 0; b = m_.body_parentid[b])
      if (m_.body_jntnum[b] > 0) return true;
    return false;
  }

  bool jointed_below(int b) const {
    for (int c : children_[b])
      if (m_.body_jntnum[c] > 0 || jointed_below(c)) return true;
    return false;
  }

  int find_body(const std::string& name, const char* what) const {
    const int b = mj_name2id(&m_, mjOBJ_BODY, name.c_str());
    if (b < 0)
      throw ConfigError(fmt::format("{}: {} body '{}' does not exist; the bodies are {}", path_, what, name,
                                    name_list_of(all_bodies(), 40)));
    return b;
  }

  int find_root() const {
    const int root = chain_.root.empty() ? 0 : find_body(chain_.root, "root");
    if (moved_by_joints(root))
      throw ConfigError(
          fmt::format("{}: root body '{}' is moved by joints; expected a body fixed to the world", path_, body(root)));
    return root;
  }

  // Bodies that end a moving chain below `root`: moved by a joint of their own, none below them.
  std::vector<std::string> candidate_tips(int root) const {
    std::vector<std::string> tips;
    for (int b = 1; b < m_.nbody; ++b)
      if (b != root && in_subtree(b, root) && m_.body_jntnum[b] > 0 && !jointed_below(b)) tips.push_back(body(b));
    std::sort(tips.begin(), tips.end());
    return tips;
  }

  int find_tip(int root) const {
    if (!chain_.tip.empty()) return find_body(chain_.tip, "tip");
    const std::vector<std::string> tips = candidate_tips(root);
    if (tips.empty()) throw ConfigError(fmt::format("{}: no joints below body '{}'", path_, body(root)));
    if (tips.size() > 1)
      throw ConfigError(fmt::format(
          "{}: the tree below '{}' has {} moving chains, ending at {}; expected a serial chain: pick the arm's with "
          "--tip BODY (or tip in an overlay's [mjcf] table); the joints off it are frozen (--freeze joint=value, "
          "default the joint's reference position) and their bodies merged into the chain",
          path_, body(root), tips.size(), name_list_of(tips)));
    return mj_name2id(&m_, mjOBJ_BODY, tips.front().c_str());
  }

  void check_joints(int root) const {
    for (int j = 0; j < m_.njnt; ++j) {
      const int b = m_.jnt_bodyid[j];
      if (!in_subtree(b, root) || b == root) continue;
      const int type = m_.jnt_type[j];
      if (type == mjJNT_FREE || type == mjJNT_BALL)
        throw ConfigError(fmt::format(
            "{}: joint '{}' (body '{}') is a {} joint; expected hinge and slide joints only (a serial arm; pick the "
            "arm's subtree with --root BODY when the file holds other objects)",
            path_, joint(j), body(b), joint_type_name(type)));
      if (chain_joints_.count(j) && m_.jnt_stiffness[j] != 0.0)
        throw ConfigError(
            fmt::format("{}: joint '{}' (body '{}') has stiffness {}; dyra's robot model has no joint "
                        "springs: expected stiffness 0 on the chain's joints",
                        path_, joint(j), body(b), m_.jnt_stiffness[j]));
    }
  }

  void check_freeze() const {
    std::vector<std::string> off;
    for (int j = 0; j < m_.njnt; ++j)
      if (!chain_joints_.count(j)) off.push_back(joint(j));
    const std::string off_list = off.empty() ? std::string("none") : name_list_of(off, 40);
    for (const auto& frozen : chain_.freeze) {
      const std::string& name = frozen.first;
      const double value = frozen.second;
      const int j = mj_name2id(&m_, mjOBJ_JOINT, name.c_str());
      auto fail = [&](const std::string& problem) {
        return ConfigError(fmt::format("{}: --freeze: joint '{}' {}", path_, name, problem));
      };
      if (j < 0) throw fail("does not exist; the joints off the chain are " + off_list);
      if (chain_joints_.count(j))
        throw fail("is on the chain; only joints off it are frozen (the joints off the chain are " + off_list + ")");
      if (!std::isfinite(value) ||
          (m_.jnt_limited[j] && (value < m_.jnt_range[2 * j] || value > m_.jnt_range[2 * j + 1])))
        throw fail(fmt::format("at {}: expected a value within its range [{}, {}]", value, m_.jnt_range[2 * j],
                               m_.jnt_range[2 * j + 1]));
    }
  }

  // Tendons and equality constraints couple joints or bodies, which dyra's serial model cannot.
  // Refused where they act on the chain's joints or on bodies the joints move; elsewhere (a fixed
  // tendon between frozen fingers) they act on nothing that moves.
  void check_couplings(int root) const {
    auto on_moving_body = [&](int b) { return b >= 0 && in_subtree(b, root) && moved_by_joints(b); };
    for (int t = 0; t < m_.ntendon; ++t) {
      for (int w = m_.tendon_adr[t]; w < m_.tendon_adr[t] + m_.tendon_num[t]; ++w) {
        const int type = m_.wrap_type[w], id = m_.wrap_objid[w];
        const bool acts = type == mjWRAP_JOINT                                 ? chain_joints_.count(id) > 0
                          : type == mjWRAP_SITE                                ? on_moving_body(m_.site_bodyid[id])
                          : (type == mjWRAP_SPHERE || type == mjWRAP_CYLINDER) ? on_moving_body(m_.geom_bodyid[id])
                                                                               : false;
        if (acts)
          throw ConfigError(
              fmt::format("{}: tendon '{}' acts on the arm's {}; expected no tendons on the chain (dyra's "
                          "model is a serial chain of rigid bodies)",
                          path_, mujoco::name_of(m_, mjOBJ_TENDON, t),
                          type == mjWRAP_JOINT ? "joint '" + joint(id) + "'" : "moving bodies"));
      }
    }
    for (int e = 0; e < m_.neq; ++e) {
      if (!m_.eq_active[e]) continue;
      const int type = m_.eq_type[e], a = m_.eq_obj1id[e], b = m_.eq_obj2id[e];
      bool acts = false;
      if (type == mjEQ_JOINT)
        acts = chain_joints_.count(a) > 0 || (b >= 0 && chain_joints_.count(b) > 0);
      else if (type == mjEQ_CONNECT || type == mjEQ_WELD)
        acts = on_moving_body(a) || on_moving_body(b);
      if (acts)
        throw ConfigError(
            fmt::format("{}: equality constraint '{}' acts on the arm; expected no equality "
                        "constraints on the chain's joints or moving bodies",
                        path_, mujoco::name_of(m_, mjOBJ_EQUALITY, e)));
    }
  }

  Eigen::Vector3d gravity_in(int root) const {
    if (m_.opt.disableflags & mjDSBL_GRAVITY) return Eigen::Vector3d::Zero();
    Eigen::Isometry3d world_root = Eigen::Isometry3d::Identity();
    for (int b = root; b > 0; b = m_.body_parentid[b]) world_root = body_pose(m_, b) * world_root;
    return world_root.linear().transpose() * vec3(m_.opt.gravity);
  }

  // Adds body `b` and its subtree, joints frozen, placed at parent_frame * pose(b), to `inertial`.
  void merge_frozen_subtree(int b, const Eigen::Isometry3d& parent_frame, LinkInertial* inertial) const {
    Eigen::Isometry3d frame = parent_frame * body_pose(m_, b);
    for (int k = 0; k < m_.body_jntnum[b]; ++k) {
      const int j = m_.body_jntadr[b] + k;
      const auto frozen = chain_.freeze.find(joint(j));
      frame = frame * joint_motion(m_, j, frozen == chain_.freeze.end() ? m_.qpos0[m_.jnt_qposadr[j]] : frozen->second);
    }
    if (inertial) *inertial = combine_inertials(*inertial, moved_inertial(body_inertial(m_, b), frame));
    for (int c : children_[b]) merge_frozen_subtree(c, frame, inertial);
  }

  // Joint j of body b as a link: before it the body's frame (`prefix`: from the previous
  // link's frame) moved to the joint's reference, after it back to the body frame. The body's inertia
  // goes to its last joint's link (the caller merges it); the earlier ones are massless.
  LinkDescription link(int b, int j, const Eigen::Isometry3d& prefix) const {
    LinkDescription out;
    out.name = m_.body_jntnum[b] == 1 ? body(b) : fmt::format("{} ({})", body(b), joint(j));
    out.joint = joint(j);
    out.type = m_.jnt_type[j] == mjJNT_SLIDE ? JointType::kPrismatic : JointType::kRevolute;
    out.axis = vec3(m_.jnt_axis + 3 * j);
    if (out.axis.norm() < 1e-12)
      throw ConfigError(fmt::format("{}: joint '{}' (body '{}'): the axis is zero", path_, joint(j), body(b)));
    out.axis.normalize();
    const double ref = m_.qpos0[m_.jnt_qposadr[j]];
    if (out.type == JointType::kPrismatic) {
      out.before_joint = prefix * translation(-ref * out.axis);
    } else {
      const Eigen::Vector3d anchor = vec3(m_.jnt_pos + 3 * j);
      out.before_joint = prefix * translation(anchor) * Eigen::AngleAxisd(-ref, out.axis);
      out.after_joint = translation(-anchor);
    }
    out.inertial.mass = 0.0;
    out.inertial.com.setZero();
    out.inertial.inertia.setZero();
    const int dof = m_.jnt_dofadr[j];
    out.rotor_inertia = m_.dof_armature[dof];
    out.viscous = m_.dof_damping[dof];
    out.coulomb_positive = m_.dof_frictionloss[dof];
    out.coulomb_negative = -m_.dof_frictionloss[dof];
    if (m_.jnt_limited[j]) {
      out.lower = m_.jnt_range[2 * j];
      out.upper = m_.jnt_range[2 * j + 1];
    } else if (out.type == JointType::kRevolute) {
      out.lower = -std::numbers::pi;
      out.upper = std::numbers::pi;
      out.continuous = true;
    } else {
      throw ConfigError(
          fmt::format("{}: joint '{}' (slide, body '{}') has no range; expected limited=\"true\" and a "
                      "range (or autolimits) for a slide joint, here or in an overlay's [[joint]] limits",
                      path_, joint(j), body(b)));
    }
    return out;
  }

  const std::string& path_;
  const mjModel& m_;
  const UrdfChain& chain_;
  std::vector<std::vector<int>> children_;
  std::set<int> chain_joints_;
};

RobotFile read_compiled(mujoco::Compiled compiled, const std::string& text, const std::string& path,
                        const UrdfChain& chain) {
  if (!compiled.model)
    throw ConfigError(fmt::format("{}: MuJoCo {} rejected the file: \"{}\"", path, mujoco::version(), compiled.error));
  const mjModel& m = *compiled.model;
  RobotFile file;
  file.path = path;
  file.hash = fnv1a_hex(text);
  const char* model_name = m.names;  // the model's name is the first in the names buffer
  file.robot.name = model_name && model_name[0] ? model_name : std::filesystem::path(path).stem().string();
  file.robot.source = path;
  for (const std::string& w : compiled.warnings)
    file.warnings.push_back({ModelWarning::kEngine, "", fmt::format("MuJoCo {}: {}", mujoco::version(), w)});
  MjcfChain(path, m, chain).read(file.robot, &file.warnings);
  check_robot(path, file.robot);
  return file;
}

}  // namespace

bool is_mjcf_text(const std::string& text) {
  std::size_t at = 0;
  while (true) {
    at = text.find('<', at);
    if (at == std::string::npos) return false;
    if (text.compare(at, 4, "<!--") == 0) {
      at = text.find("-->", at);
      if (at == std::string::npos) return false;
      continue;
    }
    if (text.compare(at, 2, "<?") == 0 || text.compare(at, 2, "<!") == 0) {
      ++at;
      continue;
    }
    return text.compare(at, 7, "<mujoco") == 0 &&
           (at + 7 >= text.size() || !std::isalnum(static_cast<unsigned char>(text[at + 7])));
  }
}

RobotFile load_robot_mjcf(const std::string& path, const UrdfChain& chain) {
  const std::string text = read_text(path);
  return read_compiled(mujoco::compile_file(path), text, path, chain);
}

RobotFile parse_robot_mjcf(const std::string& text, const std::string& origin, const UrdfChain& chain) {
  const std::string name = std::filesystem::path(origin).filename().string();
  return read_compiled(mujoco::compile_text(text, name.empty() ? "model.xml" : name), text, origin, chain);
}

}  // namespace dyra
