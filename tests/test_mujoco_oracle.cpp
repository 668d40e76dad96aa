// MuJoCo as a second rigid-body engine for dyra's own (KDL) dynamics: every model in models/ is written
// as MJCF from its RobotDescription (each joint's fixed transforms as body frames, the rotor inertia as
// MuJoCo's armature, the link inertia in the body frame), loaded by MuJoCo's own compiler, and M(q),
// g(q) and c(q, q') = C(q, q') q' compared at random states: mj_fullM against mass_matrix, the bias
// force at rest against gravity_torque, and the bias at q' minus the one at rest against
// coriolis_torque. Tolerance 1e-10 relative to the largest entry of each (the engines' own
// rounding is about 1e-15; issue 38 asks for 1e-10).

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <utility>

#include "dyra/io/robot_file.hpp"
#include "dyra/robot/robot.hpp"
#include "scratch_files.hpp"

namespace dyra {
namespace {

std::string numbers(const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::ostringstream out;
  out.precision(17);
  for (Eigen::Index i = 0; i < v.size(); ++i) out << (i ? " " : "") << v(i);
  return out.str();
}

std::string frame(const Eigen::Isometry3d& t) {
  const Eigen::Quaterniond q(t.linear());
  return "pos=\"" + numbers(t.translation()) + "\" quat=\"" + numbers(Eigen::Vector4d(q.w(), q.x(), q.y(), q.z())) +
         "\"";
}

// The chain as nested bodies: body i's frame is the one its joint moves in (parent link frame times
// before_joint), so body i sits at after_joint(i-1) * before_joint(i) in body i-1.
std::string mjcf(const RobotDescription& robot) {
  std::ostringstream xml;
  // boundmass: the P560's base link has mass 0, which MuJoCo refuses for a moving body; 1e-12 kg
  // moves no entry by more than 1e-11 of its size.
  xml << "<mujoco model=\"dyra\">\n  <compiler boundmass=\"1e-12\" boundinertia=\"1e-12\"/>\n";
  xml << "  <option gravity=\"" << numbers(robot.gravity) << "\"/>\n  <worldbody>\n";
  Eigen::Isometry3d previous_after = Eigen::Isometry3d::Identity();
  for (const LinkDescription& link : robot.links) {
    xml << "<body name=\"" << link.name << "\" " << frame(previous_after * link.before_joint) << ">\n";
    xml << "<joint name=\"" << link.joint << "\" type=\"" << (link.type == JointType::kPrismatic ? "slide" : "hinge")
        << "\" axis=\"" << numbers(link.axis.normalized()) << "\" armature=\""
        << numbers(Eigen::VectorXd::Constant(1, link.rotor_inertia)) << "\" limited=\"false\"/>\n";
    // The inertia in the body frame, given to MuJoCo in its principal axes: MuJoCo's own
    // diagonalization of a fullinertia is iterative and moved the Panda's M by 3e-8.
    const Eigen::Matrix3d r = link.after_joint.linear();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(r * link.inertial.inertia * r.transpose());
    Eigen::Matrix3d axes = eig.eigenvectors();
    if (axes.determinant() < 0.0) axes.col(2) *= -1.0;
    const Eigen::Quaterniond principal(axes);
    xml << "<inertial pos=\"" << numbers(link.after_joint * link.inertial.com) << "\" quat=\""
        << numbers(Eigen::Vector4d(principal.w(), principal.x(), principal.y(), principal.z())) << "\" mass=\""
        << numbers(Eigen::VectorXd::Constant(1, link.inertial.mass)) << "\" diaginertia=\""
        << numbers(eig.eigenvalues().cwiseMax(0.0)) << "\"/>\n";
    previous_after = link.after_joint;
  }
  for (std::size_t i = 0; i < robot.links.size(); ++i) xml << "</body>\n";
  xml << "  </worldbody>\n</mujoco>\n";
  return xml.str();
}

struct MujocoModel {
  std::unique_ptr<mjModel, void (*)(mjModel*)> model{nullptr, mj_deleteModel};
  std::unique_ptr<mjData, void (*)(mjData*)> data{nullptr, mj_deleteData};
};

MujocoModel load(const std::string& xml) {
  MujocoModel m;
  std::unique_ptr<mjVFS, void (*)(mjVFS*)> vfs(new mjVFS, [](mjVFS* v) {
    mj_deleteVFS(v);
    delete v;
  });
  mj_defaultVFS(vfs.get());
  EXPECT_EQ(mj_makeEmptyFileVFS(vfs.get(), "robot.xml", static_cast<int>(xml.size())), 0);
  const int file = mj_findFileVFS(vfs.get(), "robot.xml");
  std::copy(xml.begin(), xml.end(), static_cast<char*>(vfs->filedata[file]));
  char error[1000] = "";
  m.model.reset(mj_loadXML("robot.xml", vfs.get(), error, sizeof error));
  EXPECT_TRUE(m.model) << error << "\n" << xml;
  if (m.model) m.data.reset(mj_makeData(m.model.get()));
  return m;
}

double relative_error(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(b.cwiseAbs().maxCoeff(), 1e-300);
}

// The largest relative differences of M, g and c over `samples` random states.
struct Differences {
  double m = 0.0, g = 0.0, c = 0.0;
};

Differences compare_with_mujoco(const RobotDescription& robot, int samples) {
  const RobotModel model(robot);
  RobotWorkspace workspace(model);
  MujocoModel mj = load(mjcf(robot));
  Differences worst;
  if (!mj.model) return {1.0, 1.0, 1.0};
  const int n = model.dof();
  EXPECT_EQ(mj.model->nv, n);
  std::mt19937_64 rng(38);
  std::uniform_real_distribution<double> angle(-3.0, 3.0), speed(-2.0, 2.0);
  Eigen::VectorXd q(n), qdot(n), g(n), c(n);
  Eigen::MatrixXd m(n, n);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> mujoco_m(n, n);
  for (int sample = 0; sample < samples; ++sample) {
    for (int i = 0; i < n; ++i) {
      q(i) = angle(rng);
      qdot(i) = speed(rng);
    }
    mass_matrix(model, workspace, q, m);
    gravity_torque(model, workspace, q, g);
    coriolis_torque(model, workspace, q, qdot, c);
    mjData* d = mj.data.get();
    std::copy(q.data(), q.data() + n, d->qpos);
    std::fill(d->qvel, d->qvel + n, 0.0);
    mj_forward(mj.model.get(), d);
    mj_fullM(mj.model.get(), mujoco_m.data(), d->qM);
    const Eigen::VectorXd mujoco_g = Eigen::Map<const Eigen::VectorXd>(d->qfrc_bias, n);
    std::copy(qdot.data(), qdot.data() + n, d->qvel);
    mj_forward(mj.model.get(), d);
    const Eigen::VectorXd mujoco_c = Eigen::Map<const Eigen::VectorXd>(d->qfrc_bias, n) - mujoco_g;
    worst.m = std::max(worst.m, relative_error(m, mujoco_m));
    worst.g = std::max(worst.g, relative_error(g, mujoco_g));
    worst.c = std::max(worst.c, relative_error(c, mujoco_c));
  }
  return worst;
}

// The model with every link's principal moments raised, where needed, to A + B >= C (the same
// change for both engines). MuJoCo refuses a link without it, as no rigid body violates it; the
// P560's links 1 (inertia about its joint axis only) and 3 (Corke's [0.066, 0.086, 0.0125]: Ixx +
// Izz < Iyy) do. The elbow, the UR5 and the Panda are left as they are.
RobotDescription with_rigid_body_inertias(RobotDescription robot, int* changed) {
  *changed = 0;
  for (LinkDescription& link : robot.links) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(link.inertial.inertia);
    Eigen::Vector3d moments = eig.eigenvalues();  // ascending
    const double deficit = moments(2) - moments(0) - moments(1);
    if (deficit <= 0.0) continue;
    moments(0) += deficit / 2;
    moments(1) += deficit / 2;
    link.inertial.inertia = eig.eigenvectors() * moments.asDiagonal() * eig.eigenvectors().transpose();
    ++*changed;
  }
  return robot;
}

class MujocoOracle : public ::testing::TestWithParam<std::pair<const char*, int>> {};

TEST_P(MujocoOracle, MassMatrixGravityAndCoriolisAgreeWithMujoco) {
  const auto [name, links_to_balance] = GetParam();
  const RobotFile file = load_robot_file(testing::source_path(std::string("models/") + name));
  int changed = 0;
  const RobotDescription robot = with_rigid_body_inertias(file.robot, &changed);
  EXPECT_EQ(changed, links_to_balance) << name;
  const Differences d = compare_with_mujoco(robot, 20);
  RecordProperty("max_relative_differences", fmt::format("M {:.2g}, g {:.2g}, c {:.2g}", d.m, d.g, d.c));
  EXPECT_LT(d.m, 1e-10) << name;
  EXPECT_LT(d.g, 1e-10) << name;
  EXPECT_LT(d.c, 1e-10) << name;
}

INSTANTIATE_TEST_SUITE_P(EveryModel, MujocoOracle,
                         ::testing::Values(std::pair{"elbow.toml", 0}, std::pair{"p560.toml", 2},
                                           std::pair{"ur5_overlay.toml", 0}, std::pair{"panda_overlay.toml", 0}));

// The oracle is not vacuous: an armature off by 1 % on one joint is seen.
TEST(MujocoOracle, AWrongArmatureIsSeen) {
  const RobotFile file = load_robot_file(testing::source_path("models/elbow.toml"));
  RobotDescription wrong = file.robot;
  wrong.links[1].rotor_inertia *= 1.01;
  MujocoModel mj = load(mjcf(wrong));
  ASSERT_TRUE(mj.model);
  const RobotModel model(file.robot);
  RobotWorkspace workspace(model);
  Eigen::VectorXd q = Eigen::VectorXd::Constant(2, 0.4);
  Eigen::MatrixXd m(2, 2);
  mass_matrix(model, workspace, q, m);
  std::copy(q.data(), q.data() + 2, mj.data->qpos);
  mj_forward(mj.model.get(), mj.data.get());
  Eigen::Matrix<double, 2, 2, Eigen::RowMajor> mujoco_m;
  mj_fullM(mj.model.get(), mujoco_m.data(), mj.data->qM);
  EXPECT_GT(relative_error(m, mujoco_m), 1e-3);
}

}  // namespace
}  // namespace dyra
