#pragma once
// A one-joint pendulum with closed-form dynamics, shared by the bounds tests: a point mass m at
// distance l along the link's x axis, rotor inertia J, viscous friction b, gravity along -y.

#include <cmath>

#include "dyra/robot/robot.hpp"

namespace dyra::testing {

inline RobotDescription pendulum(double m, double l, double J, double b) {
  RobotDescription d;
  d.name = "pendulum";
  d.gravity = Eigen::Vector3d(0.0, -9.81, 0.0);
  LinkDescription link;
  link.name = "arm";
  link.joint = "j";
  link.after_joint = Eigen::Isometry3d::Identity();
  link.after_joint.translate(Eigen::Vector3d(l, 0.0, 0.0));
  link.inertial.mass = m;
  link.rotor_inertia = J;
  link.viscous = b;
  link.lower = -M_PI;
  link.upper = M_PI;
  d.links.push_back(link);
  return d;
}

}  // namespace dyra::testing
