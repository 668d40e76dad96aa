#pragma once
// The planar elbow closed loop the step-5 tests share (Q studies and Q designs): K0 at gains (43)
// on the manipulator plant, and the AID scenario of models/elbow*.toml from its trajectory's start.

#include <string>

#include "dyra/core/dual_youla.hpp"
#include "dyra/io/robot_file.hpp"
#include "dyra/robot/robot_simulation.hpp"

namespace dyra::testing {

inline std::string source_file(const char* path) { return std::string(DYRA_SOURCE_DIR) + "/" + path; }

inline DualYoulaModel elbow_model() {
  return DualYoulaModel(make_manipulator_plant({}),
                        make_pd({Vector::Constant(2, 1000.0), Vector::Constant(2, 63.3), Vector::Zero(2)}));
}

inline RobotScenario elbow_scenario() {
  RobotScenario s;
  s.unloaded = load_robot_file(source_file("models/elbow.toml")).robot;
  s.estimate.loop = InnerLoop::kAID;
  s.estimate.model = load_robot_file(source_file("models/elbow_aid_estimate.toml")).robot;
  s.reference = load_trajectory_toml(source_file("models/elbow_trajectory.toml"), 2);
  s.x0 = Vector::Zero(4);
  s.x0.head(2) = s.reference.q0;
  return s;
}

}  // namespace dyra::testing
