// URDF chains and overlays: a gripper's branch frozen and merged equals the bare arm with the
// gripper's masses added; an overlay's armature adds exactly diag(G^2 Jm); the P560 written as URDF
// plus an overlay equals models/p560.toml; bad chains and overlays are errors that say what.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>

#include "dyra/io/robot_file.hpp"
#include "dyra/robot/robot.hpp"
#include "same_dynamics.hpp"
#include "scratch_files.hpp"
#include "test_helpers.hpp"
#include "urdf_fixture.hpp"

namespace dyra {
namespace {

using testing::expect_same_dynamics;
using testing::MatrixNear;

using testing::model_path;
using testing::write_scratch;

RobotDescription elbow() {
  RobotDescription d = load_robot_file(model_path("elbow.toml")).robot;
  for (LinkDescription& l : d.links) l.rotor_inertia = 0.0, l.viscous = 0.0;  // URDF carries neither
  d.gravity = Eigen::Vector3d(0.0, 0.0, -9.81);
  return d;
}

TEST(UrdfChain, AGripperFrozenOnTheChainEqualsItsMassesOnTheBareArm) {
  const RobotDescription dh = elbow();
  const std::string path =
      write_scratch("elbow_gripper.urdf", testing::urdf_of(dh, testing::parallel_gripper(dh.links[1].name)));
  try {
    load_robot_file(path);
    ADD_FAILURE() << "two moving chains were accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("2 moving chains, ending at 'leftfinger', 'rightfinger'"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("--tip LINK"), std::string::npos) << e.what();
  }
  UrdfChain chain;
  chain.tip = "hand";
  chain.freeze = {{"finger_joint1", 0.03}};
  const RobotDescription arm = load_robot_file(path, chain).robot;
  ASSERT_EQ(arm.dof(), 2);
  // The oracle: the bare arm from the same writer, then the hand and fingers as point masses at their
  // positions in dyra's last link frame (the URDF tip frame times after_joint^-1).
  const RobotDescription bare = load_robot_file(write_scratch("elbow_bare.urdf", testing::urdf_of(dh))).robot;
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  mount.translate(Eigen::Vector3d(0.05, 0.01, 0.02));
  mount.rotate(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d hand = mount * Eigen::Vector3d(0.03, 0, 0);
  const Eigen::Vector3d left = mount * Eigen::Vector3d(0.06, 0.03 + 0.01, 0);  // frozen 3 cm open
  const Eigen::Vector3d right = mount * Eigen::Vector3d(0.06, -0.01, 0);       // default 0
  RobotDescription expected = bare;
  for (const auto& [mass, at] : {std::pair{0.5, hand}, std::pair{0.1, left}, std::pair{0.1, right}})
    expected = with_payload(expected, mass, at);
  expect_same_dynamics(expected, arm, 1e-12);
  // The same chain picked at the last moving link: the hand rides on it either way.
  chain.tip = dh.links[1].name;
  expect_same_dynamics(arm, load_robot_file(path, chain).robot, 1e-14);
}

TEST(UrdfChain, ARootBelowTheUrdfRootLeavesWhatIsAboveItOnTheGround) {
  const RobotDescription dh = elbow();
  const std::string path = write_scratch("elbow_r.urdf", testing::urdf_of(dh));
  UrdfChain chain;
  chain.root = dh.links[0].name;  // the shoulder link becomes the base: one joint left
  const RobotDescription forearm = load_robot_file(path, chain).robot;
  ASSERT_EQ(forearm.dof(), 1);
  EXPECT_EQ(forearm.links[0].joint, dh.links[1].joint);
}

TEST(UrdfChain, BadSelectionsNameTheLinkOrJoint) {
  const RobotDescription dh = elbow();
  const std::string path =
      write_scratch("elbow_bad.urdf", testing::urdf_of(dh, testing::parallel_gripper(dh.links[1].name)));
  struct Case {
    UrdfChain chain;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {{"", "palm", {}}, "tip link 'palm' does not exist"},
      {{"nowhere", "hand", {}}, "root link 'nowhere' does not exist"},
      {{"hand", dh.links[0].name, {}}, "is not below root link 'hand'"},
      {{"", "hand", {{"finger_joint3", 0.0}}},
       "joint 'finger_joint3' does not exist; the moving joints off the chain "
       "are 'finger_joint1', 'finger_joint2'"},
      {{"", "hand", {{dh.links[1].joint, 0.0}}}, "is on the chain"},
      {{"", "hand", {{"finger_joint1", 0.05}}}, "joint 'finger_joint1' at 0.05: expected a value within its limits"},
      {{"", dh.links[1].name, {{"hand_mount", 0.0}}}, "joint 'hand_mount' has type fixed"},
  };
  for (const Case& c : cases) {
    try {
      load_robot_file(path, c.chain);
      ADD_FAILURE() << "accepted: " << c.expected;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expected), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(load_robot_file(model_path("elbow.toml"), UrdfChain{"", "hand", {}}), ConfigError);
}

TEST(UrdfChain, FreezeListParses) {
  const auto f = parse_freeze_list("a=0.5,b=-1e-3", "--freeze");
  EXPECT_EQ(f.at("a"), 0.5);
  EXPECT_EQ(f.at("b"), -1e-3);
  for (const char* bad : {"a", "a=", "=1", "a=1,a=2", "a=x", "a=1,"})
    EXPECT_THROW(parse_freeze_list(bad, "--freeze"), ConfigError) << bad;
}

TEST(UrdfOverlay, ArmatureAddsExactlyItsDiagonal) {
  const RobotDescription dh = elbow();
  const std::string urdf = write_scratch("elbow_o.urdf", testing::urdf_of(dh, "", 3.0));
  const std::string overlay = write_scratch("elbow_o.toml", R"([urdf]
file = "elbow_o.urdf"
[[joint]]
name = "elbow"
motor_inertia = 2e-5
gear_ratio = 50.0
[[joint]]
name = "shoulder"
armature = 0.013
)");
  const RobotFile with = load_robot_file(overlay);
  const RobotFile bare = load_robot_file(urdf);
  EXPECT_NE(with.hash, bare.hash);
  const RobotModel a(with.robot), b(bare.robot);
  RobotWorkspace wa(a), wb(b);
  Matrix Ma(2, 2), Mb(2, 2);
  Vector q(2);
  q << 0.7, -1.3;
  mass_matrix(a, wa, q, Ma);
  mass_matrix(b, wb, q, Mb);
  Matrix diag = Matrix::Zero(2, 2);
  diag(0, 0) = 0.013;
  diag(1, 1) = 50.0 * 50.0 * 2e-5;
  EXPECT_TRUE(MatrixNear(Ma - Mb, diag, 1e-14, 1e-16)) << Ma - Mb;
  EXPECT_EQ(velocity_limit_norm(bare.robot).value(), std::sqrt(18.0));  // from <limit velocity="3">
}

TEST(UrdfOverlay, P560AsUrdfPlusOverlayEqualsItsDhModel) {
  const RobotFile p560 = load_robot_file(model_path("p560.toml"));
  RobotDescription geometry = p560.robot;
  for (LinkDescription& l : geometry.links) {
    l.rotor_inertia = l.viscous = l.coulomb_positive = l.coulomb_negative = 0.0;
    if (l.name.empty()) l.name = l.joint;
  }
  write_scratch("p560.urdf", testing::urdf_of(geometry));
  // The actuators of models/p560.toml, key for key (motor side, reflected by G).
  const char* actuators[6][5] = {
      {"-62.6111", "200e-6", "1.48e-3", "0.395", "-0.435"},  {"107.815", "200e-6", "0.817e-3", "0.126", "-0.071"},
      {"-53.7063", "200e-6", "1.38e-3", "0.132", "-0.105"},  {"76.0364", "33e-6", "71.2e-6", "11.2e-3", "-16.9e-3"},
      {"71.923", "33e-6", "82.6e-6", "9.26e-3", "-14.5e-3"}, {"76.686", "33e-6", "36.7e-6", "3.96e-3", "-10.5e-3"}};
  std::string overlay = "[urdf]\nfile = \"p560.urdf\"\n";
  for (int i = 0; i < 6; ++i)
    overlay += fmt::format(
        "[[joint]]\nname = \"{}\"\ngear_ratio = {}\nmotor_inertia = {}\nmotor_viscous = {}\nmotor_coulomb = [{}, {}]\n",
        geometry.links[i].joint, actuators[i][0], actuators[i][1], actuators[i][2], actuators[i][3], actuators[i][4]);
  const RobotFile urdf = load_robot_file(write_scratch("p560_overlay.toml", overlay));
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(urdf.robot.links[i].rotor_inertia, p560.robot.links[i].rotor_inertia) << i;
    EXPECT_EQ(urdf.robot.links[i].viscous, p560.robot.links[i].viscous) << i;
    EXPECT_EQ(urdf.robot.links[i].coulomb_positive, p560.robot.links[i].coulomb_positive) << i;
    EXPECT_EQ(urdf.robot.links[i].coulomb_negative, p560.robot.links[i].coulomb_negative) << i;
  }
  expect_same_dynamics(p560.robot, urdf.robot, 1e-12);
}

// The gallery: the Panda's hand and closed fingers ride on link 7; every joint carries its armature
// and its URDF velocity limit.
TEST(UrdfOverlay, TheGalleryModelsLoadWithTheirChainsAndArmature) {
  const RobotFile panda = load_robot_file(model_path("panda_overlay.toml"));
  ASSERT_EQ(panda.robot.dof(), 7);
  EXPECT_DOUBLE_EQ(panda.robot.links[6].inertial.mass, 0.735522 + 0.73 + 2 * 0.015);
  EXPECT_EQ(panda.robot.links[6].velocity_limit, 2.61);
  const RobotFile ur5 = load_robot_file(model_path("ur5_overlay.toml"));
  ASSERT_EQ(ur5.robot.dof(), 6);
  for (const LinkDescription& l : ur5.robot.links) {
    EXPECT_EQ(l.rotor_inertia, 0.1) << l.joint;
    EXPECT_DOUBLE_EQ(l.velocity_limit, M_PI) << l.joint;
  }
  EXPECT_EQ(ur5.robot.links[0].inertial.mass, 3.7);  // the base's 4 kg stays on the ground
}

TEST(UrdfOverlay, BadOverlaysSayWhat) {
  const RobotDescription dh = elbow();
  write_scratch("elbow_b.urdf", testing::urdf_of(dh));
  struct Case {
    std::string text, expected;
  };
  const std::vector<Case> cases = {
      {"[urdf]\nfile = \"missing.urdf\"\n", "key 'file': expected an existing URDF file"},
      {"[urdf]\n", "key 'file': expected the URDF's path"},
      {"[urdf]\nfile = \"/dev/zero\"\n", "'/dev/zero' is not a regular file"},
      {"[urdf]\nfile = \"/tmp\"\n", "'/tmp' is not a regular file"},
      {"[urdf]\nfile = \"elbow_b.urdf\"\n[[joint]]\nname = \"wrist\"\narmature = 0.1\n",
       "a joint of the chain, one of 'shoulder', 'elbow'; got 'wrist'"},
      {"[urdf]\nfile = \"elbow_b.urdf\"\n[[joint]]\nname = \"elbow\"\narmature = -0.1\n",
       "key 'armature': expected a value >= 0"},
      {"[urdf]\nfile = \"elbow_b.urdf\"\n[[joint]]\nname = \"elbow\"\nrotor_inertia = 0.1\n",
       "[[joint]] 'elbow': unknown key 'rotor_inertia'; expected one of 'armature', 'coulomb', 'gear_ratio', "
       "'limits', 'limits_deg'"},
      {"[urdf]\nfile = \"elbow_b.urdf\"\n[[joint]]\nname = \"elbow\"\nlimits_deg = [30, -30]\n",
       "[[joint]] 'elbow': key 'limits_deg': expected [lower, upper] with lower <= upper"},
      {"[urdf]\nfile = \"elbow_b.urdf\"\n[[joint]]\nname = \"elbow\"\nlimits = [-1, 1]\nlimits_deg = [-9, 9]\n",
       "only one of limits and limits_deg"},
      {"[urdf]\nfile = \"elbow_b.urdf\"\n[[joint]]\nname = \"elbow\"\narmature = 0.1\n[[joint]]\nname = \"elbow\"\n",
       "listed twice"},
      {"[urdf]\nfile = \"elbow_b.urdf\"\n[link]\n", "unknown table 'link' in a URDF overlay"},
      {"[urdf]\nfile = \"elbow_b.urdf\"\nfreeze = 3\n", "key 'freeze': expected a table"},
  };
  int k = 0;
  for (const Case& c : cases) {
    try {
      load_robot_file(write_scratch(fmt::format("bad_overlay_{}.toml", k++), c.text));
      ADD_FAILURE() << "accepted: " << c.expected;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expected), std::string::npos) << e.what();
    }
  }
}

// <limit lower="0" upper="0"> and velocity="0" are the URDF's defaults, left as placeholders by
// exporters: read as one full turn and as no velocity limit, each with a warning naming its joint,
// which an overlay's limits or velocity_limit for the joint replaces. A prismatic joint has no
// natural range: refused.
TEST(UrdfChain, PlaceholderLimitsAreOneTurnAndNoVelocityLimitWithAWarning) {
  RobotDescription dh = elbow();
  for (LinkDescription& l : dh.links) l.lower = l.upper = 0.0;
  const RobotFile bare = load_robot_file(write_scratch("elbow_placeholder.urdf", testing::urdf_of(dh, "", 0.0)));
  ASSERT_EQ(bare.robot.dof(), 2);
  for (const LinkDescription& l : bare.robot.links) {
    EXPECT_EQ(l.lower, -std::numbers::pi);
    EXPECT_EQ(l.upper, std::numbers::pi);
    EXPECT_EQ(l.velocity_limit, 0.0);
    EXPECT_TRUE(l.continuous);  // one turn for the bounds; a simulation never stops it
  }
  ASSERT_EQ(bare.warnings.size(), 4u);
  int position = 0;
  for (const ModelWarning& w : bare.warnings) {
    EXPECT_NE(w.message.find("joint '" + w.joint + "'"), std::string::npos) << w.message;
    position += w.kind == ModelWarning::kPositionLimit;
  }
  EXPECT_EQ(position, 2);
  const RobotFile fixed = load_robot_file(write_scratch("elbow_placeholder.toml", R"([urdf]
file = "elbow_placeholder.urdf"
[[joint]]
name = "elbow"
limits_deg = [-90, 90]
velocity_limit = 2.0
)"));
  EXPECT_EQ(fixed.robot.links[1].lower, -std::numbers::pi / 2);
  EXPECT_EQ(fixed.robot.links[1].upper, std::numbers::pi / 2);
  EXPECT_EQ(fixed.robot.links[1].velocity_limit, 2.0);
  EXPECT_FALSE(fixed.robot.links[1].continuous);  // the overlay's limits are limits
  EXPECT_TRUE(fixed.robot.links[0].continuous);
  ASSERT_EQ(fixed.warnings.size(), 2u);
  for (const ModelWarning& w : fixed.warnings) EXPECT_EQ(w.joint, "shoulder");
  // Real limits give no warning, and are limits.
  const RobotFile real = load_robot_file(write_scratch("elbow_real.urdf", testing::urdf_of(elbow(), "", 3.0)));
  EXPECT_TRUE(real.warnings.empty());
  for (const LinkDescription& l : real.robot.links) EXPECT_FALSE(l.continuous);

  RobotDescription slider = elbow();
  slider.links[1].type = JointType::kPrismatic;
  slider.links[1].lower = slider.links[1].upper = 0.0;
  try {
    load_robot_file(write_scratch("slider_placeholder.urdf", testing::urdf_of(slider, "", 1.0)));
    ADD_FAILURE() << "a prismatic joint with lower = upper was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("joint 'elbow' (prismatic) has <limit lower=\"0\" upper=\"0\">"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace dyra
