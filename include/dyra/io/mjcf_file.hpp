#pragma once
// MJCF arms (MuJoCo's XML, e.g. MuJoCo Menagerie's), read through MuJoCo's own compiler (libmujoco,
// Debian's 2.2.2).
// Every error is a ConfigError naming the file and the body, joint, tendon or constraint; a file
// MuJoCo rejects gives MuJoCo's message, quoted.
//
// What is read, per body on the chain (one LinkDescription per hinge or slide joint, in order):
//   body pos/quat and the joint's pos, axis and ref (MuJoCo rotates about the axis through pos by
//   q - ref), the body's inertial (mass, centre of mass, principal inertia), armature as the rotor
//   inertia, damping as viscous friction, frictionloss as a symmetric Coulomb torque, range as the
//   limits when the joint is limited (a hinge without limits is continuous), gravity from <option>
//   (zero when <flag gravity="disable"/>), in the root body's frame.
// Bodies welded to a chain body (no joint) are merged into it; branches off the chain (a gripper's
// fingers) are merged with their joints frozen at UrdfChain::freeze, default their reference
// position (MuJoCo's qpos0). Refused: free and ball joints below the root, joint springs
// (stiffness) on the chain, tendons and equality constraints that act on the chain's joints or on
// bodies it moves, a root that is not fixed to the world. Actuators, geometry, contacts, sites and
// cameras are not read: dyra's inner loop is the actuator.

#include <string>

#include "dyra/io/input_error.hpp"
#include "dyra/io/model_file.hpp"
#include "dyra/io/urdf_file.hpp"
#include "dyra/robot/robot.hpp"
#include "dyra/robot/robot_mjcf.hpp"

namespace dyra {

// The arm of the MJCF file at `path` (its includes and assets resolved from its directory by
// MuJoCo), or of MJCF text in memory (`origin` names it in messages and in RobotFile::path; the text
// must not include other files). `chain` picks root and tip bodies and the frozen joints' values as
// for a URDF (--root, --tip, --freeze name bodies and joints).
RobotFile load_robot_mjcf(const std::string& path, const UrdfChain& chain = {});
RobotFile parse_robot_mjcf(const std::string& text, const std::string& origin, const UrdfChain& chain = {});

// Whether XML text is MJCF: its root element is <mujoco> (a URDF's is <robot>).
bool is_mjcf_text(const std::string& text);

// robot_mjcf (dyra/robot/robot_mjcf.hpp) writes a RobotDescription as MJCF that this reads back.

}  // namespace dyra
