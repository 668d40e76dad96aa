#pragma once
// What the robot model readers share (internal to dyra::io): the checks and messages of
// src/io/robot_file.cpp (TOML models, overlays), src/io/urdf_file.cpp (URDF chains) and
// src/io/mjcf_file.cpp (MJCF chains).

#include <string>
#include <vector>

#include "dyra/robot/robot.hpp"

namespace dyra::model_file_checks {

std::string read_text(const std::string& path);
// ConfigError naming `path` when the description is not valid.
void check_robot(const std::string& path, const RobotDescription& robot);
// `part`, given in a frame placed at `pose` in the link frame, expressed in the link frame.
LinkInertial moved_inertial(const LinkInertial& part, const Eigen::Isometry3d& pose);
// 'a', 'b', ... with at most `most` names shown.
std::string name_list_of(const std::vector<std::string>& names, std::size_t most = 12);

}  // namespace dyra::model_file_checks
