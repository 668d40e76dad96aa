// MJCF models: every model in models/ written by robot_mjcf and read back has the same dynamics, limits
// and friction; an MJCF arm and the same arm as URDF + overlay give the same bounds; an overlay on an
// MJCF adds what MJCF cannot carry; bad MJCF is an error naming the file and the element.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <numbers>
#include <random>

#include "dyra/io/mjcf_file.hpp"
#include "dyra/io/robot_file.hpp"
#include "dyra/robot/bounds.hpp"
#include "dyra/robot/robot.hpp"
#include "same_dynamics.hpp"
#include "scratch_files.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

using testing::expect_same_dynamics;
using testing::MatrixNear;
using testing::model_path;
using testing::source_path;
using testing::write_scratch;

// MuJoCo refuses a body whose principal moments violate A + B >= C, and its frictionloss is
// symmetric: the P560 (links 1 and 3; asymmetric Coulomb) is written after both are made so.
RobotDescription writable(RobotDescription robot) {
  for (LinkDescription& link : robot.links) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(link.inertial.inertia);
    Eigen::Vector3d moments = eig.eigenvalues();
    const double deficit = moments(2) - moments(0) - moments(1);
    if (deficit > 0.0) {
      moments.head<2>().array() += deficit / 2;
      link.inertial.inertia = eig.eigenvectors() * moments.asDiagonal() * eig.eigenvectors().transpose();
    }
    const double coulomb = (link.coulomb_positive - link.coulomb_negative) / 2;
    link.coulomb_positive = coulomb, link.coulomb_negative = -coulomb;
  }
  return robot;
}

class MjcfRoundTrip : public ::testing::TestWithParam<const char*> {};

TEST_P(MjcfRoundTrip, WrittenAndReadBackTheModelIsTheSame) {
  const RobotDescription robot = writable(load_robot_file(model_path(GetParam())).robot);
  const RobotFile back = parse_robot_mjcf(robot_mjcf(robot), std::string(GetParam()) + ".xml");
  ASSERT_EQ(back.robot.dof(), robot.dof());
  // 1e-11: boundmass gives the P560's massless first link 1e-12 kg.
  expect_same_dynamics(robot, back.robot, 1e-11);
  EXPECT_EQ(back.robot.gravity, robot.gravity);
  for (int i = 0; i < robot.dof(); ++i) {
    const LinkDescription &a = robot.links[i], &b = back.robot.links[i];
    EXPECT_EQ(b.joint, a.joint);
    EXPECT_EQ(b.type, a.type);
    EXPECT_EQ(b.rotor_inertia, a.rotor_inertia);
    EXPECT_EQ(b.viscous, a.viscous);
    EXPECT_EQ(b.coulomb_positive, a.coulomb_positive);
    EXPECT_EQ(b.continuous, a.continuous);
    if (!a.continuous) {
      EXPECT_EQ(b.lower, a.lower);
      EXPECT_EQ(b.upper, a.upper);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(EveryModel, MjcfRoundTrip,
                         ::testing::Values("elbow.toml", "p560.toml", "ur5_overlay.toml", "panda_overlay.toml"));

TEST(MjcfFile, IsTellsMjcfFromUrdf) {
  EXPECT_TRUE(is_mjcf_text("<?xml version=\"1.0\"?>\n<!-- <robot> -->\n<mujoco model=\"a\"/>"));
  EXPECT_TRUE(is_mjcf_text("<mujoco>"));
  EXPECT_FALSE(is_mjcf_text("<robot name=\"mujoco\"/>"));
  EXPECT_FALSE(is_mjcf_text("<mujocox/>"));
  EXPECT_FALSE(is_mjcf_text("<!-- unterminated <mujoco>"));
  EXPECT_FALSE(is_mjcf_text(""));
}

// The UR5 as MJCF (from its URDF + overlay) and as URDF + overlay: the same bounds, to 1e-9.
TEST(MjcfFile, AnMjcfArmAndTheSameArmAsUrdfGiveTheSameBounds) {
  const RobotFile urdf = load_robot_file(model_path("ur5_overlay.toml"));
  const std::string xml = write_scratch("ur5_same.xml", robot_mjcf(urdf.robot));
  const RobotFile mjcf = load_robot_file(xml);
  // Velocity limits are not MJCF: the overlay carries them (v_max here is given).
  Estimate estimate;
  estimate.loop = InnerLoop::kAID;
  estimate.payload = PayloadRange{0.25, 0.0, 0.5, Eigen::Vector3d(0.0, 0.0, 0.05)};
  BoundsOptions options;
  options.sobol_points = 1 << 11;
  options.starts = 4;
  options.v_max = 3.0;
  const BoundsSummary a = compute_bounds(urdf.robot, estimate, options);
  const BoundsSummary b = compute_bounds(mjcf.robot, estimate, options);
  EXPECT_TRUE(testing::RelativeNear(b.alpha_M.value, a.alpha_M.value, 1e-9))
      << b.alpha_M.value << " " << a.alpha_M.value;
  EXPECT_TRUE(testing::RelativeNear(b.M_u.value, a.M_u.value, 1e-9));
  EXPECT_TRUE(testing::RelativeNear(b.alpha_Psi, a.alpha_Psi, 1e-9)) << b.alpha_Psi << " " << a.alpha_Psi;
  EXPECT_GT(a.alpha_Psi, 0.0);
}

// Two publications of one arm: MuJoCo Menagerie's Panda (MJCF, Menagerie's inertials and frames) and
// models/panda.urdf (franka_ros kinematics, the same Gaz et al. inertials) with its overlay's armature.
// Their M, c and g agree to 1e-7 (Menagerie writes the hand's 45-degree quaternion to 7 digits) and so
// do their bounds. The joint damping differs (Menagerie's 1 N m s/rad, none in the URDF).
TEST(MjcfFile, MenageriesPandaIsTheUrdfsPanda) {
  const RobotFile menagerie = load_robot_file(model_path("panda_menagerie.xml"), UrdfChain{"", "hand", {}});
  RobotFile urdf = load_robot_file(model_path("panda_overlay.toml"));
  ASSERT_EQ(menagerie.robot.dof(), 7);
  for (int i = 0; i < 7; ++i) {
    EXPECT_EQ(menagerie.robot.links[i].viscous, 1.0);
    EXPECT_EQ(menagerie.robot.links[i].rotor_inertia, urdf.robot.links[i].rotor_inertia);
    urdf.robot.links[i].viscous = 1.0;
  }
  expect_same_dynamics(urdf.robot, menagerie.robot, 1e-7);
}

TEST(MjcfFile, AnOverlayAddsVelocityLimitsAndPayloadToAnMjcf) {
  const RobotFile bare = load_robot_file(model_path("iiwa14.xml"));
  const RobotFile overlay = load_robot_file(model_path("iiwa14_overlay.toml"));
  ASSERT_EQ(bare.robot.dof(), 7);
  ASSERT_EQ(overlay.robot.dof(), 7);
  for (const LinkDescription& link : bare.robot.links) EXPECT_EQ(link.velocity_limit, 0.0) << link.joint;
  for (const LinkDescription& link : overlay.robot.links) EXPECT_GT(link.velocity_limit, 0.0) << link.joint;
  EXPECT_NEAR(overlay.robot.links[0].velocity_limit, 85.0 * std::numbers::pi / 180.0, 1e-15);
  EXPECT_EQ(overlay.robot.links[3].rotor_inertia, 0.1);
  EXPECT_NE(overlay.hash, bare.hash);
  EXPECT_EQ(bare.robot.links[1].lower, -2.0944);
  EXPECT_FALSE(overlay.has_payload);  // the payload is the estimate's to give
}

// Each bad file: the error names the file and what is wrong.
struct BadMjcf {
  const char* name;
  std::string text;
  UrdfChain chain;
  std::vector<const char*> expected;  // substrings of the message
};

std::string arm(const std::string& inside, const std::string& extra = "") {
  return "<mujoco model=\"bad\"><compiler angle=\"radian\"/><worldbody><body name=\"b1\" pos=\"0 0 0.1\">"
         "<inertial pos=\"0 0 0.1\" mass=\"1\" diaginertia=\"0.01 0.01 0.01\"/><joint name=\"j1\" axis=\"0 0 1\"/>" +
         inside + "</body></worldbody>" + extra + "</mujoco>";
}
const std::string kLink2 =
    "<body name=\"b2\" pos=\"0.3 0 0\"><inertial pos=\"0.1 0 0\" mass=\"1\" diaginertia=\"0.01 0.01 0.01\"/>"
    "<joint name=\"j2\" axis=\"0 1 0\"/></body>";

class MjcfErrors : public ::testing::TestWithParam<BadMjcf> {};

TEST_P(MjcfErrors, NameTheFileAndTheElement) {
  const BadMjcf& bad = GetParam();
  const std::string path = write_scratch(std::string(bad.name) + ".xml", bad.text);
  try {
    load_robot_file(path, bad.chain);
    FAIL() << bad.name << " was accepted";
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    for (const char* part : bad.expected) EXPECT_NE(message.find(part), std::string::npos) << message;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, MjcfErrors,
    ::testing::Values(
        BadMjcf{"free_joint",
                "<mujoco><worldbody><body name=\"box\"><freejoint name=\"float\"/><inertial pos=\"0 0 0\" mass=\"1\" "
                "diaginertia=\"0.1 0.1 0.1\"/></body></worldbody></mujoco>",
                {},
                {"joint 'float'", "body 'box'", "free joint", "--root"}},
        BadMjcf{"ball_joint",
                arm("<body name=\"b2\"><joint name=\"wrist\" type=\"ball\"/><inertial pos=\"0 0 0\" "
                    "mass=\"1\" diaginertia=\"0.1 0.1 0.1\"/></body>"),
                {},
                {"joint 'wrist'", "ball joint"}},
        BadMjcf{"no_inertial",
                "<mujoco><worldbody><body name=\"empty\"><joint name=\"j\" axis=\"0 0 1\"/></body></worldbody>"
                "</mujoco>",
                {},
                {"MuJoCo 2.2.2 rejected the file", "mass and inertia of moving bodies", "Object name = empty"}},
        BadMjcf{"not_xml", "<mujoco><worldbody>", {}, {"MuJoCo 2.2.2 rejected the file", "XML"}},
        BadMjcf{"unknown_tip", arm(kLink2), UrdfChain{"", "hand", {}}, {"tip body 'hand' does not exist", "b2"}},
        BadMjcf{"unknown_root", arm(kLink2), UrdfChain{"base", "", {}}, {"root body 'base' does not exist"}},
        BadMjcf{"moving_root", arm(kLink2), UrdfChain{"b1", "", {}}, {"root body 'b1' is moved by joints"}},
        BadMjcf{"two_chains",
                arm(kLink2 + "<body name=\"b3\"><inertial pos=\"0 0 0\" mass=\"1\" diaginertia=\"0.1 "
                             "0.1 0.1\"/><joint name=\"j3\" axis=\"1 0 0\"/></body>"),
                {},
                {"2 moving chains", "'b2', 'b3'", "--tip"}},
        BadMjcf{
            "freeze_on_chain", arm(kLink2), UrdfChain{"", "", {{"j2", 0.1}}}, {"--freeze: joint 'j2'", "on the chain"}},
        BadMjcf{"freeze_unknown",
                arm(kLink2),
                UrdfChain{"", "", {{"j9", 0.1}}},
                {"--freeze: joint 'j9'", "does not exist"}},
        BadMjcf{"spring",
                arm("<body name=\"b2\" pos=\"0.3 0 0\"><inertial pos=\"0.1 0 0\" mass=\"1\" "
                    "diaginertia=\"0.01 0.01 0.01\"/><joint name=\"j2\" axis=\"0 1 0\" stiffness=\"5\"/></body>"),
                {},
                {"joint 'j2'", "stiffness 5"}},
        BadMjcf{"tendon",
                arm(kLink2,
                    "<tendon><fixed name=\"couple\"><joint joint=\"j1\" coef=\"1\"/><joint "
                    "joint=\"j2\" coef=\"-1\"/></fixed></tendon>"),
                {},
                {"tendon 'couple'", "joint 'j1'"}},
        BadMjcf{"equality",
                arm(kLink2, "<equality><joint name=\"mimic\" joint1=\"j2\" joint2=\"j1\"/></equality>"),
                {},
                {"equality constraint 'mimic'"}},
        BadMjcf{"unlimited_slide",
                arm("<body name=\"b2\"><inertial pos=\"0 0 0\" mass=\"1\" diaginertia=\"0.1 0.1 0.1\"/><joint "
                    "name=\"s\" type=\"slide\" axis=\"1 0 0\"/></body>"),
                {},
                {"joint 's' (slide", "no range"}}),
    [](const ::testing::TestParamInfo<BadMjcf>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace dyra
