// A RobotDescription as MJCF: each joint's fixed transforms as body frames, so body i's frame is
// the one its joint moves in (link i-1's frame times before_joint(i)) and the link frame sits at
// after_joint(i) in it.

#include "dyra/robot/robot_mjcf.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <sstream>
#include <stdexcept>

namespace dyra {

namespace {

std::string numbers(const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::string out;
  for (Eigen::Index i = 0; i < v.size(); ++i) out += fmt::format("{}{}", i ? " " : "", v(i));
  return out;
}

std::string number(double x) { return fmt::format("{}", x); }

std::string frame(const Eigen::Isometry3d& t) {
  const Eigen::Quaterniond q(t.linear());
  return "pos=\"" + numbers(t.translation()) + "\" quat=\"" + numbers(Eigen::Vector4d(q.w(), q.x(), q.y(), q.z())) +
         "\"";
}

// XML attribute text: the five characters XML reserves, escaped.
std::string escaped(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace

std::string robot_mjcf(const RobotDescription& robot) {
  std::string error;
  if (!robot.IsValid(&error)) throw std::invalid_argument("robot_mjcf: " + error);
  std::ostringstream xml;
  // boundmass and boundinertia: MuJoCo refuses a moving body of zero mass or inertia, which a
  // massless intermediate link (the P560's first) is; 1e-12 kg and kg m^2 move no entry of M, c or g
  // by more than 1e-11 of its size.
  xml << "<mujoco model=\"" << escaped(robot.name.empty() ? "robot" : robot.name) << "\">\n"
      << "  <compiler angle=\"radian\" boundmass=\"1e-12\" boundinertia=\"1e-12\"/>\n"
      << "  <option gravity=\"" << numbers(robot.gravity) << "\"/>\n  <worldbody>\n";
  Eigen::Isometry3d previous_after = Eigen::Isometry3d::Identity();
  std::string indent = "    ";
  for (const LinkDescription& link : robot.links) {
    if (link.coulomb_positive != -link.coulomb_negative)
      throw std::invalid_argument(fmt::format(
          "robot_mjcf: joint '{}' has Coulomb friction {} (q' > 0) and {} (q' < 0); MuJoCo's frictionloss is "
          "symmetric",
          link.joint, link.coulomb_positive, link.coulomb_negative));
    xml << indent << "<body name=\"" << escaped(link.name) << "\" " << frame(previous_after * link.before_joint)
        << ">\n";
    indent += "  ";
    xml << indent << "<joint name=\"" << escaped(link.joint) << "\" type=\""
        << (link.type == JointType::kPrismatic ? "slide" : "hinge") << "\" axis=\"" << numbers(link.axis.normalized())
        << "\" armature=\"" << number(link.rotor_inertia) << "\" damping=\"" << number(link.viscous)
        << "\" frictionloss=\"" << number(link.coulomb_positive) << "\"";
    if (link.continuous)
      xml << " limited=\"false\"";
    else
      xml << " limited=\"true\" range=\"" << number(link.lower) << " " << number(link.upper) << "\"";
    xml << "/>\n";
    // The inertia in the body frame, given in its principal axes: MuJoCo's own diagonalization of a
    // fullinertia is iterative and moved the Panda's M by 3e-8.
    const Eigen::Matrix3d r = link.after_joint.linear();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(r * link.inertial.inertia * r.transpose());
    Eigen::Matrix3d axes = eig.eigenvectors();
    if (axes.determinant() < 0.0) axes.col(2) *= -1.0;
    const Eigen::Quaterniond principal(axes);
    xml << indent << "<inertial pos=\"" << numbers(link.after_joint * link.inertial.com) << "\" quat=\""
        << numbers(Eigen::Vector4d(principal.w(), principal.x(), principal.y(), principal.z())) << "\" mass=\""
        << number(link.inertial.mass) << "\" diaginertia=\"" << numbers(eig.eigenvalues().cwiseMax(0.0)) << "\"/>\n";
    previous_after = link.after_joint;
  }
  for (std::size_t i = 0; i < robot.links.size(); ++i) {
    indent.resize(indent.size() - 2);
    xml << indent << "</body>\n";
  }
  xml << "  </worldbody>\n</mujoco>\n";
  return xml.str();
}

std::vector<std::string> balance_inertias_for_mujoco(RobotDescription& robot) {
  std::vector<std::string> changes;
  for (LinkDescription& link : robot.links) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(link.inertial.inertia);
    Eigen::Vector3d moments = eig.eigenvalues();  // ascending
    const double deficit = moments(2) - moments(0) - moments(1);
    if (!(deficit > 0.0)) continue;
    moments.head<2>().array() += deficit / 2;
    link.inertial.inertia = eig.eigenvectors() * moments.asDiagonal() * eig.eigenvectors().transpose();
    changes.push_back(fmt::format(
        "link '{}': its principal moments violate A + B >= C (no rigid body does), which MuJoCo refuses; the two "
        "smaller raised by {:.6g} kg m^2 each for MuJoCo",
        link.name, deficit / 2));
  }
  return changes;
}

}  // namespace dyra
