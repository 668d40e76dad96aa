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
// Overlay (models/ur5_overlay.toml, models/panda_overlay.toml, models/iiwa14_overlay.toml):
//   [urdf]    file (relative to the overlay), name, source, root, tip, freeze = { joint = value }
//   or [mjcf] the same keys for an MJCF file (root, tip name bodies)
//   [[joint]] name (a joint of the chain), armature (G^2 Jm at the joint) or motor_inertia with
//             gear_ratio, viscous, coulomb, motor_viscous, motor_coulomb, velocity_limit,
//             limits = [lo, hi] (rad or m) or limits_deg: each key given replaces the URDF's value
//   [payload] as above

#include <map>
#include <string>
#include <vector>

#include "dyra/io/input_error.hpp"
#include "dyra/io/model_file.hpp"
#include "dyra/io/urdf_file.hpp"
#include "dyra/robot/bounds.hpp"
#include "dyra/robot/robot.hpp"

namespace dyra {

// By extension: .urdf is read as URDF; .xml (or .mjcf) as MJCF when its root element is <mujoco>
// (mjcf_file.hpp), else as URDF; anything else as TOML (a DH model, or an overlay on a URDF or an
// MJCF when it has a [urdf] or [mjcf] table). `chain` applies to a URDF or MJCF given directly.
RobotFile load_robot_file(const std::string& path, const UrdfChain& chain = {});
RobotFile load_robot_toml(const std::string& path);
// The same from text already in memory; `origin` names it in messages and in RobotFile::path.
RobotFile parse_robot_toml(const std::string& text, const std::string& origin);

// A task trajectory for `dyra bounds --trajectory`:
//   [trajectory] q0 = [..] (rad) or q0_deg, amplitude = [..] (rad) or amplitude_deg,
//                frequency_hz = [..], duration = T (s, default 10)
SinusoidTrajectory load_trajectory_toml(const std::string& path, int dof);
SinusoidTrajectory parse_trajectory_toml(const std::string& text, const std::string& origin, int dof);

// The description with the file's payload (if any) added to the last link.
RobotDescription robot_with_file_payload(const RobotFile& file);

}  // namespace dyra
