// MuJoCo as a second rigid-body engine for dyra's own (KDL) dynamics, both ways:
// - every TOML and URDF model in models/ written as MJCF by robot_mjcf (each joint's fixed transforms
//   as body frames, the rotor inertia as MuJoCo's armature, the link inertia in the body frame) and
//   compiled by MuJoCo;
// - every MJCF file (the gallery's in models/, tests/models/mjcf_features.xml) compiled
//   by MuJoCo and read by dyra's MJCF reader into KDL.
// M(q), g(q) and c(q, q') = C(q, q') q' are compared at random states: mj_fullM against mass_matrix,
// the bias force at rest against gravity_torque, and the bias at q' minus the one at rest against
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
#include <tuple>
#include <utility>

#include "dyra/io/mjcf_file.hpp"
#include "dyra/io/robot_file.hpp"
#include "dyra/robot/robot.hpp"
#include "scratch_files.hpp"

namespace dyra {
namespace {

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

// dyra's `robot` against MuJoCo's `mj`, whose first n degrees of freedom are the robot's joints and
// the rest (a gripper's) stand at `others` (qpos beyond the robot's), at rest.
Differences compare_engines(const RobotDescription& robot, MujocoModel& mj, int samples,
                            const std::vector<double>& others = {}) {
  const RobotModel model(robot);
  RobotWorkspace workspace(model);
  Differences worst;
  if (!mj.model) return {1.0, 1.0, 1.0};
  const int n = model.dof(), nv = mj.model->nv;
  EXPECT_EQ(mj.model->nq, nv);
  EXPECT_EQ(nv, n + static_cast<int>(others.size()));
  std::mt19937_64 rng(38);
  std::uniform_real_distribution<double> angle(-3.0, 3.0), speed(-2.0, 2.0);
  Eigen::VectorXd q(n), qdot(n), g(n), c(n);
  Eigen::MatrixXd m(n, n);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> full_m(nv, nv);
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
    std::copy(others.begin(), others.end(), d->qpos + n);
    std::fill(d->qvel, d->qvel + nv, 0.0);
    mj_forward(mj.model.get(), d);
    mj_fullM(mj.model.get(), full_m.data(), d->qM);
    const Eigen::MatrixXd mujoco_m = full_m.topLeftCorner(n, n);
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

Differences compare_with_mujoco(const RobotDescription& robot, int samples) {
  MujocoModel mj = load(robot_mjcf(robot));
  return compare_engines(robot, mj, samples);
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
  RobotDescription robot = with_rigid_body_inertias(file.robot, &changed);
  for (LinkDescription& link : robot.links)
    link.coulomb_positive = link.coulomb_negative = 0.0;  // P560's is asymmetric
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
  MujocoModel mj = load(robot_mjcf(wrong));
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

MujocoModel load_file(const std::string& path) {
  MujocoModel m;
  char error[1000] = "";
  m.model.reset(mj_loadXML(path.c_str(), nullptr, error, sizeof error));
  EXPECT_TRUE(m.model) << path << ": " << error;
  if (m.model) m.data.reset(mj_makeData(m.model.get()));
  return m;
}

// An MJCF file as MuJoCo compiles it against dyra's reading of it: the gallery's arms, and the
// features file's welded mount and plate, off-origin anchors, reference positions, two hinges in
// one body, a slide, and its two fingers frozen (finger_b at 0.3 rad, finger_a at its reference).
struct MjcfCase {
  const char* file;
  UrdfChain chain;
  std::vector<double> others;  // MuJoCo's qpos beyond the chain's: the frozen fingers
};

class MjcfEngines : public ::testing::TestWithParam<MjcfCase> {};

TEST_P(MjcfEngines, DyrasReadingOfTheFileAgreesWithMujocosOwn) {
  const MjcfCase& c = GetParam();
  const std::string path = testing::source_path(c.file);
  const RobotFile file = load_robot_file(path, c.chain);
  MujocoModel mj = load_file(path);
  const Differences d = compare_engines(file.robot, mj, 20, c.others);
  RecordProperty("max_relative_differences", fmt::format("M {:.2g}, g {:.2g}, c {:.2g}", d.m, d.g, d.c));
  EXPECT_LT(d.m, 1e-10) << c.file;
  EXPECT_LT(d.g, 1e-10) << c.file;
  EXPECT_LT(d.c, 1e-10) << c.file;
  // Armature, damping and frictionloss are read per joint.
  for (int i = 0; i < file.robot.dof(); ++i) {
    const int j = mj_name2id(mj.model.get(), mjOBJ_JOINT, file.robot.links[i].joint.c_str());
    ASSERT_GE(j, 0) << file.robot.links[i].joint;
    const int dof = mj.model->jnt_dofadr[j];
    EXPECT_EQ(file.robot.links[i].rotor_inertia, mj.model->dof_armature[dof]);
    EXPECT_EQ(file.robot.links[i].viscous, mj.model->dof_damping[dof]);
    EXPECT_EQ(file.robot.links[i].coulomb_positive, mj.model->dof_frictionloss[dof]);
  }
}

INSTANTIATE_TEST_SUITE_P(
    EveryMjcfFile, MjcfEngines,
    ::testing::Values(MjcfCase{"models/iiwa14.xml", {}, {}}, MjcfCase{"models/gen3.xml", {}, {}},
                      MjcfCase{"models/ur5e.xml", {}, {}},
                      MjcfCase{"models/panda_menagerie.xml", UrdfChain{"", "hand", {}}, {0.0, 0.0}},
                      MjcfCase{"tests/models/mjcf_features.xml", UrdfChain{"", "l4", {{"fb", 0.3}}}, {0.0, 0.3}},
                      MjcfCase{"tests/models/mjcf_features.xml", UrdfChain{"mount", "l4", {{"fb", 0.3}}}, {0.0, 0.3}}));

// The gallery's URDFs through MuJoCo's own URDF import, with the overlays' armature given to MuJoCo
// (URDF cannot carry it) and the Panda's fingers at the overlay's freeze values (0, MuJoCo's
// qpos0), against dyra's URDF + overlay: 1e-10 for the UR5 (measured 1e-14). The Panda's links have
// full inertia tensors, which MuJoCo's importer diagonalizes by an iterative eigensolver (robot_mjcf
// gives it principal axes instead): its M and c differ by 3e-8 while g (masses and centres only)
// agrees to 1e-15, so 1e-7 for its M and c.
TEST(MujocoOracle, TheGallerysUrdfsThroughMujocosUrdfImportAgree) {
  for (const auto& [urdf, overlay, fingers, tolerance] :
       {std::tuple{"models/ur5.urdf", "models/ur5_overlay.toml", 0, 1e-10},
        std::tuple{"models/panda.urdf", "models/panda_overlay.toml", 2, 1e-7}}) {
    const RobotFile file = load_robot_file(testing::source_path(overlay));
    MujocoModel mj = load_file(testing::source_path(urdf));
    ASSERT_TRUE(mj.model) << urdf;
    for (const LinkDescription& link : file.robot.links) {
      const int j = mj_name2id(mj.model.get(), mjOBJ_JOINT, link.joint.c_str());
      ASSERT_GE(j, 0) << link.joint;
      mj.model->dof_armature[mj.model->jnt_dofadr[j]] = link.rotor_inertia;
    }
    const Differences d = compare_engines(file.robot, mj, 20, std::vector<double>(fingers, 0.0));
    RecordProperty(urdf, fmt::format("M {:.2g}, g {:.2g}, c {:.2g}", d.m, d.g, d.c));
    EXPECT_LT(d.m, tolerance) << urdf;
    EXPECT_LT(d.g, 1e-10) << urdf;
    EXPECT_LT(d.c, tolerance) << urdf;
  }
}

}  // namespace
}  // namespace dyra
