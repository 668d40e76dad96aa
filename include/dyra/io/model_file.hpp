#pragma once
// What reading a robot model file gives, whatever its format (robot_file.hpp, urdf_file.hpp).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "dyra/robot/robot.hpp"

namespace dyra {

// What a model file holds that dyra reads in a documented way rather than literally: a URDF's
// placeholder <limit lower="0" upper="0"> on a revolute joint (one full turn) and velocity="0" (no
// velocity limit). The commands print each; an overlay's [[joint]] limits or velocity_limit for the
// joint replaces the placeholder and drops its warning.
struct ModelWarning {
  enum Kind { kPositionLimit, kVelocityLimit, kEngine };  // kEngine: what MuJoCo's compiler warned of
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

}  // namespace dyra
