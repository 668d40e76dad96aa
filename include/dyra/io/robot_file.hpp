#pragma once
// Robot model files: a DH table with link inertial parameters in TOML, a URDF, or a TOML overlay
// that names a URDF and adds what URDF cannot carry.
// Every error is a ConfigError naming the file, the link or joint, and what was expected.
//
// TOML (see models/*.toml for complete examples):
//   [robot]   name, source, convention = "dh" | "mdh", gravity = [gx, gy, gz]
//   [[link]]  name, joint, type = "revolute" | "prismatic", a, alpha, d, theta,
//             limits = [lo, hi] (rad or m) or limits_deg, mass, com = [x, y, z],
//             inertia = [Ixx, Iyy, Izz, Ixy, Iyz, Ixz] (about the centre of mass, link frame),
//             rotor_inertia or motor_inertia with gear_ratio (reflected G^2 Jm),
//             viscous / coulomb = [q' > 0, q' < 0] at the joint, or motor_viscous / motor_coulomb
//             at the motor (scaled by G^2 and |G|), velocity_limit (rad/s or m/s)
//   [payload] mass, offset = [x, y, z] in the last link frame (optional)
//
// Overlay (models/ur5_overlay.toml, models/panda_overlay.toml):
//   [urdf]    file (relative to the overlay), name, source, root, tip, freeze = { joint = value }
//   [[joint]] name (a joint of the chain), armature (G^2 Jm at the joint) or motor_inertia with
//             gear_ratio, viscous, coulomb, motor_viscous, motor_coulomb, velocity_limit,
//             limits = [lo, hi] (rad or m) or limits_deg: each key given replaces the URDF's value
//   [payload] as above

#include <map>
#include <string>
#include <vector>

#include "dyra/bounds.hpp"
#include "dyra/io/input_error.hpp"
#include "dyra/robot.hpp"

namespace dyra {

// What a model file holds that dyra reads in a documented way rather than literally: a URDF's
// placeholder <limit lower="0" upper="0"> on a revolute joint (one full turn) and velocity="0" (no
// velocity limit). The commands print each; an overlay's [[joint]] limits or velocity_limit for the
// joint replaces the placeholder and drops its warning.
struct ModelWarning {
  enum Kind { kPositionLimit, kVelocityLimit };
  Kind kind = kPositionLimit;
  std::string joint, message;
};

struct RobotFile {
  RobotDescription robot;
  std::vector<ModelWarning> warnings;
  bool has_payload = false;
  double payload_mass = 0.0;
  Eigen::Vector3d payload_offset = Eigen::Vector3d::Zero();
  std::string path;
  std::string hash;  // FNV-1a of the file's bytes, recorded in outputs
};

// Which chain of a URDF's tree is the arm, and where the joints off it stand. The chain runs from
// `root` (default: the URDF's root) to `tip` (default: the end of the only moving chain; with several
// the error lists them). Joints off the chain are frozen at `freeze` (default 0) and their links are
// merged into the chain link they hang from, as fixed links are. Gravity is -9.81 along the root
// frame's z; the last link's frame (the payload offset's) is the last moving joint's.
struct UrdfChain {
  std::string root, tip;
  std::map<std::string, double> freeze;  // joint name -> value (rad or m)
  bool empty() const { return root.empty() && tip.empty() && freeze.empty(); }
};

// By extension: .urdf (or .xml) is read as URDF, anything else as TOML (a DH model, or an overlay
// on a URDF when it has a [urdf] table). `chain` applies to a URDF given directly.
RobotFile load_robot_file(const std::string& path, const UrdfChain& chain = {});
RobotFile load_robot_toml(const std::string& path);
RobotFile load_robot_urdf(const std::string& path, const UrdfChain& chain = {});
// The same from text already in memory; `origin` names it in messages and in RobotFile::path.
RobotFile parse_robot_toml(const std::string& text, const std::string& origin);
RobotFile parse_robot_urdf(const std::string& text, const std::string& origin, const UrdfChain& chain = {});

// "joint=value,joint=value" (the --freeze flag) as a UrdfChain::freeze map; `option` names the flag.
std::map<std::string, double> parse_freeze_list(const std::string& text, const std::string& option);

// A task trajectory for `dyra bounds --trajectory`:
//   [trajectory] q0 = [..] (rad) or q0_deg, amplitude = [..] (rad) or amplitude_deg,
//                frequency_hz = [..], duration = T (s, default 10)
SinusoidTrajectory load_trajectory_toml(const std::string& path, int dof);
SinusoidTrajectory parse_trajectory_toml(const std::string& text, const std::string& origin, int dof);

// The description with the file's payload (if any) added to the last link.
RobotDescription robot_with_file_payload(const RobotFile& file);

}  // namespace dyra
