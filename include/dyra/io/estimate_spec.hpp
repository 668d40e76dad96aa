#pragma once
// The controller's estimate of the robot, from the --estimate text that dyra bounds and dyra simulate
// share:
//   PFL | SID[:diag=d1,d2,..] | DS[:diag=..] | GC | NID | [AID:]FILE |
//   payload[:nominal=KG,min=KG,max=KG,offset=M]  (offset along the last link's z axis; defaults from
//   the model file's [payload])

#include <string>

#include "dyra/io/robot_file.hpp"
#include "dyra/robot/bounds.hpp"

namespace dyra {

// Throws ConfigError naming the spec and what was expected.
Estimate parse_estimate(const std::string& spec, const RobotFile& robot);

// The true robot that bounds compare `estimate` with: a payload estimate varies the payload itself,
// every other estimate sees the file's payload as part of the robot.
RobotDescription bounds_truth(const RobotFile& robot, const Estimate& estimate);

}  // namespace dyra
