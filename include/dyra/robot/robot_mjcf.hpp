#pragma once
// A RobotDescription written as MJCF, which MuJoCo compiles to the same dynamics: the input of the
// MuJoCo engine (robot_simulation.hpp) and of the tests that check one engine against the other.

#include <string>
#include <vector>

#include "dyra/robot/robot.hpp"

namespace dyra {

// `robot` as MJCF: nested bodies in the frames its joints move in, the link inertia in its
// principal axes, the rotor inertia as armature, viscous friction as damping and a symmetric
// Coulomb torque as frictionloss (MuJoCo's is symmetric: an asymmetric one is an error), the limits
// as range (limited unless continuous), gravity in <option>. Reading it back with parse_robot_mjcf
// (dyra/io/mjcf_file.hpp) gives the same M, c, g (to rounding). Throws std::invalid_argument for an
// invalid description.
std::string robot_mjcf(const RobotDescription& robot);

// MuJoCo refuses a link whose principal moments violate A + B >= C (no rigid body does; the P560's
// links 1 and 3 in Corke's data do). Raises the two smaller moments of each such link by half the
// deficit each (MuJoCo's balanceinertia) and returns one line per link changed, saying by how much.
std::vector<std::string> balance_inertias_for_mujoco(RobotDescription& robot);

}  // namespace dyra
