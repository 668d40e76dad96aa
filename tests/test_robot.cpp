// Robot models: KDL's M, C, g against the closed form of the planar elbow (paper (40a-b)), the
// TOML and URDF readers against each other, the passivity identity M' = C + C^T on the P560, and
// the errors for bad models.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

#include "dyra/io/config.hpp"
#include "dyra/io/robot_file.hpp"
#include "dyra/robot/robot.hpp"
#include "scratch_files.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

using testing::MatrixNear;

using testing::model_path;
using testing::write_scratch;

// The two-link closed form from a model's own parameters (links along x, joints about z, gravity -y).
struct ElbowClosedForm {
  double l1, lc1, m1, I1, J1, lc2, m2, I2, J2, g0, b1, b2;

  explicit ElbowClosedForm(const RobotDescription& d) {
    const LinkDescription& a = d.links[0];
    const LinkDescription& b = d.links[1];
    l1 = a.after_joint.translation().x();
    lc1 = l1 + a.inertial.com.x();
    m1 = a.inertial.mass;
    I1 = a.inertial.inertia(2, 2);
    J1 = a.rotor_inertia;
    const double l2 = b.after_joint.translation().x();
    lc2 = l2 + b.inertial.com.x();
    m2 = b.inertial.mass;
    I2 = b.inertial.inertia(2, 2);
    J2 = b.rotor_inertia;
    g0 = -d.gravity.y();
    b1 = a.viscous;
    b2 = b.viscous;
  }
  double beta() const { return m2 * l1 * lc2; }  // the 0.0809 of (40a)
  Eigen::Matrix2d M(double q2) const {
    const double c = I2 + m2 * lc2 * lc2;
    Eigen::Matrix2d m;
    m(0, 0) = I1 + m1 * lc1 * lc1 + m2 * l1 * l1 + c + J1 + 2.0 * beta() * std::cos(q2);
    m(0, 1) = m(1, 0) = c + beta() * std::cos(q2);
    m(1, 1) = c + J2;
    return m;
  }
  Eigen::Matrix2d C(double q2, double v1, double v2) const {
    const double h = beta() * std::sin(q2);
    Eigen::Matrix2d c;
    c << -h * v2, -h * (v1 + v2), h * v1, 0.0;  // (40a), with its q1 read as q1' (erratum)
    return c;
  }
  Eigen::Vector2d g(double q1, double q2) const {
    return {(m1 * lc1 + m2 * l1) * g0 * std::cos(q1) + m2 * lc2 * g0 * std::cos(q1 + q2),
            m2 * lc2 * g0 * std::cos(q1 + q2)};
  }
};

TEST(Robot, ElbowDynamicsFromKdlEqualTheClosedFormTo1e12) {
  const RobotFile file = load_robot_file(model_path("elbow.toml"));
  const RobotModel model(file.robot);
  RobotWorkspace ws(model);
  const ElbowClosedForm closed(file.robot);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), speed(-10.0, 10.0);
  Matrix M(2, 2), C(2, 2);
  Vector c(2), g(2), f(2);
  for (int trial = 0; trial < 200; ++trial) {
    Vector q(2), v(2);
    q << angle(rng), angle(rng);
    v << speed(rng), speed(rng);
    mass_matrix(model, ws, q, M);
    EXPECT_TRUE(MatrixNear(M, closed.M(q(1)), 1e-12));
    // Coriolis terms vanish near sin q2 = 0: the floor is relative to their natural size beta ||v||^2.
    const double floor = 1e-13 * closed.beta() * (1.0 + v.squaredNorm());
    coriolis_matrix(model, ws, q, v, C);
    EXPECT_TRUE(MatrixNear(C, closed.C(q(1), v(0), v(1)), 1e-12, floor));
    coriolis_torque(model, ws, q, v, c);
    EXPECT_TRUE(MatrixNear(c, closed.C(q(1), v(0), v(1)) * v, 1e-12, floor));
    gravity_torque(model, ws, q, g);
    EXPECT_TRUE(MatrixNear(g, closed.g(q(0), q(1)), 1e-12, 1e-14));
    friction_torque(model, v, f);
    EXPECT_TRUE(MatrixNear(f, Vector(3.0 * v), 1e-15));
  }
}

TEST(Robot, ElbowModelsReproduceThePrintedCoefficients) {
  // (40a-b) and Table C1 (AID) print three digits; each closed-form coefficient rounds to them.
  struct Printed {
    const char* file;
    double m11, m11_cos, m12, m12_cos, m22, g1, g12, viscous;
  };
  for (const Printed& p : {Printed{"elbow.toml", 0.655, 0.162, 0.142, 0.0809, 0.356, 9.35, 3.60, 3.0},
                           Printed{"elbow_aid_estimate.toml", 0.702, 0.17, 0.178, 0.0852, 0.437, 8.87, 4.07, 4.5}}) {
    SCOPED_TRACE(p.file);
    const ElbowClosedForm c(load_robot_file(model_path(p.file)).robot);
    const Eigen::Matrix2d at_quarter = c.M(M_PI / 2);  // cos q2 = 0: the constant parts
    EXPECT_NEAR(at_quarter(0, 0), p.m11, 5e-4);
    EXPECT_NEAR(2.0 * c.beta(), p.m11_cos, p.m11_cos < 0.1 ? 5e-3 : 5e-4);
    EXPECT_NEAR(at_quarter(0, 1), p.m12, 5e-4);
    EXPECT_NEAR(c.beta(), p.m12_cos, 5e-5);
    EXPECT_NEAR(at_quarter(1, 1), p.m22, 5e-4);
    EXPECT_NEAR((c.m1 * c.lc1 + c.m2 * c.l1) * c.g0, p.g1, 5e-3);
    EXPECT_NEAR(c.m2 * c.lc2 * c.g0, p.g12, 5e-3);
    EXPECT_EQ(c.b1, p.viscous);
    EXPECT_EQ(c.b2, p.viscous);
  }
}

const char* kElbowUrdf = R"(<?xml version="1.0"?>
<robot name="elbow_urdf">
  <link name="base"/>
  <joint name="shoulder" type="continuous">
    <parent link="base"/><child link="upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <dynamics damping="3.0" friction="0.0"/>
  </joint>
  <link name="upper_arm">
    <inertial><origin xyz="LC1 0 0" rpy="0 0 0"/><mass value="M1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="I1" iyz="0" izz="I1"/></inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/><child link="forearm"/>
    <origin xyz="L1 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="100" velocity="10"/>
    <dynamics damping="3.0" friction="0.0"/>
  </joint>
  <link name="forearm">
    <inertial><origin xyz="LC2 0 0" rpy="0 0 0"/><mass value="M2"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="I2" iyz="0" izz="I2"/></inertial>
  </link>
  TOOL
</robot>)";

std::string elbow_urdf(const ElbowClosedForm& c, const std::string& tool = "") {
  std::string text = kElbowUrdf;
  auto replace = [&](const std::string& key, double value) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.17g", value);
    for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key))
      text.replace(at, key.size(), buffer);
  };
  replace("LC1", c.lc1);
  replace("LC2", c.lc2);
  replace("M1", c.m1);
  replace("M2", c.m2);
  replace("I1", c.I1);
  replace("I2", c.I2);
  replace("L1", c.l1);
  text.replace(text.find("TOOL"), 4, tool);
  return text;
}

TEST(Robot, UrdfElbowEqualsTheDhElbow) {
  RobotDescription dh = load_robot_file(model_path("elbow.toml")).robot;
  const ElbowClosedForm c(dh);
  RobotDescription urdf = load_robot_file(write_scratch("elbow.urdf", elbow_urdf(c))).robot;
  ASSERT_EQ(urdf.dof(), 2);
  EXPECT_EQ(urdf.links[0].name, "upper_arm");
  EXPECT_EQ(urdf.links[1].joint, "elbow");
  EXPECT_DOUBLE_EQ(urdf.links[0].lower, -M_PI);  // continuous
  // URDF has no rotor inertia and its own gravity convention: match those to the DH file.
  urdf.gravity = dh.gravity;
  for (int i = 0; i < 2; ++i) urdf.links[i].rotor_inertia = dh.links[i].rotor_inertia;
  const RobotModel a(dh), b(urdf);
  RobotWorkspace wa(a), wb(b);
  Matrix Ma(2, 2), Mb(2, 2), Ca(2, 2), Cb(2, 2);
  Vector ga(2), gb(2), fa(2), fb(2);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 50; ++trial) {
    Vector q(2), v(2);
    q << u(rng), u(rng);
    v << u(rng), u(rng);
    mass_matrix(a, wa, q, Ma);
    mass_matrix(b, wb, q, Mb);
    EXPECT_TRUE(MatrixNear(Mb, Ma, 1e-12));
    coriolis_matrix(a, wa, q, v, Ca);
    coriolis_matrix(b, wb, q, v, Cb);
    EXPECT_TRUE(MatrixNear(Cb, Ca, 1e-12, 1e-15));
    gravity_torque(a, wa, q, ga);
    gravity_torque(b, wb, q, gb);
    EXPECT_TRUE(MatrixNear(gb, ga, 1e-12, 1e-14));
    friction_torque(a, v, fa);
    friction_torque(b, v, fb);
    EXPECT_TRUE(MatrixNear(fb, fa, 1e-15));
  }
}

TEST(Robot, ModifiedDhElbowEqualsTheStandardDhElbow) {
  // Modified DH puts each frame at its joint: link 2 is a = l1 away, the centres of mass are at +lc.
  const RobotDescription dh = load_robot_file(model_path("elbow.toml")).robot;
  const ElbowClosedForm c(dh);
  const std::string text = fmt::format(R"([robot]
name = "elbow mdh"
convention = "mdh"
gravity = [0.0, -9.81, 0.0]
[[link]]
name = "upper_arm"
type = "revolute"
a = 0.0
mass = {}
com = [{}, 0.0, 0.0]
inertia = [0.001, {}, {}, 0.0, 0.0, 0.0]
rotor_inertia = {}
[[link]]
name = "forearm"
type = "revolute"
a = {}
mass = {}
com = [{}, 0.0, 0.0]
inertia = [0.001, {}, {}, 0.0, 0.0, 0.0]
rotor_inertia = {}
)",
                                       c.m1, c.lc1, c.I1, c.I1, c.J1, c.l1, c.m2, c.lc2, c.I2, c.I2, c.J2);
  const RobotModel model(load_robot_file(write_scratch("elbow_mdh.toml", text)).robot);
  RobotWorkspace ws(model);
  Matrix M(2, 2);
  Vector g(2), q(2);
  for (double q2 : {-2.0, 0.0, 0.7, 3.0}) {
    q << 0.3, q2;
    mass_matrix(model, ws, q, M);
    EXPECT_TRUE(MatrixNear(M, c.M(q2), 1e-12));
    gravity_torque(model, ws, q, g);
    EXPECT_TRUE(MatrixNear(g, c.g(0.3, q2), 1e-12, 1e-14));
  }
}

TEST(Robot, UrdfFixedToolLinkEqualsAPayload) {
  RobotDescription dh = load_robot_file(model_path("elbow.toml")).robot;
  const ElbowClosedForm c(dh);
  const std::string tool = R"(<joint name="flange" type="fixed"><parent link="forearm"/><child link="tool"/>
    <origin xyz="0.2 0.05 0" rpy="0 0 0.3"/></joint>
  <link name="tool"><inertial><origin xyz="0.1 0 0"/><mass value="0.7"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="marker" type="fixed"><parent link="tool"/><child link="frame_only"/></joint>
  <link name="frame_only"/>)";
  const RobotDescription with_tool = load_robot_file(write_scratch("elbow_tool.urdf", elbow_urdf(c, tool))).robot;
  const RobotDescription bare = load_robot_file(write_scratch("elbow_bare.urdf", elbow_urdf(c))).robot;
  ASSERT_EQ(with_tool.dof(), 2);
  // The tool's point mass at (0.2, 0.05) + Rz(0.3) (0.1, 0) in the forearm frame.
  const Eigen::Vector3d offset(0.2 + 0.1 * std::cos(0.3), 0.05 + 0.1 * std::sin(0.3), 0.0);
  const RobotModel a(with_tool), b(with_payload(bare, 0.7, offset));
  RobotWorkspace wa(a), wb(b);
  Matrix Ma(2, 2), Mb(2, 2);
  Vector ga(2), gb(2);
  Vector q(2);
  q << 0.4, -1.1;
  mass_matrix(a, wa, q, Ma);
  mass_matrix(b, wb, q, Mb);
  EXPECT_TRUE(MatrixNear(Ma, Mb, 1e-12));
  gravity_torque(a, wa, q, ga);
  gravity_torque(b, wb, q, gb);
  EXPECT_TRUE(MatrixNear(ga, gb, 1e-12));
}

TEST(Robot, P560SatisfiesThePassivityIdentityAndHasAPositiveDefiniteInertia) {
  // M'(q) = C(q, q') + C(q, q')^T for the Christoffel C: an oracle independent of KDL's internals.
  const RobotFile file = load_robot_file(model_path("p560.toml"));
  EXPECT_TRUE(file.has_payload);
  const RobotModel model(robot_with_file_payload(file));
  RobotWorkspace ws(model);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  Matrix Mp(6, 6), Mm(6, 6), C(6, 6), M(6, 6);
  for (int trial = 0; trial < 20; ++trial) {
    Vector q(6), v(6);
    for (int i = 0; i < 6; ++i) {
      q(i) = u(rng);
      v(i) = u(rng);
    }
    const double h = 1e-6;
    mass_matrix(model, ws, Vector(q + h * v), Mp);
    mass_matrix(model, ws, Vector(q - h * v), Mm);
    const Matrix Mdot = (Mp - Mm) / (2.0 * h);
    coriolis_matrix(model, ws, q, v, C);
    EXPECT_TRUE(MatrixNear(Matrix(C + C.transpose()), Mdot, 1e-7, 1e-9));
    mass_matrix(model, ws, q, M);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix>(M).eigenvalues().minCoeff(), 0.1);  // rotor inertias
    EXPECT_TRUE(MatrixNear(M, Matrix(M.transpose()), 1e-14));
  }
  // Motor-side values reflected to the joint: G^2 Jm, G^2 B, |G| Tc.
  const LinkDescription& j1 = file.robot.links[0];
  EXPECT_NEAR(j1.rotor_inertia, 62.6111 * 62.6111 * 200e-6, 1e-12);
  EXPECT_NEAR(j1.viscous, 62.6111 * 62.6111 * 1.48e-3, 1e-12);
  EXPECT_NEAR(j1.coulomb_positive, 62.6111 * 0.395, 1e-12);
  EXPECT_NEAR(j1.coulomb_negative, -62.6111 * 0.435, 1e-12);
}

std::string expect_config_error(const std::string& path) {
  try {
    load_robot_file(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << path << " loaded without an error";
  return "";
}

const char* kOneLinkToml = R"([robot]
name = "one"
[[link]]
name = "arm"
type = "TYPE"
a = 0.5
mass = 1.0
com = [-0.25, 0.0, 0.0]
inertia = [INERTIA]
)";

std::string one_link(const std::string& type, const std::string& inertia) {
  std::string text = kOneLinkToml;
  text.replace(text.find("TYPE"), 4, type);
  text.replace(text.find("INERTIA"), 7, inertia);
  return text;
}

// KDL's Newton-Euler inverse dynamics (rotor inertias as joint inertias) and its forward dynamics
// against the pieces: tau = M q'' + C q' + g, q'' = M^-1 (tau - C q' - g - f), with M from
// ChainDynParam plus the rotors and C q', g from their own KDL routines.
TEST(Robot, InverseAndForwardDynamicsEqualTheirPieces) {
  for (const char* name : {"p560.toml", "elbow.toml"}) {
    const RobotFile file = load_robot_file(model_path(name));
    const RobotModel model(robot_with_file_payload(file));
    RobotWorkspace ws(model);
    const int n = model.dof();
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    Vector q(n), qd(n), qdd(n), tau(n), c(n), g(n), f(n), back(n);
    Matrix M(n, n);
    for (int trial = 0; trial < 50; ++trial) {
      for (int i = 0; i < n; ++i) q(i) = u(rng), qd(i) = u(rng), qdd(i) = 5 * u(rng);
      inverse_dynamics(model, ws, q, qd, qdd, tau);
      mass_matrix(model, ws, q, M);
      coriolis_torque(model, ws, q, qd, c);
      gravity_torque(model, ws, q, g);
      EXPECT_TRUE(MatrixNear(tau, Vector(M * qdd + c + g), 1e-12)) << name;
      friction_torque(model, qd, f);
      forward_dynamics(model, ws, q, qd, Vector(tau - f), back);
      const Vector expected = M.llt().solve(Vector(tau - f - c - g));
      EXPECT_TRUE(MatrixNear(back, expected, 1e-10)) << name;
    }
  }
}

TEST(Robot, SmoothFrictionMatchesTheDiscontinuousLawAwayFromRest) {
  const RobotModel model(load_robot_file(model_path("p560.toml")).robot);
  const int n = model.dof();
  Vector qd(n), exact(n), smooth(n);
  qd << 0.5, -0.3, 0.021, -0.021, 1.0, -2.0;
  friction_torque(model, qd, exact);
  smooth_friction_torque(model, qd, 1e-3, smooth);
  EXPECT_TRUE(MatrixNear(smooth, exact, 1e-15));
  qd.setZero();
  smooth_friction_torque(model, qd, 1e-3, smooth);
  EXPECT_EQ(smooth.cwiseAbs().maxCoeff(), 0.0);
  qd(0) = 1e-3;  // tanh(1) of the Coulomb torque
  smooth_friction_torque(model, qd, 1e-3, smooth);
  friction_torque(model, qd, exact);
  const double viscous = model.description().links[0].viscous * 1e-3;
  EXPECT_NEAR(smooth(0) - viscous, std::tanh(1.0) * (exact(0) - viscous), 1e-12);
}

TEST(Robot, BadModelsNameTheLinkAndWhatWasExpected) {
  const std::string not_psd =
      expect_config_error(write_scratch("bad_inertia.toml", one_link("revolute", "0.1, -0.2, 0.1, 0, 0, 0")));
  EXPECT_NE(not_psd.find("link 'arm'"), std::string::npos) << not_psd;
  EXPECT_NE(not_psd.find("positive semi-definite"), std::string::npos) << not_psd;

  const std::string bad_type =
      expect_config_error(write_scratch("bad_type.toml", one_link("spherical", "0.1, 0.1, 0.1, 0, 0, 0")));
  EXPECT_NE(bad_type.find("link 'arm'"), std::string::npos) << bad_type;
  EXPECT_NE(bad_type.find("\"revolute\" or \"prismatic\""), std::string::npos) << bad_type;

  std::string no_inertia = one_link("revolute", "0.1, 0.1, 0.1, 0, 0, 0");
  no_inertia.erase(no_inertia.find("inertia ="));
  const std::string missing = expect_config_error(write_scratch("no_inertia.toml", no_inertia));
  EXPECT_NE(missing.find("link 'arm'"), std::string::npos) << missing;
  EXPECT_NE(missing.find("missing inertial"), std::string::npos) << missing;

  const ElbowClosedForm c(load_robot_file(model_path("elbow.toml")).robot);
  std::string urdf = elbow_urdf(c);
  std::string unknown = urdf;
  unknown.replace(unknown.find("type=\"revolute\""), 15, "type=\"helical\"");
  const std::string u = expect_config_error(write_scratch("unknown.urdf", unknown));
  EXPECT_NE(u.find("link 'forearm'"), std::string::npos) << u;
  EXPECT_NE(u.find("\"helical\""), std::string::npos) << u;

  std::string floating = urdf;
  floating.replace(floating.find("type=\"revolute\""), 15, "type=\"floating\"");
  const std::string f = expect_config_error(write_scratch("floating.urdf", floating));
  EXPECT_NE(f.find("link 'forearm'"), std::string::npos) << f;
  EXPECT_NE(f.find("floating"), std::string::npos) << f;

  std::string no_inertial = urdf;
  const std::size_t at = no_inertial.find("<inertial>", no_inertial.find("<link name=\"forearm\">"));
  no_inertial.erase(at, no_inertial.find("</inertial>", at) + 11 - at);
  const std::string n = expect_config_error(write_scratch("no_inertial.urdf", no_inertial));
  EXPECT_NE(n.find("link 'forearm'"), std::string::npos) << n;
  EXPECT_NE(n.find("<inertial>"), std::string::npos) << n;

  std::string negative = urdf;
  negative.replace(negative.find("iyy=\""), 5, "iyy=\"-");
  const std::string neg = expect_config_error(write_scratch("negative.urdf", negative));
  EXPECT_NE(neg.find("link 'upper_arm'"), std::string::npos) << neg;

  const std::string broken = expect_config_error(write_scratch("broken.urdf", "<robot name=\"x\"><link name=\"a\">"));
  EXPECT_NE(broken.find("broken.urdf"), std::string::npos) << broken;
  EXPECT_NE(broken.find("does not parse"), std::string::npos) << broken;

  const std::string absent = expect_config_error("/nonexistent/robot.toml");
  EXPECT_NE(absent.find("cannot open"), std::string::npos) << absent;
}

// URDF graphs: not a tree, or too large, is an error naming the link or joint, found without
// recursion and quickly (a cycle once looped forever; a long chain overflowed the stack).
std::string urdf_link(const std::string& name) {
  return "<link name=\"" + name +
         "\"><inertial><mass value=\"1\"/><inertia ixx=\"0.1\" iyy=\"0.1\" izz=\"0.1\" ixy=\"0\" ixz=\"0\" "
         "iyz=\"0\"/></inertial></link>\n";
}
std::string urdf_joint(const std::string& name, const std::string& parent, const std::string& child, bool fixed) {
  return "<joint name=\"" + name + "\" type=\"" + (fixed ? "fixed" : "revolute") + "\"><parent link=\"" + parent +
         "\"/><child link=\"" + child + "\"/><axis xyz=\"0 0 1\"/>" +
         (fixed ? "" : "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>") + "</joint>\n";
}
std::string urdf_robot(const std::string& body) {
  return "<?xml version=\"1.0\"?>\n<robot name=\"r\">\n" + body + "</robot>\n";
}

TEST(Robot, UrdfGraphsMustBeBoundedTrees) {
  auto message = [](const std::string& name, const std::string& text) {
    try {
      load_robot_urdf(write_scratch(name, text));
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string abc = urdf_link("a") + urdf_link("b") + urdf_link("c");
  EXPECT_NE(
      message("two_parents.urdf", urdf_robot(abc + urdf_joint("j1", "a", "b", false) +
                                             urdf_joint("j2", "b", "c", false) + urdf_joint("j3", "a", "c", false)))
          .find("link 'c' has two parent joints"),
      std::string::npos);
  EXPECT_NE(message("self.urdf", urdf_robot(urdf_link("a") + urdf_link("b") + urdf_joint("j1", "a", "b", false) +
                                            urdf_joint("j2", "b", "b", true)))
                .find("joint 'j2' has link 'b' as both its parent and its child"),
            std::string::npos);
  EXPECT_NE(message("fixed_cycle.urdf", urdf_robot(abc + urdf_joint("j1", "a", "b", false) +
                                                   urdf_joint("j2", "b", "c", true) + urdf_joint("j3", "c", "b", true)))
                .find("two parent joints"),
            std::string::npos);
  std::string chain = urdf_link("base") + urdf_link("l0") + urdf_joint("m", "base", "l0", false);
  for (int i = 1; i < 200000; ++i)
    chain += urdf_link("l" + std::to_string(i)) +
             urdf_joint("f" + std::to_string(i), "l" + std::to_string(i - 1), "l" + std::to_string(i), true);
  EXPECT_NE(message("long.urdf", urdf_robot(chain)).find("at most 10000 links"), std::string::npos);
  // A long fixed chain within the limit loads: its links are merged into the one moving link.
  std::string shorter = urdf_link("base") + urdf_link("l0") + urdf_joint("m", "base", "l0", false);
  for (int i = 1; i < 5000; ++i)
    shorter += urdf_link("l" + std::to_string(i)) +
               urdf_joint("f" + std::to_string(i), "l" + std::to_string(i - 1), "l" + std::to_string(i), true);
  const RobotFile file = load_robot_urdf(write_scratch("long5k.urdf", urdf_robot(shorter)));
  ASSERT_EQ(file.robot.dof(), 1);
  EXPECT_NEAR(file.robot.links[0].inertial.mass, 5000.0, 1e-9);
}

TEST(Robot, UrdfInertialsThatUrdfdomCouldNotReadAreErrorsNotZeros) {
  // urdfdom logs these and carries on with a zero mass or inertia; dyra must not.
  auto message = [](const std::string& inertial) {
    const std::string text = urdf_robot("<link name=\"base\"/>\n<link name=\"arm\">" + inertial + "</link>\n" +
                                        urdf_joint("j", "base", "arm", false));
    try {
      parse_robot_urdf(text, "mem.urdf");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string inertia = R"(<inertia ixx="0.1" iyy="0.2" izz="0.3" ixy="0" ixz="0" iyz="0"/>)";
  ASSERT_EQ(message("<inertial><mass value=\"2\"/>" + inertia + "</inertial>"), "no error");
  for (const auto& [inertial, expected] : std::vector<std::pair<std::string, std::string>>{
           {R"(<inertial><mass value="2"/><inertia ixx="nan" iyy="0.2" izz="0.3" ixy="0" ixz="0" iyz="0"/></inertial>)",
            "ixx is not a valid double"},
           {R"(<inertial><mass value="2"/><inertia ixx="abc" iyy="0.2" izz="0.3" ixy="0" ixz="0" iyz="0"/></inertial>)",
            "ixx is not a valid double"},
           {R"(<inertial><mass value="2"/><inertia iyy="0.2" izz="0.3" ixy="0" ixz="0" iyz="0"/></inertial>)",
            "missing ixx"},
           {R"(<inertial><mass value="2"/></inertial>)", "must have inertia element"},
           {"<inertial>" + inertia + "</inertial>", "must have a mass element"},
           {"<inertial><mass value=\"nan\"/>" + inertia + "</inertial>", "mass [nan] is not a float"},
           {"<inertial><origin xyz=\"abc 0 0\"/><mass value=\"2\"/>" + inertia + "</inertial>", "[abc]"}}) {
    const std::string m = message(inertial);
    EXPECT_NE(m.find("mem.urdf: the URDF has errors"), std::string::npos) << inertial << "\n" << m;
    EXPECT_NE(m.find(expected), std::string::npos) << inertial << "\n" << m;
  }
}

TEST(Robot, UrdfEntitiesAndXacroAreNamed) {
  const std::string plain = urdf_robot(urdf_link("a") + urdf_link("b") + urdf_joint("j", "a", "b", false));
  std::string entities = plain;
  entities.insert(entities.find("<robot"), "<!DOCTYPE robot [ <!ENTITY m \"1\"> ]>\n");
  try {
    parse_robot_urdf(entities, "e.urdf");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("<!ENTITY> declaration"), std::string::npos) << e.what();
  }
  std::string xacro = plain;
  xacro.replace(xacro.find("<robot name=\"r\">"), 16,
                "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">");
  xacro.replace(xacro.find("<mass value=\"1\"/>"), 18, "<mass value=\"${m}\"/>");
  try {
    parse_robot_urdf(xacro, "x.urdf");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("xacro file"), std::string::npos) << e.what();
  }
}

TEST(Robot, CombineInertialsIsTheParallelAxisTheorem) {
  LinkInertial a, b;
  a.mass = 2.0;
  a.com = {1.0, 0.0, 0.0};
  a.inertia = Eigen::Vector3d(0.1, 0.2, 0.3).asDiagonal();
  b.mass = 2.0;
  b.com = {-1.0, 0.0, 0.0};
  b.inertia = Eigen::Vector3d(0.1, 0.2, 0.3).asDiagonal();
  const LinkInertial s = combine_inertials(a, b);
  EXPECT_DOUBLE_EQ(s.mass, 4.0);
  EXPECT_TRUE(MatrixNear(s.com, Eigen::Vector3d::Zero(), 0.0, 1e-15));
  // Two 2 kg masses 1 m from the axis add 4 kg m^2 about y and z, nothing about x.
  EXPECT_TRUE(MatrixNear(Eigen::Vector3d(s.inertia.diagonal()), Eigen::Vector3d(0.2, 4.4, 4.6), 1e-15));
}

// Values past the documented physical ranges (a typo of 1e300 kg, or gravity 1e300) are refused
// with the range, where they would overflow every bound to inf.
TEST(Robot, ValuesPastThePhysicalRangesAreRefusedWithTheRange) {
  const RobotDescription good = load_robot_file(model_path("elbow.toml")).robot;
  std::string error;
  ASSERT_TRUE(good.IsValid(&error)) << error;
  struct Case {
    std::function<void(RobotDescription&)> spoil;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {[](RobotDescription& r) { r.links[1].inertial.mass = 1e300; }, "mass 1e+300 kg; expected at most 1e+06"},
      {[](RobotDescription& r) { r.gravity = Eigen::Vector3d(0, 0, -1e300); }, "gravity of magnitude 1e+300"},
      {[](RobotDescription& r) { r.links[0].inertial.com = Eigen::Vector3d(5e3, 0, 0); }, "centre of mass 5000 m"},
      {[](RobotDescription& r) { r.links[0].after_joint.translation() = Eigen::Vector3d(0, 2e3, 0); },
       "a joint offset of 2000 m"},
      {[](RobotDescription& r) { r.links[1].rotor_inertia = 1e7; }, "an inertia of 1e+07 kg m^2"},
      {[](RobotDescription& r) { r.links[1].viscous = 1e12; }, "a friction value above 1e+09"},
      {[](RobotDescription& r) { r.links[1].velocity_limit = 1e9; }, "velocity limit 1e+09"},
  };
  for (const Case& c : cases) {
    RobotDescription r = good;
    c.spoil(r);
    error.clear();
    EXPECT_FALSE(r.IsValid(&error)) << c.expected;
    EXPECT_NE(error.find(c.expected), std::string::npos) << error;
  }
}

}  // namespace
}  // namespace dyra
