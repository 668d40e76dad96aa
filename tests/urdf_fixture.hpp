#pragma once
// A RobotDescription written out as URDF text: an oracle for the URDF reader, independent of it.
// URDF link i's frame is dyra's joint frame (parent * before_joint * J(q)); dyra's link frame is that
// times after_joint, so each inertial sits at after_joint * com with after_joint's rotation, and the
// next joint's origin is after_joint * before_joint of the next link.

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <string>

#include "dyra/robot/robot.hpp"

namespace dyra::testing {

inline std::string urdf_origin(const Eigen::Isometry3d& t) {
  const Eigen::Vector3d p = t.translation();
  const Eigen::Vector3d ypr = t.linear().eulerAngles(2, 1, 0);  // R = Rz(y) Ry(p) Rx(r)
  return fmt::format("<origin xyz=\"{:.17g} {:.17g} {:.17g}\" rpy=\"{:.17g} {:.17g} {:.17g}\"/>", p.x(), p.y(), p.z(),
                     ypr(2), ypr(1), ypr(0));
}

// `at_tip` is inserted verbatim (joints and links hanging off the last link, named `tip_link`).
inline std::string urdf_of(const RobotDescription& robot, const std::string& at_tip = "", double velocity_limit = 0.0) {
  std::string out = fmt::format("<robot name=\"{}\">\n  <link name=\"base\"/>\n", robot.name);
  std::string parent = "base";
  Eigen::Isometry3d previous_after = Eigen::Isometry3d::Identity();
  for (const LinkDescription& l : robot.links) {
    const char* type = l.type == JointType::kPrismatic ? "prismatic" : "revolute";
    out += fmt::format("  <joint name=\"{}\" type=\"{}\"><parent link=\"{}\"/><child link=\"{}\"/>{}", l.joint, type,
                       parent, l.name, urdf_origin(previous_after * l.before_joint));
    out += fmt::format("<axis xyz=\"{:.17g} {:.17g} {:.17g}\"/>", l.axis.x(), l.axis.y(), l.axis.z());
    out += fmt::format("<limit lower=\"{:.17g}\" upper=\"{:.17g}\" effort=\"100\" velocity=\"{:.17g}\"/></joint>\n",
                       l.lower, l.upper, velocity_limit);
    Eigen::Isometry3d inertial = l.after_joint;
    inertial.translation() = l.after_joint * l.inertial.com;
    const Eigen::Matrix3d& I = l.inertial.inertia;
    out += fmt::format(
        "  <link name=\"{}\"><inertial>{}<mass value=\"{:.17g}\"/><inertia ixx=\"{:.17g}\" ixy=\"{:.17g}\" "
        "ixz=\"{:.17g}\" iyy=\"{:.17g}\" iyz=\"{:.17g}\" izz=\"{:.17g}\"/></inertial></link>\n",
        l.name, urdf_origin(inertial), l.inertial.mass, I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2));
    parent = l.name;
    previous_after = l.after_joint;
  }
  return out + at_tip + "</robot>\n";
}

// A hand fixed to link `tip` (a 0.5 kg point at 3 cm), with two 0.1 kg fingers on prismatic joints
// (limits [0, 0.04] m): the branch that makes a real arm's URDF a tree.
inline std::string parallel_gripper(const std::string& tip) {
  return fmt::format(R"(<joint name="hand_mount" type="fixed"><parent link="{}"/><child link="hand"/>
    <origin xyz="0.05 0.01 0.02" rpy="0 0 0.4"/></joint>
  <link name="hand"><inertial><origin xyz="0.03 0 0"/><mass value="0.5"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="finger_joint1" type="prismatic"><parent link="hand"/><child link="leftfinger"/>
    <origin xyz="0.06 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/></joint>
  <link name="leftfinger"><inertial><origin xyz="0 0.01 0"/><mass value="0.1"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="finger_joint2" type="prismatic"><parent link="hand"/><child link="rightfinger"/>
    <origin xyz="0.06 0 0"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/></joint>
  <link name="rightfinger"><inertial><origin xyz="0 -0.01 0"/><mass value="0.1"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
)",
                     tip);
}

}  // namespace dyra::testing
