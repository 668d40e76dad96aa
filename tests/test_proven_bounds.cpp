// Proven bounds: the templated rigid-body recursions against KDL, the interval enclosures, outward
// rounding, closed forms (the planar elbow's M(q2), a pendulum's alpha_Psi), proven >= searched on
// every Table C1 loop, and the same bits for any thread count.

#include <gtest/gtest.h>
#include <mpfr.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <array>
#include <cmath>
#include <map>
#include <random>

#include "dyra/io/robot_file.hpp"
#include "dyra/robot/bounds.hpp"
#include "dyra/robot/proven_bounds.hpp"
#include "pendulum_fixture.hpp"
#include "robot/bounds/affine_arithmetic.hpp"
#include "robot/bounds/affine_matrix.hpp"
#include "robot/bounds/box_dynamics.hpp"
#include "robot/bounds/chain_dynamics.hpp"
#include "robot/bounds/interval.hpp"
#include "robot/bounds/interval_matrix.hpp"
#include "robot/bounds/joint_box_bound.hpp"
#include "robot/bounds/preconditioned_solve.hpp"
#include "robot/bounds/state_box_bound.hpp"
#include "robot/bounds/taylor3_model.hpp"
#include "robot/bounds/taylor_model.hpp"
#include "robot/bounds/third_order_mass.hpp"
#include "sanitizers.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

using proven::Interval;
using testing::MatrixNear;
using testing::RelativeNear;

// The sanitizer build runs the interval code 20-30x slower: the branch-and-bound cases there use a
// tenth of the budget (the same checks, a looser gap).
constexpr long kBoxBudget = DYRA_UNDER_ASAN ? 100 : 1000;
constexpr double kMassGap = DYRA_UNDER_ASAN ? 1e-2 : 1e-3;
constexpr double kTightGap = DYRA_UNDER_ASAN ? 1e-5 : 1e-7;

std::string model_path(const char* name) { return std::string(DYRA_SOURCE_DIR) + "/models/" + name; }

struct NamedModel {
  std::string name;
  RobotDescription robot;
};

std::vector<NamedModel> every_model() {
  std::vector<NamedModel> models;
  for (const char* name :
       {"elbow.toml", "elbow_aid_estimate.toml", "p560.toml", "ur5_overlay.toml", "panda_overlay.toml", "ur5.urdf"})
    models.push_back({name, load_robot_file(model_path(name)).robot});
  return models;
}

// A gallery arm with a payload range and its searched bounds at a light effort (tightest-minv).
struct PayloadCase {
  RobotDescription robot;
  Estimate estimate;
  BoundsOptions options;
  BoundsSummary searched;
};

PayloadCase searched_payload_case(const char* model, const PayloadRange& payload) {
  PayloadCase c;
  c.robot = load_robot_file(model_path(model)).robot;
  c.estimate.payload = payload;
  c.options.sobol_points = 1 << 10;
  c.options.starts = 2;
  c.options.psi_method = PsiMethod::kTightestMinv;
  c.searched = compute_bounds(c.robot, c.estimate, c.options);
  return c;
}

// alpha_M and M_u alone, to a relative gap.
ProvenBoundsOptions mass_bounds_only(double gap) {
  ProvenBoundsOptions o;
  o.gap_tolerance = gap;
  o.majorant = false;
  return o;
}

Vector random_in_limits(const RobotDescription& r, std::mt19937_64& rng) {
  Vector q(r.dof());
  for (int i = 0; i < r.dof(); ++i)
    q(i) = std::uniform_real_distribution<double>(r.links[i].lower, r.links[i].upper)(rng);
  return q;
}

struct DoubleDynamics {
  proven::ChainData chain;
  proven::ChainScratch<double> scratch;
  std::vector<double> s, c;
  DoubleDynamics(const RobotDescription& r, const Eigen::Vector3d& offset)
      : chain(proven::chain_data(r, offset)), scratch(r.dof()), s(r.dof()), c(r.dof()) {}
  void poses(const Vector& q) {
    for (int i = 0; i < q.size(); ++i) proven::sin_cos(q(i), &s[i], &c[i]);
    proven::chain_poses(chain, q.data(), s.data(), c.data(), scratch);
  }
  Matrix M(double payload) {
    Matrix m(chain.dof(), chain.dof());
    std::vector<double> a(chain.dof() * chain.dof());
    proven::chain_mass_matrix(chain, payload, scratch, a.data());
    for (int i = 0; i < chain.dof(); ++i)
      for (int j = 0; j < chain.dof(); ++j) m(i, j) = a[i * chain.dof() + j];
    return m;
  }
  Vector bias(double payload, const Vector& qdot, bool gravity) {
    Vector t(chain.dof());
    proven::chain_bias_torque(chain, payload, qdot.data(), gravity, scratch, t.data());
    return t;
  }
};

TEST(ChainDynamics, EqualsKdlOnEveryModelWithAndWithoutPayload) {
  std::mt19937_64 rng(7);
  const Eigen::Vector3d offset(0.02, -0.01, 0.07);
  for (const NamedModel& m : every_model()) {
    for (double payload : {0.0, 1.3}) {
      SCOPED_TRACE(m.name + (payload > 0.0 ? " with payload" : ""));
      const RobotModel kdl(with_payload(m.robot, payload, offset));
      RobotWorkspace ws(kdl);
      DoubleDynamics dyn(m.robot, offset);
      const int n = m.robot.dof();
      Matrix M(n, n);
      Vector c(n), g(n);
      for (int k = 0; k < 40; ++k) {
        const Vector q = random_in_limits(m.robot, rng);
        const Vector qdot = Vector::Random(n) * 3.0;
        mass_matrix(kdl, ws, q, M);
        coriolis_torque(kdl, ws, q, qdot, c);
        gravity_torque(kdl, ws, q, g);
        dyn.poses(q);
        EXPECT_TRUE(MatrixNear(dyn.M(payload), M, 1e-12));
        EXPECT_TRUE(MatrixNear(dyn.bias(payload, qdot, false), c, 1e-12, 1e-12));
        EXPECT_TRUE(MatrixNear(dyn.bias(payload, Vector::Zero(n), true), g, 1e-12, 1e-12));
      }
    }
  }
}

// The last joint is dropped from the boxes only where M, c and g really do not depend on it: the
// P560's and UR5's last bodies (and a payload on the axis) are symmetric about the joint's axis, and
// the recursions give the same values for any last angle; a payload or centre of mass 1 mm off the
// axis, or unequal inertias across it, make the values depend on it and the check says so.
TEST(ChainDynamics, LastJointIsFreeExactlyWhenItsBodyIsSymmetricAboutItsAxis) {
  std::mt19937_64 rng(41);
  const Eigen::Vector3d on_axis(0.0, 0.0, 0.1), off_axis(0.001, 0.0, 0.1);
  const RobotDescription p560 = load_robot_file(model_path("p560.toml")).robot;
  RobotDescription off_com = p560, unequal = p560;
  off_com.links.back().inertial.com.x() = 0.001;
  unequal.links.back().inertial.inertia(0, 0) *= 1.0 + 1e-9;
  struct Expectation {
    std::string name;
    RobotDescription robot;
    Eigen::Vector3d offset;
    bool free;
  };
  const std::vector<Expectation> cases = {
      {"p560", p560, on_axis, true},
      {"ur5_overlay", load_robot_file(model_path("ur5_overlay.toml")).robot, on_axis, true},
      {"ur5.urdf", load_robot_file(model_path("ur5.urdf")).robot, on_axis, true},
      {"panda_overlay", load_robot_file(model_path("panda_overlay.toml")).robot, on_axis, false},
      {"elbow", load_robot_file(model_path("elbow.toml")).robot, on_axis, false},
      {"p560, payload off the axis", p560, off_axis, false},
      {"p560, centre of mass off the axis", p560, on_axis, false},
      {"p560, unequal inertias", unequal, on_axis, false},
  };
  for (const Expectation& e : cases) {
    SCOPED_TRACE(e.name);
    const RobotDescription& robot = e.name == "p560, centre of mass off the axis" ? off_com : e.robot;
    DoubleDynamics dyn(robot, e.offset);
    EXPECT_EQ(proven::last_joint_is_free(dyn.chain), e.free);
    const int n = robot.dof();
    double moved = 0.0;
    for (int k = 0; k < 20; ++k) {
      Vector q = random_in_limits(robot, rng);
      const Vector qdot = Vector::Random(n) * 3.0;
      dyn.poses(q);
      const Matrix M = dyn.M(1.2);
      const Vector c = dyn.bias(1.2, qdot, false), g = dyn.bias(1.2, Vector::Zero(n), true);
      q(n - 1) += std::uniform_real_distribution<double>(0.3, 3.0)(rng);
      dyn.poses(q);
      if (e.free) {
        EXPECT_TRUE(MatrixNear(dyn.M(1.2), M, 1e-12, 1e-14));
        EXPECT_TRUE(MatrixNear(dyn.bias(1.2, qdot, false), c, 1e-12, 1e-12));
        EXPECT_TRUE(MatrixNear(dyn.bias(1.2, Vector::Zero(n), true), g, 1e-12, 1e-12));
      }
      moved = std::max({moved, (dyn.M(1.2) - M).cwiseAbs().maxCoeff(),
                        (dyn.bias(1.2, Vector::Zero(n), true) - g).cwiseAbs().maxCoeff()});
    }
    if (!e.free) EXPECT_GT(moved, 1e-14);  // the check is not vacuous: the values do move
  }
}

// A revolute joint with more than a full turn (the UR5's +-2 pi) is searched over one period, which
// holds every value since M, c and g are 2 pi-periodic in its angle; a joint with less keeps its range.
TEST(ProvenBounds, JointsTurningMoreThanOnceAreBoundedOverOnePeriod) {
  const RobotDescription ur5 = load_robot_file(model_path("ur5_overlay.toml")).robot;
  Estimate estimate;
  estimate.payload = PayloadRange{};
  const proven::box::Problem pb = proven::box::make_problem(ur5, estimate, BoundsOptions{}, Vector::Ones(ur5.dof()));
  const long double two_pi = 6.283185307179586476925286766559L;
  int turning = 0;
  for (int j = 0; j < ur5.dof(); ++j) {
    const LinkDescription& l = ur5.links[j];
    SCOPED_TRACE(l.joint);
    EXPECT_EQ(pb.lower[j], l.lower);
    if (static_cast<long double>(l.upper) - l.lower > two_pi) {
      ++turning;
      EXPECT_GE(static_cast<long double>(pb.upper[j]) - pb.lower[j], two_pi);
      EXPECT_LT(pb.upper[j] - pb.lower[j], 2.0 * M_PI + 1e-12);
    } else {
      EXPECT_EQ(pb.upper[j], l.upper);
    }
  }
  EXPECT_EQ(turning, 5);  // all but the elbow
  // The UR5's last body is symmetric about its axis: the boxes leave it out, with the first joint.
  EXPECT_EQ(pb.mass_joints, (std::vector<int>{1, 2, 3, 4}));
}

// M = diag(rotors) + sum_i J_i^T I_i J_i: a physical chain's lambda_min(M) never drops below its
// least rotor inertia, for any payload >= 0. The floor is refused (0) where a link is not provably
// physical, and there the inequality really fails.
TEST(ChainDynamics, MassMatrixFloorIsTheLeastRotorOfAPhysicalChainAndHolds) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::mt19937_64 rng(35);
  auto least_eigenvalue = [&](const RobotDescription& r, double payload, int points) {
    DoubleDynamics d(r, Eigen::Vector3d(0.0, 0.0, 0.05));
    double least = kInf;
    for (int k = 0; k < points; ++k) {
      d.poses(random_in_limits(r, rng));
      least = std::min(least, Eigen::SelfAdjointEigenSolver<Matrix>(d.M(payload)).eigenvalues()(0));
    }
    return least;
  };
  for (const char* name : {"ur5_overlay.toml", "panda_overlay.toml", "p560.toml"}) {
    SCOPED_TRACE(name);
    const RobotDescription r = load_robot_file(model_path(name)).robot;
    double rotor = kInf;
    for (const LinkDescription& l : r.links) rotor = std::min(rotor, l.rotor_inertia);
    const double floor = proven::mass_matrix_floor(proven::chain_data(r, Eigen::Vector3d(0.0, 0.0, 0.05)));
    EXPECT_LE(floor, rotor);
    EXPECT_GT(floor, rotor * (1.0 - 1e-9));
    for (double payload : {0.0, 0.5, 3.0}) EXPECT_GE(least_eigenvalue(r, payload, 2000), floor);
  }
  RobotDescription ur5 = load_robot_file(model_path("ur5_overlay.toml")).robot;
  // An inertia about the centre of mass with positive diagonal that is not positive semidefinite
  // (|Ixy| > sqrt(Ixx Iyy)) is refused by its 2 x 2 minor.
  RobotDescription bent = ur5;
  Eigen::Matrix3d& inertia = bent.links[4].inertial.inertia;
  inertia(0, 1) = inertia(1, 0) = 1.5 * std::sqrt(inertia(0, 0) * inertia(1, 1));
  EXPECT_EQ(proven::mass_matrix_floor(proven::chain_data(bent)), 0.0);
  // A negative inertia on the last link: refused, and M's least eigenvalue does go below the
  // least rotor there.
  RobotDescription hollow = ur5;
  hollow.links.back().inertial.inertia = -0.05 * Eigen::Matrix3d::Identity();
  EXPECT_EQ(proven::mass_matrix_floor(proven::chain_data(hollow)), 0.0);
  EXPECT_LT(least_eigenvalue(hollow, 0.0, 200), 0.1);
  RobotDescription negative_rotor = ur5;
  negative_rotor.links[2].rotor_inertia = -1e-3;
  EXPECT_EQ(proven::mass_matrix_floor(proven::chain_data(negative_rotor)), 0.0);
  RobotDescription negative_mass = ur5;
  negative_mass.links[1].inertial.mass = -1.0;
  EXPECT_EQ(proven::mass_matrix_floor(proven::chain_data(negative_mass)), 0.0);
}

bool contains(const Interval& x, double v) { return x.lower() <= v && v <= x.upper(); }

// The payload point's Coriolis tensor and gravity torque from its kinematics equal the unit chain's
// Newton-Euler passes (the oracle) at random states of every gallery arm, and so do coriolis_errors
// and gravity_errors, which use them.
TEST(ChainDynamics, PayloadTensorAndGravityEqualTheNewtonEulerPasses) {
  std::mt19937_64 rng(36);
  for (const char* name : {"p560.toml", "ur5_overlay.toml", "panda_overlay.toml"}) {
    SCOPED_TRACE(name);
    const RobotDescription r = load_robot_file(model_path(name)).robot;
    Estimate estimate;
    estimate.payload = PayloadRange{1.0, 0.5, 1.5, Eigen::Vector3d(0.02, -0.01, 0.1)};
    const proven::box::Problem pb = proven::box::make_problem(r, estimate, BoundsOptions{}, Vector::Ones(r.dof()));
    ASSERT_TRUE(pb.payload_tensor);
    ASSERT_TRUE(pb.unit.has_value());
    const int n = r.dof();
    proven::box::Evaluation<double> ev(n);
    proven::ChainScratch<double> scratch(n);
    std::vector<double> oracle(n), zero(n, 0.0);
    double worst_c = 0.0, worst_g = 0.0, scale_c = 0.0, scale_g = 0.0;
    for (int t = 0; t < 50; ++t) {
      const Vector q = random_in_limits(r, rng), qdot = Vector::Random(n);
      const double p = 0.5 + std::uniform_real_distribution<double>(0.0, 1.0)(rng), dp = 1.0 - p;
      for (int i = 0; i < n; ++i) ev.q[i] = q(i);
      proven::box::masses(pb, p, ev);  // poses at q1 = 0: M and c are free of q1
      Vector tensor = Vector::Zero(n);
      proven::box::payload_coriolis_tensor(
          pb, p, ev, [&](int i, int j, int k, double v) { tensor(i) += (j == k ? 1.0 : 2.0) * v * qdot(j) * qdot(k); });
      for (int i = 0; i < n; ++i) ev.qdot[i] = qdot(i);
      proven::box::coriolis_errors(pb, p, ev);
      proven::chain_bias_torque(*pb.unit, 1.0, qdot.data(), false, ev.truth, oracle.data());
      const Vector c_oracle = dp * Eigen::Map<const Vector>(oracle.data(), n);
      worst_c = std::max(
          {worst_c, (tensor - c_oracle).norm(), (Eigen::Map<const Vector>(ev.cor.data(), n) - c_oracle).norm()});
      scale_c = std::max(scale_c, c_oracle.norm());
      proven::box::gravity_errors(pb, p, ev);  // poses at q1 where g depends on it
      std::vector<double> s(n), c(n);
      for (int i = 0; i < n; ++i) proven::sin_cos(q(i), &s[i], &c[i]);
      proven::chain_poses(*pb.unit, q.data(), s.data(), c.data(), scratch);
      proven::chain_bias_torque(*pb.unit, 1.0, zero.data(), true, scratch, oracle.data());
      const Vector g_oracle = dp * Eigen::Map<const Vector>(oracle.data(), n);
      worst_g = std::max(worst_g, (Eigen::Map<const Vector>(ev.g.data(), n) - g_oracle).norm());
      scale_g = std::max(scale_g, g_oracle.norm());
    }
    EXPECT_GT(scale_c, 1e-3);
    EXPECT_GT(scale_g, 1e-2);
    EXPECT_LE(worst_c, 1e-12 * scale_c);
    EXPECT_LE(worst_g, 1e-12 * scale_g);
  }
}

// Over random boxes of (joints, payload) the payload's Taylor-model gravity torque and Coriolis
// tensor enclose their values at random points, and keep what is exact: the torque of a first
// joint whose axis is along gravity is 0 (Newton-Euler's enclosure of it was 3.15 on a P560 box of
// an eighth of each range, where the rest of g moved by 0.1), and so is every J_i . (z_j x J_i);
// in second order and through third-order models alike.
TEST(ChainDynamics, PayloadGravityAndTensorEnclosuresHoldAndKeepTheirExactZeros) {
  using proven::Taylor2;
  std::mt19937_64 rng(41);
  for (const char* name : {"p560.toml", "ur5_overlay.toml"}) {
    SCOPED_TRACE(name);
    const RobotDescription r = load_robot_file(model_path(name)).robot;
    Estimate estimate;
    estimate.payload = PayloadRange{1.0, 0.5, 1.5, Eigen::Vector3d(0.0, 0.0, 0.05)};
    const proven::box::Problem pb = proven::box::make_problem(r, estimate, BoundsOptions{}, Vector::Ones(r.dof()));
    const int n = r.dof(), pairs = n * (n + 1) / 2;
    proven::box::Layout layout;
    layout.joints = pb.state_joints;
    layout.payload = true;
    layout.n = n;
    ASSERT_TRUE(pb.state_joints.empty() || pb.state_joints.front() != 0);  // q1 along gravity
    std::vector<double> scale;
    const proven::Box whole = proven::box::initial_boxes(pb, layout, &scale, 1.0).front();
    proven::box::Evaluation<Taylor2> ev(n);
    proven::box::Evaluation<double> point(n);
    std::vector<Taylor2> gamma(n * pairs);
    std::vector<double> gamma_point(n * pairs);
    long outside = 0;
    for (int b = 0; b < std::max(2, sanitizer_scaled(6)); ++b) {
      proven::Box box = whole;
      for (std::size_t d = 0; d < box.lo.size(); ++d) {
        const double w = (whole.hi[d] - whole.lo[d]) / 8.0;
        const double lo = std::uniform_real_distribution<double>(whole.lo[d], whole.hi[d] - w)(rng);
        box.lo[d] = lo;
        box.hi[d] = lo + w;
      }
      // Second order, then through third-order models (the default where the box allows it).
      const bool third_order = b % 2 == 1;
      const Taylor2 p = proven::box::decode_variables<Taylor2>(pb, layout, box, ev, nullptr);
      proven::box::masses(pb, p, ev, {.third_order = third_order});
      ASSERT_EQ(ev.third->posed, third_order);
      proven::box::payload_coriolis_tensor(
          pb, p, ev, [&](int i, int j, int k, const Taylor2& v) { gamma[i * pairs + proven::pair_index(j, k)] = v; });
      proven::box::gravity_errors(pb, p, ev);
      EXPECT_LE(proven::magnitude(ev.g[0]), 1e-12);
      for (int k = 0; k < n; ++k)
        for (int j = 0; j <= k; ++j) EXPECT_LE(proven::magnitude(gamma[k * pairs + proven::pair_index(j, k)]), 1e-300);
      for (int t = 0; t < 200; ++t) {
        proven::Box at = box;
        for (std::size_t d = 0; d < box.lo.size(); ++d)
          at.lo[d] = at.hi[d] = std::uniform_real_distribution<double>(box.lo[d], box.hi[d])(rng);
        const double pp = proven::box::decode<double>(pb, layout, at, point, nullptr, nullptr);
        proven::box::masses(pb, pp, point);
        proven::box::payload_coriolis_tensor(pb, pp, point, [&](int i, int j, int k, double v) {
          gamma_point[i * pairs + proven::pair_index(j, k)] = v;
        });
        proven::box::gravity_errors(pb, pp, point);
        // The points' own rounding (about 1e-17 here) as slack: an entry that vanishes by the arm's
        // geometry is enclosed to that width, and a point's value in another frame rounds off it.
        auto near = [](const Interval& x, double v) { return x.lower() - 1e-14 <= v && v <= x.upper() + 1e-14; };
        for (int i = 0; i < n; ++i) outside += !near(proven::range(ev.g[i]), point.g[i]);
        for (int k = 0; k < n * pairs; ++k) outside += !near(proven::range(gamma[k]), gamma_point[k]);
      }
    }
    EXPECT_EQ(outside, 0);
  }
}

// g_tilde and c_tilde(q, d) of the loops without a payload, on the majorant's state boxes (joints,
// a face of the direction cube): through the third-order twin (d lifted with it, the twin posed at
// q1 where g depends on it) they contain the double values at random points, and their summed
// widths are below the second-order recursion's.
TEST(ChainDynamics, BiasErrorsThroughTheThirdOrderTwinEncloseEveryValueMoreTightly) {
  using proven::Taylor2;
  using namespace proven::box;
  const RobotDescription elbow = load_robot_file(model_path("elbow.toml")).robot;
  std::vector<std::pair<std::string, Estimate>> cases;
  for (InnerLoop loop : {InnerLoop::kDS, InnerLoop::kNID, InnerLoop::kSID}) {
    Estimate e;
    e.loop = loop;
    cases.emplace_back(to_string(loop), e);
  }
  Estimate aid;
  aid.loop = InnerLoop::kAID;
  aid.model = load_robot_file(model_path("elbow_aid_estimate.toml")).robot;
  cases.emplace_back("AID", aid);
  std::mt19937_64 rng(43);
  for (const auto& [name, estimate] : cases) {
    SCOPED_TRACE(name);
    const Problem pb = make_problem(elbow, estimate, BoundsOptions{}, Vector::Ones(2));
    const int n = pb.n;
    const Layout layout = majorant_layout(pb);
    std::vector<double> scale;
    const std::vector<proven::Box> faces = initial_boxes(pb, layout, &scale, 1.0);
    Evaluation<Taylor2> ev(n);
    Evaluation<double> point(n);
    std::vector<Taylor2> direction(n);
    std::vector<double> d(n);
    std::array<double, 2> width{};  // summed widths: second order, third
    long outside = 0;
    for (int b = 0; b < sanitizer_scaled(10); ++b) {
      proven::Box box = faces[b % faces.size()];
      for (std::size_t k = 0; k < box.lo.size(); ++k) {
        const double w = (box.hi[k] - box.lo[k]) / 16.0;
        const double lo = std::uniform_real_distribution<double>(box.lo[k], box.hi[k] - w)(rng);
        box.lo[k] = lo;
        box.hi[k] = lo + w;
      }
      std::array<std::vector<Interval>, 2> g, cor;  // the box's enclosures in second order, third
      for (int third_order = 0; third_order < 2; ++third_order) {
        const Taylor2 p = decode_variables(pb, layout, box, ev, direction.data());
        masses(pb, p, ev, {.error = false, .third_order = third_order == 1});
        ASSERT_EQ(ev.third->posed, third_order == 1);
        for (int i = 0; i < n; ++i) ev.qdot[i] = direction[i];
        bias_errors(pb, p, ev);
        for (int i = 0; i < n; ++i) {
          g[third_order].push_back(proven::range(ev.g[i]));
          cor[third_order].push_back(proven::range(ev.cor[i]));
          width[third_order] += boost::numeric::width(g[third_order][i]) + boost::numeric::width(cor[third_order][i]);
        }
      }
      for (int t = 0; t < 300; ++t) {
        proven::Box at = box;
        for (std::size_t k = 0; k < box.lo.size(); ++k)
          at.lo[k] = at.hi[k] = std::uniform_real_distribution<double>(box.lo[k], box.hi[k])(rng);
        const double pp = decode(pb, layout, at, point, static_cast<double*>(nullptr), d.data());
        masses(pb, pp, point, {.error = false});
        for (int i = 0; i < n; ++i) point.qdot[i] = d[i];
        bias_errors(pb, pp, point);
        for (int order = 0; order < 2; ++order)
          for (int i = 0; i < n; ++i)
            outside += !contains(g[order][i], point.g[i]) + !contains(cor[order][i], point.cor[i]);
      }
    }
    EXPECT_EQ(outside, 0);
    EXPECT_LT(width[1], width[0]);
  }
}

// An estimate of the same arm with other inertial parameters (a model from CAD kinematics and
// identified masses): every link heavier, its centre of mass and inertia moved, other rotors.
RobotDescription reweighted(RobotDescription r) {
  for (LinkDescription& l : r.links) {
    l.inertial.mass *= 1.3;
    l.inertial.com *= 0.8;
    l.inertial.inertia *= 1.1;
    l.rotor_inertia *= 0.9;
    l.viscous *= 1.5;
  }
  return r;
}

TEST(ChainDynamics, InertiaDifferenceGivesTheEstimateErrorWhenTheKinematicsAgree) {
  std::mt19937_64 rng(23);
  for (const NamedModel& m : every_model()) {
    SCOPED_TRACE(m.name);
    const int n = m.robot.dof();
    const RobotDescription estimate = reweighted(m.robot);
    const proven::ChainData truth = proven::chain_data(m.robot), model = proven::chain_data(estimate);
    ASSERT_TRUE(proven::same_kinematics(model, truth));
    DoubleDynamics a(m.robot, Eigen::Vector3d::Zero()), b(estimate, Eigen::Vector3d::Zero()),
        d(m.robot, Eigen::Vector3d::Zero());
    d.chain = proven::inertia_difference(model, truth);
    for (int k = 0; k < 20; ++k) {
      const Vector q = random_in_limits(m.robot, rng), qdot = Vector::Random(n);
      a.poses(q);
      b.poses(q);
      d.poses(q);
      const Matrix dM = b.M(0.0) - a.M(0.0);
      EXPECT_TRUE(MatrixNear(d.M(0.0), dM, 1e-12, 1e-12 * a.M(0.0).norm()));
      EXPECT_TRUE(MatrixNear(d.bias(0.0, qdot, false), b.bias(0.0, qdot, false) - a.bias(0.0, qdot, false), 1e-12,
                             1e-12 * (1.0 + a.bias(0.0, qdot, false).norm())));
      const Vector g = a.bias(0.0, Vector::Zero(n), true);
      EXPECT_TRUE(MatrixNear(d.bias(0.0, Vector::Zero(n), true), b.bias(0.0, Vector::Zero(n), true) - g, 1e-12,
                             1e-12 * (1.0 + g.norm())));
    }
  }
  // The elbow's Table C1 estimate has another upper-arm length: two chains.
  EXPECT_FALSE(
      proven::same_kinematics(proven::chain_data(load_robot_file(model_path("elbow.toml")).robot),
                              proven::chain_data(load_robot_file(model_path("elbow_aid_estimate.toml")).robot)));
}

// An affine form's range over its box.
bool contains(const proven::Affine& x, double v) {
  const Interval r = proven::range(x);
  return r.lower() <= v && v <= r.upper();
}

TEST(ChainDynamics, IntervalsAffineFormsAndTaylorModelsEncloseEveryValueOverRandomBoxes) {
  using proven::Affine;
  using proven::Taylor2;
  std::mt19937_64 rng(11);
  const Eigen::Vector3d offset(0.0, 0.03, 0.05);
  for (const NamedModel& m : every_model()) {
    SCOPED_TRACE(m.name);
    const int n = m.robot.dof();
    DoubleDynamics dyn(m.robot, offset);
    proven::ChainScratch<Interval> is(n);
    proven::ChainScratch<Affine> as(n);
    std::vector<Interval> q(n), s(n), c(n), qdot(n), M(n * n), g(n), cor(n), zero(n, Interval(0.0));
    std::vector<Affine> aq(n), asn(n), acs(n), aqdot(n), aM(n * n), ag(n), acor(n), azero(n, Affine(0.0));
    proven::ChainScratch<Taylor2> ts(n);
    std::vector<Taylor2> tq(n), tsn(n), tcs(n), tqdot(n), tM(n * n), tg(n), tcor(n), tzero(n, Taylor2(0.0));
    std::vector<Interval> tMr(n * n), tMa(n * n), tgr(n), tcorr(n);  // their ranges, and M's affine view's
    long outside = 0, affine_outside = 0, taylor_outside = 0;
    // Taylor models in 2n + 1 symbols cost ~4 ms per box of a 6-joint arm here: a fifth of the
    // boxes under the sanitizers.
    const int taylor_boxes = sanitizer_scaled(20);
    for (int b = 0; b < 20; ++b) {
      const Vector centre = random_in_limits(m.robot, rng);
      Vector half(n), vlo(n), vhi(n);
      for (int i = 0; i < n; ++i) {
        half(i) = std::uniform_real_distribution<double>(0.0, 0.3)(rng);
        vlo(i) = std::uniform_real_distribution<double>(-2.0, 1.0)(rng);
        vhi(i) = vlo(i) + std::uniform_real_distribution<double>(0.0, 1.0)(rng);
      }
      const double plo = std::uniform_real_distribution<double>(0.0, 1.0)(rng), phi = plo + 0.5;
      {
        for (int i = 0; i < n; ++i) {
          q[i] = Interval(centre(i) - half(i), centre(i) + half(i));
          proven::sin_cos(q[i], &s[i], &c[i]);
          qdot[i] = Interval(vlo(i), vhi(i));
        }
        const Interval p(plo, phi);
        proven::chain_poses(dyn.chain, q.data(), s.data(), c.data(), is);
        proven::chain_mass_matrix(dyn.chain, p, is, M.data());
        proven::chain_bias_torque(dyn.chain, p, zero.data(), true, is, g.data());
        proven::chain_bias_torque(dyn.chain, p, qdot.data(), false, is, cor.data());
        // The same box as affine forms: q_i, q'_i and the payload are the 2n + 1 noise symbols.
        const int symbols = 2 * n + 1;
        for (int i = 0; i < n; ++i) {
          aq[i] = Affine::variable(q[i], i, symbols);
          proven::sin_cos(aq[i], &asn[i], &acs[i]);
          aqdot[i] = Affine::variable(qdot[i], n + i, symbols);
        }
        const Affine ap = Affine::variable(p, 2 * n, symbols);
        proven::chain_poses(dyn.chain, aq.data(), asn.data(), acs.data(), as);
        proven::chain_mass_matrix(dyn.chain, ap, as, aM.data());
        proven::chain_bias_torque(dyn.chain, ap, azero.data(), true, as, ag.data());
        proven::chain_bias_torque(dyn.chain, ap, aqdot.data(), false, as, acor.data());
        if (b < taylor_boxes) {
          for (int i = 0; i < n; ++i) {
            tq[i] = Taylor2::variable(q[i], i, symbols);
            proven::sin_cos(tq[i], &tsn[i], &tcs[i]);
            tqdot[i] = Taylor2::variable(qdot[i], n + i, symbols);
          }
          const Taylor2 tp = Taylor2::variable(p, 2 * n, symbols);
          proven::chain_poses(dyn.chain, tq.data(), tsn.data(), tcs.data(), ts);
          proven::chain_mass_matrix(dyn.chain, tp, ts, tM.data());
          proven::chain_bias_torque(dyn.chain, tp, tzero.data(), true, ts, tg.data());
          proven::chain_bias_torque(dyn.chain, tp, tqdot.data(), false, ts, tcor.data());
          for (int k = 0; k < n * n; ++k) {
            tMr[k] = proven::range(tM[k]);
            tMa[k] = proven::range(proven::to_affine(tM[k]));
          }
          for (int i = 0; i < n; ++i) {
            tgr[i] = proven::range(tg[i]);
            tcorr[i] = proven::range(tcor[i]);
          }
        }
      }
      for (int k = 0; k < 500; ++k) {
        Vector x(n), v(n);
        for (int i = 0; i < n; ++i) {
          x(i) = std::uniform_real_distribution<double>(q[i].lower(), q[i].upper())(rng);
          v(i) = std::uniform_real_distribution<double>(vlo(i), vhi(i))(rng);
        }
        const double p = std::uniform_real_distribution<double>(plo, phi)(rng);
        dyn.poses(x);
        const Matrix Mx = dyn.M(p);
        const Vector gx = dyn.bias(p, Vector::Zero(n), true), cx = dyn.bias(p, v, false);
        for (int i = 0; i < n; ++i) {
          outside += !contains(g[i], gx(i)) + !contains(cor[i], cx(i));
          affine_outside += !contains(ag[i], gx(i)) + !contains(acor[i], cx(i));
          if (b < taylor_boxes) taylor_outside += !contains(tgr[i], gx(i)) + !contains(tcorr[i], cx(i));
          for (int j = 0; j < n; ++j) {
            outside += !contains(M[i * n + j], Mx(i, j));
            affine_outside += !contains(aM[i * n + j], Mx(i, j));
            if (b >= taylor_boxes) continue;
            taylor_outside += !contains(tMr[i * n + j], Mx(i, j)) + !contains(tMa[i * n + j], Mx(i, j));
          }
        }
      }
    }
    EXPECT_EQ(outside, 0);
    EXPECT_EQ(affine_outside, 0);
    EXPECT_EQ(taylor_outside, 0);
  }
}

// M through third-order models (third_order_mass_matrix) over random boxes of the joints and the
// payload: its second-order models contain M at random points of every model, and their remainders
// are smaller than the second-order recursion's (summed over the boxes of each 6- or 7-joint arm:
// less than half).
TEST(ChainDynamics, ThirdOrderMassMatrixEnclosesEveryValueWithSmallerRemainders) {
  using proven::Taylor2;
  std::mt19937_64 rng(31);
  const Eigen::Vector3d offset(0.0, 0.03, 0.05);
  for (const NamedModel& m : every_model()) {
    SCOPED_TRACE(m.name);
    const int n = m.robot.dof(), symbols = n + 1;
    DoubleDynamics dyn(m.robot, offset);
    proven::ChainScratch<Taylor2> ts(n);
    proven::ThirdOrderMassScratch third(n);
    std::vector<Taylor2> tq(n), tsn(n), tcs(n), M2(n * n), M3(n * n);
    std::vector<Interval> range3(n * n);
    long outside = 0;
    double remainder2 = 0.0, remainder3 = 0.0;
    for (int b = 0; b < sanitizer_scaled(20); ++b) {
      const Vector centre = random_in_limits(m.robot, rng);
      std::vector<Interval> q(n);
      for (int i = 0; i < n; ++i) {
        const double half = std::uniform_real_distribution<double>(0.0, 0.3)(rng);
        q[i] = Interval(centre(i) - half, centre(i) + half);
        tq[i] = Taylor2::variable(q[i], i, symbols);
        proven::sin_cos(tq[i], &tsn[i], &tcs[i]);
      }
      const double plo = std::uniform_real_distribution<double>(0.0, 1.0)(rng), phi = plo + 0.5;
      const Taylor2 tp = Taylor2::variable(Interval(plo, phi), n, symbols);
      proven::chain_poses(dyn.chain, tq.data(), tsn.data(), tcs.data(), ts);
      proven::chain_mass_matrix(dyn.chain, tp, ts, M2.data());
      ASSERT_TRUE(proven::third_order_mass_matrix(dyn.chain, tq.data(), tp, third, M3.data()));
      for (int k = 0; k < n * n; ++k) {
        range3[k] = proven::range(M3[k]);
        remainder2 += M2[k].r;
        remainder3 += M3[k].r;
      }
      for (int t = 0; t < 500; ++t) {
        Vector x(n);
        for (int i = 0; i < n; ++i) x(i) = std::uniform_real_distribution<double>(q[i].lower(), q[i].upper())(rng);
        dyn.poses(x);
        const Matrix Mx = dyn.M(std::uniform_real_distribution<double>(plo, phi)(rng));
        for (int k = 0; k < n * n; ++k) outside += !contains(range3[k], Mx(k / n, k % n));
      }
    }
    EXPECT_EQ(outside, 0);
    if (n >= 6) EXPECT_LT(remainder3, 0.5 * remainder2) << remainder3 << " against " << remainder2;
  }
  // Seven joints and the payload in 12 slots: accepted; a coordinate that is not a plain variable: refused.
  const RobotDescription panda = load_robot_file(model_path("panda_overlay.toml")).robot;
  const int n = panda.dof();
  proven::ThirdOrderMassScratch third(n);
  std::vector<Taylor2> q(n), M(n * n);
  for (int i = 0; i < n; ++i) q[i] = Taylor2::variable(Interval(0.1, 0.2), i, 12);
  const proven::ChainData chain = proven::chain_data(panda);
  EXPECT_TRUE(
      proven::third_order_mass_matrix(chain, q.data(), Taylor2::variable(Interval(0.0, 1.0), 11, 12), third, M.data()));
  q[1] = q[1] * q[1];
  EXPECT_FALSE(proven::third_order_mass_matrix(chain, q.data(), Taylor2(1.0), third, M.data()));
}

// MPFR at 200 bits as the oracle for what the interval operations must enclose.
struct Mpfr {
  mpfr_t x;
  Mpfr() { mpfr_init2(x, 200); }
  ~Mpfr() { mpfr_clear(x); }
};

// A two-symbol Taylor model's value c + a0 e0 + a1 e1 + q00 e0^2 + q01 e0 e1 + q11 e1^2 + r rr, exactly
// (a form without symbols is its centre plus r rr).
void two_symbol_value(const proven::Taylor2& f, double e0, double e1, double rr, Mpfr& out) {
  const bool s = f.slots == 2;
  const double terms[][3] = {{s ? f.a[0] : 0.0, e0, 1.0}, {s ? f.a[1] : 0.0, e1, 1.0}, {s ? f.q[0] : 0.0, e0, e0},
                             {s ? f.q[1] : 0.0, e0, e1},  {s ? f.q[2] : 0.0, e1, e1},  {f.r, rr, 1.0}};
  Mpfr t;
  mpfr_set_d(out.x, f.c, MPFR_RNDN);
  for (const auto& term : terms) {
    mpfr_set_d(t.x, term[0], MPFR_RNDN);
    mpfr_mul_d(t.x, t.x, term[1], MPFR_RNDN);
    mpfr_mul_d(t.x, t.x, term[2], MPFR_RNDN);
    mpfr_add(out.x, out.x, t.x, MPFR_RNDN);
  }
}

TEST(IntervalArithmetic, RoundsOutwardWhereRoundToNearestFallsBelowTheTrueValue) {
  int below = 0;
  Mpfr exact;
  for (int k = 2; k < 400; ++k) {
    mpfr_set_ui(exact.x, k, MPFR_RNDN);
    mpfr_sqrt(exact.x, exact.x, MPFR_RNDN);
    const double nearest = std::sqrt(static_cast<double>(k));
    below += mpfr_cmp_d(exact.x, nearest) > 0;  // round-to-nearest gave a value below sqrt(k)
    Interval r;
    r = boost::numeric::sqrt(Interval(static_cast<double>(k)));
    EXPECT_GE(mpfr_cmp_d(exact.x, r.lower()), 0) << k;
    EXPECT_LE(mpfr_cmp_d(exact.x, r.upper()), 0) << k;
    // 1/k and k/3 as well: products and quotients.
    mpfr_set_ui(exact.x, 1, MPFR_RNDN);
    mpfr_div_ui(exact.x, exact.x, k, MPFR_RNDN);
    Interval inv;
    inv = Interval(1.0) / Interval(static_cast<double>(k));
    EXPECT_GE(mpfr_cmp_d(exact.x, inv.lower()), 0) << k;
    EXPECT_LE(mpfr_cmp_d(exact.x, inv.upper()), 0) << k;
  }
  EXPECT_GT(below, 50);  // so the check above is a real one: a bound by nearest would fail there
}

TEST(IntervalArithmetic, SineAndCosineEncloseMpfrOverRandomIntervals) {
  std::mt19937_64 rng(3);
  Mpfr exact;
  for (int k = 0; k < 20000; ++k) {
    const double a = std::uniform_real_distribution<double>(-7.0, 7.0)(rng);
    const double b = a + std::uniform_real_distribution<double>(0.0, k % 2 ? 1e-6 : 2.0)(rng);
    Interval s, c;
    proven::sin_cos(Interval(a, b), &s, &c);
    for (double x : {a, b, 0.5 * (a + b)}) {
      mpfr_set_d(exact.x, x, MPFR_RNDN);
      Mpfr sx, cx;
      mpfr_sin(sx.x, exact.x, MPFR_RNDN);
      mpfr_cos(cx.x, exact.x, MPFR_RNDN);
      ASSERT_GE(mpfr_cmp_d(sx.x, s.lower()), 0) << x;
      ASSERT_LE(mpfr_cmp_d(sx.x, s.upper()), 0) << x;
      ASSERT_GE(mpfr_cmp_d(cx.x, c.lower()), 0) << x;
      ASSERT_LE(mpfr_cmp_d(cx.x, c.upper()), 0) << x;
    }
  }
  // An extremum inside: sin over [1, 2] reaches 1 at pi/2.
  Interval s, c;
  proven::sin_cos(Interval(1.0, 2.0), &s, &c);
  EXPECT_EQ(s.upper(), 1.0);
  EXPECT_NEAR(c.lower(), std::cos(2.0), 1e-15);
}

// Affine forms in two noise symbols: every operation's range contains the exact result (MPFR, 200
// bits) at random points of the box, and a point 1/k, sqrt(k) (no width at all) still contains the
// exact value, which the rounded-to-nearest centre alone misses for most k.
TEST(AffineArithmetic, OperationsEncloseTheExactValuesAndRoundOutward) {
  using proven::Affine;
  std::mt19937_64 rng(17);
  auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  Mpfr ex, ey, ez, t;
  auto inside = [](const Affine& f, const Mpfr& v) {
    const Interval r = proven::range(f);
    return mpfr_cmp_d(v.x, r.lower()) >= 0 && mpfr_cmp_d(v.x, r.upper()) <= 0;
  };
  long checks = 0, failures = 0;
  for (int k = 0; k < 4000; ++k) {
    const double w = k % 3 == 0 ? 1e-9 : k % 3 == 1 ? 1e-3 : 0.3;
    Affine x = Affine::variable(Interval(uniform(-3.0, 3.0)), 0, 2), y = Affine::variable(Interval(0.0), 1, 2);
    x.a = {uniform(-w, w), uniform(-w, w)};
    y.c = uniform(1.0, 4.0) * (k % 2 ? 1.0 : -1.0);
    y.a = {uniform(-w, w), uniform(-w, w)};
    x.r = uniform(0.0, w);
    const Affine sum = x + y, prod = x * y, quot = x / y, sq = proven::square(x), root = proven::sqrt(square(y));
    Affine sn, cs;
    proven::sin_cos(x, &sn, &cs);
    for (int j = 0; j < 5; ++j) {
      const double e0 = uniform(-1.0, 1.0), e1 = uniform(-1.0, 1.0), rr = uniform(-1.0, 1.0);
      // x = c + a0 e0 + a1 e1 + r rr, exactly (200 bits hold every product and sum here).
      mpfr_set_d(ex.x, x.c, MPFR_RNDN);
      mpfr_set_d(t.x, x.a[0], MPFR_RNDN), mpfr_mul_d(t.x, t.x, e0, MPFR_RNDN), mpfr_add(ex.x, ex.x, t.x, MPFR_RNDN);
      mpfr_set_d(t.x, x.a[1], MPFR_RNDN), mpfr_mul_d(t.x, t.x, e1, MPFR_RNDN), mpfr_add(ex.x, ex.x, t.x, MPFR_RNDN);
      mpfr_set_d(t.x, x.r, MPFR_RNDN), mpfr_mul_d(t.x, t.x, rr, MPFR_RNDN), mpfr_add(ex.x, ex.x, t.x, MPFR_RNDN);
      mpfr_set_d(ey.x, y.c, MPFR_RNDN);
      mpfr_set_d(t.x, y.a[0], MPFR_RNDN), mpfr_mul_d(t.x, t.x, e0, MPFR_RNDN), mpfr_add(ey.x, ey.x, t.x, MPFR_RNDN);
      mpfr_set_d(t.x, y.a[1], MPFR_RNDN), mpfr_mul_d(t.x, t.x, e1, MPFR_RNDN), mpfr_add(ey.x, ey.x, t.x, MPFR_RNDN);
      auto check = [&](const Affine& f, auto op) {
        op();
        ++checks;
        failures += !inside(f, ez);
      };
      check(sum, [&] { mpfr_add(ez.x, ex.x, ey.x, MPFR_RNDN); });
      check(prod, [&] { mpfr_mul(ez.x, ex.x, ey.x, MPFR_RNDN); });
      check(quot, [&] { mpfr_div(ez.x, ex.x, ey.x, MPFR_RNDN); });
      check(sq, [&] { mpfr_sqr(ez.x, ex.x, MPFR_RNDN); });
      check(root, [&] { mpfr_abs(ez.x, ey.x, MPFR_RNDN); });
      check(sn, [&] { mpfr_sin(ez.x, ex.x, MPFR_RNDN); });
      check(cs, [&] { mpfr_cos(ez.x, ex.x, MPFR_RNDN); });
    }
  }
  EXPECT_EQ(failures, 0) << "of " << checks;
  int nearest_misses = 0;
  for (int k = 3; k < 400; ++k) {
    mpfr_set_ui(ex.x, 1, MPFR_RNDN);
    mpfr_div_ui(ex.x, ex.x, k, MPFR_RNDN);
    const Affine inv = Affine(1.0) / Affine(static_cast<double>(k));
    EXPECT_TRUE(inside(inv, ex)) << k;
    nearest_misses += mpfr_cmp_d(ex.x, 1.0 / k) != 0;
    mpfr_set_ui(ex.x, k, MPFR_RNDN);
    mpfr_sqrt(ex.x, ex.x, MPFR_RNDN);
    EXPECT_TRUE(inside(proven::sqrt(Affine(static_cast<double>(k))), ex)) << k;
  }
  EXPECT_GT(nearest_misses, 300);
}

// Second-order Taylor models in two symbols (linear and quadratic coefficients and a remainder):
// every operation's range contains the exact result (MPFR, 200 bits) at random points of the box,
// so does the affine form it converts to, and on a pure product of linear forms the remainder is
// rounding alone where the affine product carries the whole quadratic part.
TEST(TaylorModel, OperationsEncloseTheExactValuesAndRoundOutward) {
  using proven::Taylor2;
  std::mt19937_64 rng(19);
  auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  Mpfr ex, ey, ez;
  auto inside = [](const Interval& r, const Mpfr& v) {
    return mpfr_cmp_d(v.x, r.lower()) >= 0 && mpfr_cmp_d(v.x, r.upper()) <= 0;
  };
  auto exact = [](const Taylor2& f, double e0, double e1, double rr, Mpfr& out) {
    two_symbol_value(f, e0, e1, rr, out);
  };
  long checks = 0, failures = 0;
  for (int k = 0; k < 4000; ++k) {
    const double w = k % 3 == 0 ? 1e-9 : k % 3 == 1 ? 1e-3 : 0.3;
    Taylor2 x = Taylor2::variable(Interval(uniform(-3.0, 3.0)), 0, 2), y = Taylor2::variable(Interval(0.0), 1, 2);
    for (Taylor2* f : {&x, &y}) {
      f->a[0] = uniform(-w, w);
      f->a[1] = uniform(-w, w);
      for (int i = 0; i < 3; ++i) f->q[i] = uniform(-w, w) * w;
    }
    y.c = uniform(1.0, 4.0) * (k % 2 ? 1.0 : -1.0);
    x.r = uniform(0.0, w * w);
    const Taylor2 sum = x + y, diff = x - y, prod = x * y, quot = x / y, sq = proven::square(x),
                  root = proven::sqrt(square(y)), shifted = 0.5 + x, scaled = 3.0 * x;
    Taylor2 sn, cs;
    proven::sin_cos(x, &sn, &cs);
    for (int j = 0; j < 5; ++j) {
      const double e0 = uniform(-1.0, 1.0), e1 = uniform(-1.0, 1.0), rr = uniform(-1.0, 1.0);
      exact(x, e0, e1, rr, ex);
      exact(y, e0, e1, 0.0, ey);
      auto check = [&](const Taylor2& f, auto op) {
        op();
        checks += 2;
        failures += !inside(proven::range(f), ez) + !inside(proven::range(proven::to_affine(f)), ez);
      };
      check(sum, [&] { mpfr_add(ez.x, ex.x, ey.x, MPFR_RNDN); });
      check(diff, [&] { mpfr_sub(ez.x, ex.x, ey.x, MPFR_RNDN); });
      check(prod, [&] { mpfr_mul(ez.x, ex.x, ey.x, MPFR_RNDN); });
      check(quot, [&] { mpfr_div(ez.x, ex.x, ey.x, MPFR_RNDN); });
      check(sq, [&] { mpfr_sqr(ez.x, ex.x, MPFR_RNDN); });
      check(root, [&] { mpfr_abs(ez.x, ey.x, MPFR_RNDN); });
      check(shifted, [&] { mpfr_add_d(ez.x, ex.x, 0.5, MPFR_RNDN); });
      check(scaled, [&] { mpfr_mul_d(ez.x, ex.x, 3.0, MPFR_RNDN); });
      check(sn, [&] { mpfr_sin(ez.x, ex.x, MPFR_RNDN); });
      check(cs, [&] { mpfr_cos(ez.x, ex.x, MPFR_RNDN); });
    }
  }
  EXPECT_EQ(failures, 0) << "of " << checks;
  for (int k = 3; k < 400; ++k) {
    mpfr_set_ui(ex.x, 1, MPFR_RNDN);
    mpfr_div_ui(ex.x, ex.x, k, MPFR_RNDN);
    EXPECT_TRUE(inside(proven::range(Taylor2(1.0) / Taylor2(static_cast<double>(k))), ex)) << k;
  }
  // (1 + e0)(1 - e0) = 1 - e0^2: exact in the quadratic coefficient.
  const Taylor2 u = Taylor2::variable(Interval(0.0, 2.0), 0, 1), v = 2.0 - u;
  const Taylor2 uv = u * v;
  EXPECT_NEAR(uv.q[0], -1.0, 1e-15);
  EXPECT_LT(uv.r, 1e-14);
  EXPECT_LE(proven::range(uv).lower(), 0.0);
  EXPECT_GT(proven::range(uv).lower(), -1e-14);
  EXPECT_LT(proven::range(uv).upper(), 1.0 + 1e-14);
  EXPECT_GT(proven::to_affine(uv).r, 0.49);  // the affine view: [0, 1] around 1/2
}

// A three-symbol third-order model's value, every term exact (200 bits).
void three_symbol_value(const proven::Taylor3& f, const std::array<double, 3>& e, double rr, Mpfr& out) {
  Mpfr t;
  mpfr_set_d(out.x, f.c, MPFR_RNDN);
  auto add = [&](double coefficient, double x, double y, double z) {
    mpfr_set_d(t.x, coefficient, MPFR_RNDN);
    mpfr_mul_d(t.x, t.x, x, MPFR_RNDN);
    mpfr_mul_d(t.x, t.x, y, MPFR_RNDN);
    mpfr_mul_d(t.x, t.x, z, MPFR_RNDN);
    mpfr_add(out.x, out.x, t.x, MPFR_RNDN);
  };
  add(f.r, rr, 1.0, 1.0);
  for (int l = 0; l < f.slots; ++l) {
    add(f.a[l], e[l], 1.0, 1.0);
    for (int j = 0; j <= l; ++j) {
      add(f.q[proven::pair_index(j, l)], e[j], e[l], 1.0);
      for (int i = 0; i <= j; ++i) add(f.t[proven::triple_index(i, j, l)], e[i], e[j], e[l]);
    }
  }
}

// Third-order Taylor models in three symbols (so every kind of cubic monomial occurs): each
// operation, sin and cos of a coordinate, and the second-order model to_taylor2 makes of a result
// contain the exact value (MPFR, 200 bits) at random points; a product of three linear forms is
// exact but for rounding, and e^3 comes back as 3e/4 within 1/4.
TEST(TaylorModel3, OperationsEncloseTheExactValuesAndKeepTheCubicTerms) {
  using proven::Taylor2;
  using proven::Taylor3;
  std::mt19937_64 rng(29);
  auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  Mpfr ex, ey, ez;
  auto inside = [](const Interval& r, const Mpfr& v) {
    return mpfr_cmp_d(v.x, r.lower()) >= 0 && mpfr_cmp_d(v.x, r.upper()) <= 0;
  };
  const int map[3] = {0, 2, 3};  // to_taylor2 into 4 slots, one of them unused
  long checks = 0, failures = 0;
  for (int k = 0; k < 3000; ++k) {
    const double w = k % 3 == 0 ? 1e-9 : k % 3 == 1 ? 1e-3 : 0.3;
    Taylor3 x = Taylor3::zero(3), y = Taylor3::zero(3);
    for (Taylor3* f : {&x, &y}) {
      for (int i = 0; i < 3; ++i) f->a[i] = uniform(-w, w);
      for (int i = 0; i < 6; ++i) f->q[i] = uniform(-w, w) * w;
      for (int i = 0; i < 10; ++i) f->t[i] = uniform(-w, w) * w * w;
    }
    x.c = uniform(-3.0, 3.0);
    y.c = uniform(1.0, 4.0) * (k % 2 ? 1.0 : -1.0);
    x.r = uniform(0.0, w * w * w);
    const Taylor3 sum = x + y, diff = x - y, prod = x * y, shifted = 0.5 + x, scaled = 3.0 * x, quotient = x / y;
    const Taylor3 constant_times = Taylor3(Interval(1.5, 1.5 + w)) * y;
    Taylor3 sn, cs;
    const double centre = uniform(-4.0, 4.0), half = uniform(0.0, 3.0 * w);
    proven::sin_cos_linear(centre, half, 1, 3, &sn, &cs);
    for (int j = 0; j < 5; ++j) {
      const std::array<double, 3> e{uniform(-1.0, 1.0), uniform(-1.0, 1.0), uniform(-1.0, 1.0)};
      const double rr = uniform(-1.0, 1.0), kk = uniform(1.5, 1.5 + w);
      three_symbol_value(x, e, rr, ex);
      three_symbol_value(y, e, 0.0, ey);
      auto check = [&](const Taylor3& f, auto op) {
        op();
        const Taylor2 g = proven::to_taylor2(f, map, 4);
        Mpfr v;  // f's polynomial at e, widened by r
        three_symbol_value(f, e, 0.0, v);
        checks += 2;
        failures += !inside(Interval(proven::sub_down(mpfr_get_d(v.x, MPFR_RNDD), f.r),
                                     proven::add_up(mpfr_get_d(v.x, MPFR_RNDU), f.r)),
                            ez) +
                    !inside(proven::range(g), ez);
      };
      check(sum, [&] { mpfr_add(ez.x, ex.x, ey.x, MPFR_RNDN); });
      check(diff, [&] { mpfr_sub(ez.x, ex.x, ey.x, MPFR_RNDN); });
      check(prod, [&] { mpfr_mul(ez.x, ex.x, ey.x, MPFR_RNDN); });
      check(quotient, [&] { mpfr_div(ez.x, ex.x, ey.x, MPFR_RNDN); });
      check(shifted, [&] { mpfr_add_d(ez.x, ex.x, 0.5, MPFR_RNDN); });
      check(scaled, [&] { mpfr_mul_d(ez.x, ex.x, 3.0, MPFR_RNDN); });
      check(constant_times, [&] { mpfr_mul_d(ez.x, ey.x, kk, MPFR_RNDN); });
      mpfr_set_d(ez.x, half, MPFR_RNDN);
      mpfr_mul_d(ez.x, ez.x, e[1], MPFR_RNDN);
      mpfr_add_d(ez.x, ez.x, centre, MPFR_RNDN);
      Mpfr angle;
      mpfr_set(angle.x, ez.x, MPFR_RNDN);
      check(sn, [&] { mpfr_sin(ez.x, angle.x, MPFR_RNDN); });
      check(cs, [&] { mpfr_cos(ez.x, angle.x, MPFR_RNDN); });
    }
  }
  EXPECT_EQ(failures, 0) << "of " << checks;
  // (1 + e0)(1 + e1)(1 + e2): its e0 e1 e2 coefficient exact, the remainder rounding alone.
  Taylor3 f = 1.0 + Taylor3::linear(0.0, 1.0, 0, 3);
  f = f * (1.0 + Taylor3::linear(0.0, 1.0, 1, 3));
  f = f * (1.0 + Taylor3::linear(0.0, 1.0, 2, 3));
  EXPECT_EQ(f.t[proven::triple_index(0, 1, 2)], 1.0);
  EXPECT_LT(f.r, 1e-13);  // the products' rounding bound
  const Taylor3 e = Taylor3::linear(0.0, 1.0, 0, 1), cube = e * e * e;
  EXPECT_EQ(cube.t[0], 1.0);
  const Taylor2 back = proven::to_taylor2(cube, map, 1);
  EXPECT_EQ(back.a[0], 0.75);
  EXPECT_LT(back.r, 0.25 + 1e-14);
  EXPECT_LT(proven::range(back).upper(), 1.0 + 1e-14);
  // 1 / (2 + e / 10): its cubic coefficient -1/16000 kept, the remainder the quartic tail's
  // (1/10)^4 / (2^4 1.9) = 3.3e-6 (a second-order inverse leaves 6.6e-5 there).
  const Taylor3 inverse = 1.0 / (2.0 + Taylor3::linear(0.0, 0.1, 0, 1));
  EXPECT_NEAR(inverse.t[0], -1.0 / 16000.0, 1e-18);
  EXPECT_LT(inverse.r, 3.4e-6);
  EXPECT_GT(inverse.r, 3.2e-6);
}

// 1/y and sqrt(y) where y varies by up to 90 % of its centre over the box (the pivots of a wide
// joint box): the Taylor model's polynomial at a point is within its remainder of the exact value
// (MPFR, 200 bits), the contract the solves rest on. A remainder of |d|^3 / |c|^4 (min |y| taken as
// |c|) fails it.
// lift_model appends a model's symbols to coordinates lifted before (so the map is not increasing):
// lowered back, a second-order model is itself, coefficient for coefficient, and a product of lifted
// models lowers to an enclosure of the second-order product's values.
TEST(TaylorModel3, LiftedModelsLowerBackToThemselvesWhateverTheMapOrder) {
  using proven::Taylor2;
  using proven::Taylor3;
  const int slots = 5;
  // Coordinates lifted on slots 3 and 1 (map {1, 3}), then a model on slots 0, 2 and 3.
  std::vector<Taylor2> q = {Taylor2::variable(Interval(0.2, 0.4), 3, slots),
                            Taylor2::variable(Interval(-1, 1), 1, slots)};
  proven::ThirdOrderCoordinates x(2);
  ASSERT_TRUE(proven::lift_coordinates(q.data(), 2, Taylor2(1.0), 6, x));
  ASSERT_EQ(x.map, (std::vector<int>{1, 3}));
  Taylor2 m = Taylor2::variable(Interval(-0.5, 0.5), 0, slots);
  m = m * m + 0.3 * Taylor2::variable(Interval(1.0, 2.0), 2, slots) - m * q[0];
  m.r = 1e-9;
  Taylor3 lifted;
  ASSERT_TRUE(proven::lift_model(m, 6, x, &lifted));
  EXPECT_EQ(x.map, (std::vector<int>{1, 3, 0, 2}));
  const Taylor2 back = proven::lowered(lifted, x);
  ASSERT_EQ(back.slots, m.slots);
  EXPECT_EQ(back.c, m.c);
  EXPECT_GE(back.r, m.r);  // rounded up, by at most a few ulps
  EXPECT_LE(back.r, m.r * (1.0 + 1e-15) + 1e-300);
  for (int k = 0; k < slots; ++k) EXPECT_EQ(back.a[k], m.a[k]) << k;
  for (int k = 0; k < m.pairs(); ++k) EXPECT_EQ(back.q[k], m.q[k]) << k;
  // Past the symbols allowed: refused, the coordinates kept.
  proven::ThirdOrderCoordinates y(2);
  ASSERT_TRUE(proven::lift_coordinates(q.data(), 2, Taylor2(1.0), 6, y));
  EXPECT_FALSE(proven::lift_model(m, 3, y, &lifted));
  EXPECT_EQ(y.map, (std::vector<int>{1, 3}));
  // A product in third order, lowered, holds the product's values.
  Taylor3 q0;
  ASSERT_TRUE(proven::lift_model(q[0], 6, x, &q0));
  const Taylor2 product = proven::lowered(lifted * q0 * q0, x);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> e(-1.0, 1.0);
  for (int t = 0; t < 1000; ++t) {
    std::array<double, slots> at;
    for (double& v : at) v = e(rng);
    auto value = [&](const Taylor2& f) {
      double v = f.c;
      for (int k = 0; k < slots; ++k) v += f.a[k] * at[k];
      for (int j = 0; j < slots; ++j)
        for (int k = 0; k <= j; ++k) v += f.q[proven::pair_index(k, j)] * at[k] * at[j];
      return v;
    };
    const double exact = (value(m) + 1e-9 * e(rng)) * value(q[0]) * value(q[0]);
    EXPECT_TRUE(contains(proven::range(product), exact)) << exact;
  }
}

TEST(TaylorModel, InverseAndRootHoldTheirRemaindersOverWideRanges) {
  using proven::Taylor2;
  std::mt19937_64 rng(23);
  auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  Mpfr ey, ez;
  auto polynomial = [](const Taylor2& f, double e0, double e1, Mpfr& out) { two_symbol_value(f, e0, e1, 0.0, out); };
  Mpfr p;
  long checks = 0, failures = 0, finite = 0;
  double tightest = 1.0;  // the smallest 1 - error / remainder seen: how close the bound comes
  for (int k = 0; k < 3000; ++k) {
    Taylor2 y = Taylor2::variable(Interval(0.0), 0, 2);
    const double c = uniform(0.5, 3.0) * (k % 2 ? 1.0 : -1.0), spread = uniform(0.05, 0.9) * std::abs(c);
    y.c = c;
    y.a[0] = uniform(-0.6, 0.6) * spread;
    y.a[1] = uniform(-0.6, 0.6) * spread;
    for (int i = 0; i < 3; ++i) y.q[i] = uniform(-0.2, 0.2) * spread;
    const Taylor2 arg = c > 0.0 ? y : -y, inv = 1.0 / y, root = proven::sqrt(arg);
    for (const Taylor2* f : {&inv, &root}) {
      if (!std::isfinite(f->r)) continue;
      ++finite;
      for (int j = 0; j < 20; ++j) {
        const double e0 = uniform(-1.0, 1.0), e1 = uniform(-1.0, 1.0);
        polynomial(f == &inv ? y : arg, e0, e1, ey);
        if (f == &inv) {
          mpfr_ui_div(ez.x, 1, ey.x, MPFR_RNDN);
        } else {
          if (mpfr_sgn(ey.x) <= 0) continue;  // sqrt's domain: y > 0 there
          mpfr_sqrt(ez.x, ey.x, MPFR_RNDN);
        }
        polynomial(*f, e0, e1, p);
        mpfr_sub(ez.x, ez.x, p.x, MPFR_RNDN);
        mpfr_abs(ez.x, ez.x, MPFR_RNDN);
        ++checks;
        failures += mpfr_cmp_d(ez.x, f->r) > 0;
        if (f->r > 0.0) tightest = std::min(tightest, 1.0 - mpfr_get_d(ez.x, MPFR_RNDN) / f->r);
      }
    }
  }
  EXPECT_EQ(failures, 0) << "of " << checks;
  EXPECT_GT(finite, 5000);   // nearly every wide y still gives a finite model
  EXPECT_LT(tightest, 0.1);  // some come within 10 % of their remainders (0.038 measured)
}

// A matrix of affine forms: its norm and lambda_min bounds at the cube's vertices hold over random
// points of the box, are reached there within the verification's slack, and a NaN entry (an
// unknown) gives no bound at all rather than one a max or min silently dropped.
TEST(AffineMatrix, VertexBoundsHoldOverTheBoxAndTreatNanAsUnknown) {
  using proven::Affine;
  std::mt19937_64 rng(29);
  const int n = 3;
  for (int trial = 0; trial < 50; ++trial) {
    const Matrix A0 = Matrix::Random(n, n), A1 = 0.1 * Matrix::Random(n, n), A2 = 0.1 * Matrix::Random(n, n);
    Matrix S0 = Matrix::Random(n, n);
    S0 = S0 * S0.transpose() + Matrix::Identity(n, n);
    std::vector<Affine> X(n * n), S(n * n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        Affine& x = X[i * n + j];
        x.slots = 2;
        x.c = A0(i, j);
        x.a[0] = A1(i, j);
        x.a[1] = A2(i, j);
        x.r = 1e-3;
        Affine& m = S[i * n + j];
        m.slots = 2;
        m.c = S0(i, j);
        m.a[0] = 0.05 * (A1(i, j) + A1(j, i));
        m.a[1] = 0.05 * (A2(i, j) + A2(j, i));
      }
    const double norm = proven::affine_spectral_norm_upper(X, n, n), lambda = proven::affine_min_eigenvalue_lower(S, n);
    double norm_seen = 0.0, lambda_seen = 1e300;
    for (int k = 0; k < 200; ++k) {
      const double e0 = k < 4 ? (k & 1 ? 1.0 : -1.0) : std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
      const double e1 = k < 4 ? (k & 2 ? 1.0 : -1.0) : std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
      const Matrix Xe = A0 + e0 * A1 + e1 * A2;
      Matrix Se = S0;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) Se(i, j) += S[i * n + j].a[0] * e0 + S[i * n + j].a[1] * e1;
      norm_seen = std::max(norm_seen, Eigen::JacobiSVD<Matrix>(Xe).singularValues()(0));
      lambda_seen = std::min(lambda_seen, Eigen::SelfAdjointEigenSolver<Matrix>(Se).eigenvalues()(0));
    }
    EXPECT_GE(norm, norm_seen);
    EXPECT_LE(norm, norm_seen + 0.01);  // the remainder 1e-3 per entry, rounding
    EXPECT_LE(lambda, lambda_seen);
    EXPECT_GE(lambda, lambda_seen - 1e-6);
  }
  std::vector<Affine> bad(4, Affine(1.0));
  bad[1].r = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(proven::affine_spectral_norm_upper(bad, 2, 2), std::numeric_limits<double>::infinity());
  EXPECT_EQ(proven::affine_min_eigenvalue_lower(bad, 2), -std::numeric_limits<double>::infinity());
}

// Second-order Taylor models' norm at the cube's vertices with the mixed terms exact: it holds at
// random points of the box (each entry anywhere within its remainder), and on
// x = 1 + (e0 + e1 - e0 e1) / 2, whose largest value over the box is 1.5, it gives 1.5 where the
// affine forms (the mixed term into the remainder) give 2.5.
TEST(AffineMatrix, TaylorVertexNormHoldsAndKeepsMixedTermsExact) {
  using proven::Taylor2;
  std::mt19937_64 rng(31);
  auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  const int rows = 3, cols = 2, symbols = 3;
  long checks = 0, failures = 0;
  double closest = 1.0;  // the smallest 1 - seen / bound
  for (int trial = 0; trial < 60; ++trial) {
    std::vector<Taylor2> X(rows * cols);
    for (Taylor2& x : X) {
      x = Taylor2::variable(Interval(0.0), 0, symbols);
      x.a[0] = 0.0;
      x.c = uniform(-1.0, 1.0);
      for (int k = 0; k < symbols; ++k) x.a[k] = uniform(-0.3, 0.3);
      for (int k = 0; k < x.pairs(); ++k) x.q[k] = uniform(-0.3, 0.3);
      x.r = trial % 2 ? 1e-3 : 0.0;
    }
    const double bound = proven::taylor_spectral_norm_upper(X.data(), rows, cols);
    for (int k = 0; k < 400; ++k) {
      double e[symbols];
      for (int j = 0; j < symbols; ++j) e[j] = k < 8 ? ((k >> j) & 1 ? 1.0 : -1.0) : uniform(-1.0, 1.0);
      Matrix V(rows, cols);
      for (int i = 0; i < rows * cols; ++i) {
        const Taylor2& x = X[i];
        double v = x.c + x.r * uniform(-1.0, 1.0);
        for (int a = 0; a < symbols; ++a) {
          v += x.a[a] * e[a];
          for (int b = 0; b <= a; ++b) v += x.q[proven::pair_index(b, a)] * e[a] * e[b];
        }
        V(i / cols, i % cols) = v;
      }
      const double seen = Eigen::JacobiSVD<Matrix>(V).singularValues()(0);
      ++checks;
      failures += seen > bound;
      closest = std::min(closest, 1.0 - seen / bound);
    }
  }
  EXPECT_EQ(failures, 0) << "of " << checks;
  EXPECT_LT(closest, 0.15);  // some points come within 15 % (8.8 % measured: the squares are the slack)

  Taylor2 x = Taylor2::variable(Interval(0.0), 0, 2);
  x.c = 1.0;
  x.a[0] = x.a[1] = 0.5;
  x.q[proven::pair_index(0, 1)] = -0.5;
  std::vector<Taylor2> one{x};
  EXPECT_NEAR(proven::taylor_spectral_norm_upper(one.data(), 1, 1), 1.5, 1e-12);
  EXPECT_NEAR(proven::affine_spectral_norm_upper({proven::to_affine(x)}, 1, 1), 2.5, 1e-12);
  // The vertices one by one (what the majorant's joint boxes read): the same 1.5 at the worst, and
  // a convex function of two entries of the random matrices above is bounded by its vertex maximum.
  double worst = 0.0;
  proven::for_each_taylor_vertex(one.data(), 1, 1, [&](const proven::IntervalMatrix& V) {
    worst = std::max(worst, proven::magnitude(V(0, 0)));
    return true;
  });
  EXPECT_NEAR(worst, 1.5, 1e-12);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Taylor2> X(rows * cols);
    for (Taylor2& y : X) {
      y = Taylor2::variable(Interval(0.0), 0, symbols);
      y.c = uniform(-1.0, 1.0);
      for (int k = 0; k < symbols; ++k) y.a[k] = uniform(-0.3, 0.3);
      for (int k = 0; k < y.pairs(); ++k) y.q[k] = uniform(-0.3, 0.3);
      y.r = 1e-3;
    }
    double most = 0.0;  // max over the vertices of sup |X_00 - 2 X_21| over each vertex's intervals
    int vertices = 0;
    proven::for_each_taylor_vertex(X.data(), rows, cols, [&](const proven::IntervalMatrix& V) {
      ++vertices;
      most = std::max(most, proven::magnitude(V(0, 0) - 2.0 * V(2, 1)));
      return true;
    });
    EXPECT_EQ(vertices, 1 << symbols);
    for (int k = 0; k < 400; ++k) {
      double e[symbols];
      for (int j = 0; j < symbols; ++j) e[j] = uniform(-1.0, 1.0);
      auto value = [&](const Taylor2& y) {
        double v = y.c + y.r * uniform(-1.0, 1.0);
        for (int a = 0; a < symbols; ++a)
          for (int b = 0; b <= a; ++b) v += y.q[proven::pair_index(b, a)] * e[a] * e[b];
        for (int a = 0; a < symbols; ++a) v += y.a[a] * e[a];
        return v;
      };
      EXPECT_LE(std::abs(value(X[0]) - 2.0 * value(X[5])), most);
    }
  }
}

// lambda_min with the remainders as a diagonal shift: it holds for every matrix within the
// remainders at random points of the box, and where a manipulator's remainder sits in a base
// joint's large diagonal entry (weight 3, remainder 1.3) it keeps the wrist's small eigenvalue 0.2
// that Weyl's bound (0.2 - 1.3 < 0) loses.
TEST(AffineMatrix, RemaindersAsADiagonalShiftHoldAndKeepTheSmallEigenvalue) {
  using proven::Affine;
  std::mt19937_64 rng(43);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const int n = 4;
  for (int trial = 0; trial < 40; ++trial) {
    Matrix S0 = Matrix::Random(n, n);
    S0 = S0 * S0.transpose() + 0.2 * Matrix::Identity(n, n);
    S0(0, 0) += 3.0;
    const Matrix A1 = 0.05 * Matrix::Random(n, n);
    Matrix R = 0.01 * Matrix::Random(n, n).cwiseAbs();
    R = 0.5 * (R + R.transpose()).eval();
    R(0, 0) = 0.5;
    std::vector<Affine> S(n * n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        Affine& m = S[i * n + j];
        m.slots = 1;
        m.c = S0(i, j);
        m.a[0] = 0.5 * (A1(i, j) + A1(j, i));
        m.r = R(i, j);
      }
    const double lambda = proven::affine_min_eigenvalue_lower(S, n);
    for (int k = 0; k < 300; ++k) {
      const double e = k < 2 ? (k ? 1.0 : -1.0) : unit(rng);
      Matrix E(n, n);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j <= i; ++j) E(i, j) = E(j, i) = (k % 3 ? unit(rng) : (unit(rng) < 0.0 ? -1.0 : 1.0)) * R(i, j);
      const Matrix Se = S0 + e * 0.5 * (A1 + A1.transpose()) + E;
      ASSERT_LE(lambda, Eigen::SelfAdjointEigenSolver<Matrix>(Se).eigenvalues()(0)) << trial << " " << k;
    }
  }
  std::vector<Affine> arm(4, Affine(0.0));
  arm[0] = Affine(3.0);
  arm[0].r = 1.3;
  arm[3] = Affine(0.2);
  const double lambda = proven::affine_min_eigenvalue_lower(arm, 2);
  EXPECT_LE(lambda, 0.2);
  EXPECT_GT(lambda, 0.2 * (1.0 - 1e-9));
}

TEST(IntervalMatrix, NormAndEigenvalueBoundsHoldAndAreTightOnPointMatrices) {
  std::mt19937_64 rng(5);
  for (int k = 0; k < 200; ++k) {
    const int n = 2 + k % 5;
    const Matrix A = Matrix::Random(n, n);
    const Matrix S = A * A.transpose() + 0.1 * Matrix::Identity(n, n);
    proven::IntervalMatrix IA(n, n), IS(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        IA(i, j) = Interval(A(i, j));
        IS(i, j) = Interval(S(i, j));
      }
    // The oracle in long double (64-bit mantissa): a double SVD's own rounding can exceed a bound
    // verified to 1e-15.
    using LongMatrix = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
    const long double sigma_long = Eigen::JacobiSVD<LongMatrix>(A.cast<long double>()).singularValues()(0);
    const double sigma = static_cast<double>(sigma_long);
    const double lambda = Eigen::SelfAdjointEigenSolver<Matrix>(S).eigenvalues()(0);
    const double norm_upper = proven::spectral_norm_upper(IA);
    const double eig_lower = proven::min_eigenvalue_lower(IS);
    EXPECT_GE(static_cast<long double>(norm_upper), sigma_long * (1.0L - 1e-18L));
    EXPECT_LE(norm_upper, sigma * (1.0 + 1e-9));
    EXPECT_LE(eig_lower, lambda);
    EXPECT_GE(eig_lower, lambda * (1.0 - 1e-9));
    // ||S^-1 A|| against the direct solve.
    const double solve = Eigen::JacobiSVD<Matrix>(Matrix(S.llt().solve(A))).singularValues()(0);
    const double solve_upper = proven::solve_norm_upper(IS, IA);
    EXPECT_GE(solve_upper, solve);
    EXPECT_LE(solve_upper, solve * (1.0 + 1e-6));
  }
}

// The residual bound ||P X_c|| + ||E - M X_c|| / lambda, for M = 0.1 I + B B^T with B in a box (a
// manipulator's M: rotors plus a positive semidefinite part, lambda = 0.1 known from the
// structure), holds for every such M and E in theirs, also on wide boxes where the preconditioned
// bound gives up, and is near ||P M^-1 E|| on narrow ones. A lambda above lambda_min(M) makes it
// fail (a sabotage check).
TEST(IntervalMatrix, ResidualSolveBoundHoldsOverWideIntervals) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int wide_failures = 0;
  for (int k = 0; k < 100; ++k) {
    const int n = 2 + k % 5, m = 1 + k % 3;
    const Matrix B0 = Matrix::Random(n, n), E = Matrix::Random(n, m);
    const double width = k % 2 ? 0.3 : 1e-7, floor = 0.1;
    std::vector<Interval> B(n * n);
    for (int i = 0; i < n * n; ++i) B[i] = Interval(B0.data()[i] - width, B0.data()[i] + width);
    proven::IntervalMatrix IS(n, n), IE(n, m);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        Interval v(i == j ? floor : 0.0);
        for (int t = 0; t < n; ++t) v += B[i + t * n] * B[j + t * n];  // column-major B0
        IS(i, j) = v;
      }
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < m; ++j) IE(i, j) = Interval(E(i, j) - width, E(i, j) + width);
    const std::vector<int> rows = {0, n - 1};
    const double bound = proven::residual_solve_norm_upper(IS, IE, &rows, floor);
    if (k % 2 && !std::isfinite(proven::solve_norm_upper(IS, IE))) ++wide_failures;
    double worst = 0.0;
    for (int t = 0; t < 200; ++t) {
      Matrix Bp = B0, Ep = E;
      for (int i = 0; i < n * n; ++i) Bp.data()[i] += width * (2.0 * unit(rng) - 1.0);
      for (int i = 0; i < n * m; ++i) Ep.data()[i] += width * (2.0 * unit(rng) - 1.0);
      const Matrix Sp = floor * Matrix::Identity(n, n) + Bp * Bp.transpose();
      const Matrix X = Sp.llt().solve(Ep);
      Matrix P(rows.size(), m);
      for (std::size_t a = 0; a < rows.size(); ++a) P.row(a) = X.row(rows[a]);
      worst = std::max(worst, Eigen::JacobiSVD<Matrix>(P).singularValues()(0));
    }
    EXPECT_GE(bound, worst) << "n " << n << " width " << width;
    if (width < 1e-3) {
      EXPECT_LE(bound, worst * (1.0 + 1e-3) + 1e-9) << "n " << n;
    }
  }
  EXPECT_GT(wide_failures, 10);  // the wide cases are ones the preconditioned bound cannot do
  // Sabotage: lambda far above lambda_min(M) gives a value below the true norm.
  Matrix S = Matrix::Identity(2, 2);
  S(1, 1) = 0.01;
  proven::IntervalMatrix IS(2, 2), IE(2, 1);
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) IS(i, j) = Interval(S(i, j));
    IE(i, 0) = Interval(-0.1, 1.0);
  }
  const double true_norm = 1.0 / 0.01;  // e = (0, 1): x = (0, 100)
  EXPECT_GE(proven::residual_solve_norm_upper(IS, IE, nullptr, 0.01), true_norm);
  EXPECT_LT(proven::residual_solve_norm_upper(IS, IE, nullptr, 1.0), true_norm);
}

// The planar elbow in closed form (models/elbow.toml's header): M(q2) from its DH parameters.
Eigen::Matrix2d elbow_mass(const RobotDescription& r, double q2) {
  const LinkDescription &l1 = r.links[0], &l2 = r.links[1];
  const double a1 = l1.after_joint.translation().x(), a2 = l2.after_joint.translation().x();
  const double lc1 = a1 + l1.inertial.com.x(), lc2 = a2 + l2.inertial.com.x();
  const double I1 = l1.inertial.inertia(2, 2), I2 = l2.inertial.inertia(2, 2);
  const double m1 = l1.inertial.mass, m2 = l2.inertial.mass;
  const double c = std::cos(q2);
  Eigen::Matrix2d M;
  M(0, 0) = I1 + m1 * lc1 * lc1 + I2 + m2 * (a1 * a1 + lc2 * lc2 + 2.0 * a1 * lc2 * c) + l1.rotor_inertia;
  M(0, 1) = M(1, 0) = I2 + m2 * (lc2 * lc2 + a1 * lc2 * c);
  M(1, 1) = I2 + m2 * lc2 * lc2 + l2.rotor_inertia;
  return M;
}

struct Case {
  RobotDescription truth;
  Estimate estimate;
  BoundsOptions options;
  BoundsSummary searched;
};

// The elbow's case for a loop, its search run once per test binary (the tests only read it).
const Case& elbow_case(InnerLoop loop) {
  static std::map<InnerLoop, Case> cases;
  auto [it, fresh] = cases.try_emplace(loop);
  Case& c = it->second;
  if (!fresh) return c;
  c.truth = load_robot_file(model_path("elbow.toml")).robot;
  c.estimate.loop = loop;
  if (loop == InnerLoop::kAID) c.estimate.model = load_robot_file(model_path("elbow_aid_estimate.toml")).robot;
  c.options.v_max = 10.0;
  c.searched = compute_bounds(c.truth, c.estimate, c.options);
  return c;
}

TEST(ProvenBounds, ElbowMassBoundsMatchTheClosedFormOnAMillionPoints) {
  const Case& c = elbow_case(InnerLoop::kAID);
  ProvenBoundsOptions o;
  o.gap_tolerance = kTightGap;
  o.majorant = false;
  const ProvenBoundsSummary s = prove_bounds(c.truth, c.estimate, c.options, c.searched, o);
  double alpha_M = 0.0, M_u = 0.0;
  const int points = DYRA_UNDER_ASAN ? 100000 : 1000000;  // -O0 test code under ASan: a tenth
  for (int k = 0; k <= points; ++k) {
    const double q2 = -M_PI + 2.0 * M_PI * k / points;
    const Eigen::Matrix2d M = elbow_mass(c.truth, q2), Mhat = elbow_mass(*c.estimate.model, q2);
    alpha_M = std::max(alpha_M, Eigen::JacobiSVD<Eigen::Matrix2d>(M.inverse() * (Mhat - M)).singularValues()(0));
    M_u = std::max(M_u, 1.0 / Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(M).eigenvalues()(0));
  }
  EXPECT_GE(s.alpha_M.proven, alpha_M);
  EXPECT_GE(s.M_u.proven, M_u);
  EXPECT_LE((s.alpha_M.proven - alpha_M) / alpha_M, 10.0 * kTightGap);
  EXPECT_LE((s.M_u.proven - M_u) / M_u, 10.0 * kTightGap);
}

using testing::pendulum;

TEST(ProvenBounds, PendulumAlphaPsiMatchesItsClosedForm) {
  // M = m l^2 + J; n_tilde = (m_hat - m) g0 l cos q + (b_hat - b) q', so ||M^-1 n_tilde|| peaks at
  // cos q = +-1 with q' of the matching sign: alpha0 = |dm| g0 l / M, alpha1 = |db| / M, exactly.
  Case c;
  c.truth = pendulum(2.0, 0.5, 0.1, 1.0);
  c.estimate.loop = InnerLoop::kAID;
  c.estimate.model = pendulum(2.4, 0.5, 0.12, 1.5);
  c.options.v_max = 4.0;
  c.searched = compute_bounds(c.truth, c.estimate, c.options);
  ProvenBoundsOptions o;
  o.gap_tolerance = DYRA_UNDER_ASAN ? 1e-2 : 1e-3;
  const ProvenBoundsSummary s = prove_bounds(c.truth, c.estimate, c.options, c.searched, o);
  const double M = 2.0 * 0.25 + 0.1, Mhat = 2.4 * 0.25 + 0.12;
  const double alpha0 = 0.4 * 9.81 * 0.5 / M, alpha1 = 0.5 / M;
  const double alpha_psi = std::hypot(alpha0, alpha1);
  EXPECT_GE(s.tightest_minv.alpha_Psi.proven, alpha_psi * (1.0 - 1e-12));
  EXPECT_TRUE(RelativeNear(s.tightest_minv.alpha_Psi.proven, alpha_psi, 2.0 * o.gap_tolerance));
  EXPECT_TRUE(s.tightest_minv.alpha_Psi.within_tolerance);
  EXPECT_TRUE(RelativeNear(s.alpha_M.proven, (Mhat - M) / M, 1e-12));
  EXPECT_TRUE(RelativeNear(s.M_u.proven, 1.0 / M, 1e-13));
}

TEST(ProvenBounds, ProvenIsAtLeastSearchedOnEveryTableC1LoopWithinTheGap) {
  for (InnerLoop loop :
       {InnerLoop::kPFL, InnerLoop::kAID, InnerLoop::kSID, InnerLoop::kDS, InnerLoop::kGC, InnerLoop::kNID}) {
    SCOPED_TRACE(to_string(loop));
    const Case& c = elbow_case(loop);
    // The mass bounds close within their gap.
    ProvenBoundsOptions o;
    o.gap_tolerance = kMassGap;
    o.majorant = false;
    const ProvenBoundsSummary s = prove_bounds(c.truth, c.estimate, c.options, c.searched, o);
    EXPECT_GE(s.alpha_M.proven, c.searched.alpha_M.value);
    EXPECT_GE(s.M_u.proven, c.searched.M_u.value);
    EXPECT_TRUE(s.alpha_M.within_tolerance) << s.alpha_M.gap;
    EXPECT_TRUE(s.M_u.within_tolerance) << s.M_u.gap;
    EXPECT_FALSE(s.alpha_M.search_missed);
    EXPECT_FALSE(s.M_u.search_missed);
    // alpha_Psi stops on its box budget (its gap is in the README): still above the searched value.
    o.majorant = true;
    o.max_boxes = kBoxBudget;
    const ProvenBoundsSummary m = prove_bounds(c.truth, c.estimate, c.options, c.searched, o);
    EXPECT_GE(m.alpha_Psi, c.searched.tightest_minv.alpha_Psi * (1.0 - 1e-12));
  }
}

// The gallery's UR5 (armature 0.1 on every joint, payload 0-0.5 kg): M_u is proven by the rotor
// floor in one box (0.13 % above the searched 9.987 at full effort). Before the floor, 880 127
// boxes (200 s) left it at 25.2, and alpha_M was infinite on every box.
TEST(ProvenBounds, GalleryUr5MassBoundIsProvenByTheRotorFloorInOneBox) {
  const PayloadCase c = searched_payload_case("ur5_overlay.toml", {0.25, 0.0, 0.5, Eigen::Vector3d(0.0, 0.0, 0.05)});
  ProvenBoundsOptions o = mass_bounds_only(0.01);
  o.max_boxes = DYRA_UNDER_ASAN ? 64 : 2048;
  const ProvenBoundsSummary s = prove_bounds(c.robot, c.estimate, c.options, c.searched, o);
  EXPECT_GE(s.M_u.proven, c.searched.M_u.value);
  EXPECT_LE(s.M_u.proven, 10.0 * (1.0 + 1e-9));
  EXPECT_EQ(s.M_u.boxes, 1);
  EXPECT_TRUE(s.M_u.within_tolerance) << s.M_u.gap;
  // alpha_M is finite now (||E|| / floor where the solve fails), not yet within its gap.
  EXPECT_TRUE(std::isfinite(s.alpha_M.proven));
  EXPECT_GE(s.alpha_M.proven, c.searched.alpha_M.value);
}

// Issue 35's elbow target on the loops whose n_tilde is one chain's Coriolis and friction error:
// every bound, alpha_Psi included, closes to 0.1 % (measured: 1 496 boxes, 0.2 s on 2 cores).
TEST(ProvenBounds, ElbowSidAndGcCloseEveryBoundToATenthOfAPercent) {
  for (InnerLoop loop : {InnerLoop::kSID, InnerLoop::kGC}) {
    SCOPED_TRACE(to_string(loop));
    const Case& c = elbow_case(loop);
    ProvenBoundsOptions o;
    o.gap_tolerance = 1e-3;
    o.max_boxes = 4000;
    const ProvenBoundsSummary s = prove_bounds(c.truth, c.estimate, c.options, c.searched, o);
    EXPECT_TRUE(s.complete);
    EXPECT_TRUE(s.tightest_minv.alpha_Psi.within_tolerance) << s.tightest_minv.alpha_Psi.gap;
    EXPECT_GE(s.alpha_Psi, c.searched.tightest_minv.alpha_Psi);
    EXPECT_LE(s.alpha_Psi, c.searched.tightest_minv.alpha_Psi * 1.001);
    EXPECT_FALSE(s.tightest_minv.alpha_Psi.search_missed);
  }
}

// Issue 35's elbow target on the AID loop (the truth's and the estimate's gravity, Coriolis and
// mass errors): the joint boxes for every direction close it to 0.1 % (measured: 19 543 boxes,
// 1.6 s on 2 cores; over direction faces alone it took 197 140 boxes, 15 s).
TEST(ProvenBounds, ElbowAidClosesAlphaPsiToATenthOfAPercentOverJointBoxes) {
  const Case& c = elbow_case(InnerLoop::kAID);
  ProvenBoundsOptions o;
  o.gap_tolerance = DYRA_UNDER_ASAN ? 1e-2 : 1e-3;
  o.max_boxes = 40000;
  const ProvenBoundsSummary s = prove_bounds(c.truth, c.estimate, c.options, c.searched, o);
  EXPECT_TRUE(s.tightest_minv.alpha_Psi.within_tolerance) << s.tightest_minv.alpha_Psi.gap;
  EXPECT_GE(s.alpha_Psi, c.searched.tightest_minv.alpha_Psi);
  EXPECT_LT(s.tightest_minv.alpha_Psi.boxes, 40000);
}

// ||P M^-1 n_tilde|| at a state, in double: the oracle the joint boxes' bound must stay above.
double exact_w_norm(const proven::box::Problem& pb, const std::vector<double>& q, double p, const Vector& d,
                    double rho) {
  using namespace proven::box;
  const int n = pb.n;
  Evaluation<double> ev(n);
  for (int i = 0; i < n; ++i) ev.q[i] = q[i];
  masses(pb, p, ev);
  for (int i = 0; i < n; ++i) ev.qdot[i] = d(i);
  bias_errors(pb, p, ev);
  Vector e(n);
  for (int i = 0; i < n; ++i) e(i) = ev.g[i] + friction_error(pb, i, rho * d(i)) + rho * rho * ev.cor[i];
  const Vector x = as_matrix(ev.M, n).llt().solve(e);
  double s = 0.0;
  for (int r : pb.rows) s += x(r) * x(r);
  return std::sqrt(s);
}

// The joint box's bound (the Christoffel tensor by polarisation, u(rho) convex: its chord) holds
// for every direction and speed at random points of random boxes: the P560 with its payload range,
// the elbow's AID and DS loops (gravity, q1 searched) and a friction error (viscous and Coulomb).
// The joint boxes' cases: the P560 with a payload range, the Panda with one (seven coordinates: its
// payload's torques in second order, without the third-order twin), the elbow's AID and DS, a
// pendulum with Coulomb friction.
struct JointBoxSetup {
  std::string name;
  RobotDescription truth;
  Estimate estimate;
};

std::vector<JointBoxSetup> joint_box_setups() {
  using Setup = JointBoxSetup;
  std::vector<Setup> setups;
  {
    Setup p560{"p560 payload", load_robot_file(model_path("p560.toml")).robot, {}};
    p560.estimate.payload = PayloadRange{};
    p560.estimate.payload->min = 0.5;
    p560.estimate.payload->max = 1.5;
    p560.estimate.payload->nominal = 1.0;
    setups.push_back(p560);
    Setup panda{"panda payload", load_robot_file(model_path("panda_overlay.toml")).robot, {}};
    panda.estimate.payload = PayloadRange{};
    panda.estimate.payload->min = 0.0;
    panda.estimate.payload->max = 1.0;
    panda.estimate.payload->nominal = 0.5;
    panda.estimate.payload->offset = Eigen::Vector3d(0.0, 0.0, 0.21);
    setups.push_back(panda);
    const RobotDescription elbow = load_robot_file(model_path("elbow.toml")).robot;
    Setup aid{"elbow AID", elbow, {}};
    aid.estimate.loop = InnerLoop::kAID;
    aid.estimate.model = load_robot_file(model_path("elbow_aid_estimate.toml")).robot;
    setups.push_back(aid);
    Setup ds{"elbow DS", elbow, {}};
    ds.estimate.loop = InnerLoop::kDS;
    setups.push_back(ds);
    Setup friction{"pendulum AID with friction", pendulum(2.0, 0.5, 0.1, 1.0), {}};
    friction.truth.links[0].coulomb_positive = 0.3;
    friction.truth.links[0].coulomb_negative = -0.2;
    friction.estimate.loop = InnerLoop::kAID;
    friction.estimate.model = pendulum(2.4, 0.5, 0.12, 1.5);
    setups.push_back(friction);
  }
  return setups;
}

// A box for every direction (tag -1) of half-width h around the joints' `centre`, the whole payload range.
proven::Box joint_box_around(const proven::box::Problem& pb, const proven::box::Layout& layout,
                             const std::vector<double>& centre, double h) {
  proven::Box box;
  box.tag = -1;
  for (int j : layout.joints) {
    box.lo.push_back(centre[j] - h);
    box.hi.push_back(centre[j] + h);
  }
  for (int i = 0; i + 1 < pb.n; ++i) {
    box.lo.push_back(-1.0);
    box.hi.push_back(1.0);
  }
  if (layout.payload) {
    box.lo.push_back(pb.payload->min);
    box.hi.push_back(pb.payload->max);
  }
  return box;
}

// A random state of a joint box: joints and payload inside it, a unit direction of q'.
struct JointBoxState {
  std::vector<double> q;
  double p = 0.0;
  Vector d;
};

JointBoxState random_state_in(const proven::box::Problem& pb, const proven::box::Layout& layout, const proven::Box& box,
                              std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal;
  JointBoxState x;
  x.q.assign(pb.n, 0.0);
  for (std::size_t a = 0; a < layout.joints.size(); ++a)
    x.q[layout.joints[a]] = box.lo[a] + (box.hi[a] - box.lo[a]) * unit(rng);
  if (layout.payload) x.p = pb.payload->min + (pb.payload->max - pb.payload->min) * unit(rng);
  x.d.resize(pb.n);
  for (int i = 0; i < pb.n; ++i) x.d(i) = normal(rng);
  x.d.normalize();
  return x;
}

TEST(JointBoxBound, HoldsForEveryDirectionAndSpeedAtRandomPointsOfRandomBoxes) {
  using namespace proven::box;
  using Setup = JointBoxSetup;
  const std::vector<Setup> setups = joint_box_setups();
  std::mt19937_64 rng(35);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal;
  const int boxes = DYRA_UNDER_ASAN ? 3 : 12, points = DYRA_UNDER_ASAN ? 100 : 400;
  for (const Setup& setup : setups) {
    SCOPED_TRACE(setup.name);
    BoundsOptions options;
    const Problem pb = make_problem(setup.truth, setup.estimate, options, Vector::Ones(setup.truth.dof()));
    const int n = pb.n;
    const Layout layout = majorant_layout(pb);
    SpeedLine line;
    line.l0 = line.l1 = 1e300;  // every box passes: the test reads the bound itself
    line.v_max = 5.0;
    std::vector<double> scale(layout.dims(), 1.0);
    JointBoxWorkspace w(n);
    auto joint_box = [&](const std::vector<double>& centre, double h) {
      return joint_box_around(pb, layout, centre, h);
    };
    int checked = 0;
    for (int b = 0; b < boxes; ++b) {
      const double h = 0.02 + 0.1 * unit(rng);
      std::vector<double> centre(n, 0.0);
      for (int j : layout.joints) {
        const double lo = std::max(pb.lower[j], -3.0), hi = std::min(pb.upper[j], 3.0);
        centre[j] = lo + h + (hi - lo - 2 * h) * unit(rng);
      }
      proven::Box box = joint_box(centre, h);
      evaluate_joint_box(pb, layout, line, scale, box, w);
      ASSERT_EQ(box.bound_x.size(), 3u);
      const double rest = box.bound_u[0], moving = box.bound_u[1], top = box.bound_u[2];
      ASSERT_TRUE(std::isfinite(top)) << "box " << b;
      for (int k = 0; k < points; ++k) {
        const JointBoxState x = random_state_in(pb, layout, box, rng);
        const double rho = k % 4 == 0 ? 0.0 : line.v_max * unit(rng);
        const double value = exact_w_norm(pb, x.q, x.p, x.d, rho);
        const double bound = rho == 0.0 ? rest : moving + (top - moving) * rho / line.v_max;
        EXPECT_LE(value, bound) << "box " << b << " rho " << rho;
        ++checked;
      }
    }
    EXPECT_EQ(checked, boxes * points);
    // Boxes of half-width 1e-6: the bound is the centre's, and the most a dense set of directions
    // reaches at v_max must stay below it (without Gamma's off-diagonal columns it does not), and
    // within a factor of it (the tensor's norm over unit m against unit d: measured 1.01-3.0).
    for (int b = 0; b < 3; ++b) {
      std::vector<double> q(n, 0.0);
      for (int j : layout.joints) {
        const double lo = std::max(pb.lower[j], -3.0), hi = std::min(pb.upper[j], 3.0);
        q[j] = lo + (hi - lo) * unit(rng);
      }
      proven::Box box = joint_box(q, 1e-6);
      evaluate_joint_box(pb, layout, line, scale, box, w);
      double reached = 0.0;
      for (int k = 0; k < (DYRA_UNDER_ASAN ? 200 : 4000); ++k) {
        Vector d(n);
        for (int i = 0; i < n; ++i) d(i) = normal(rng);
        d.normalize();
        for (double p :
             layout.payload ? std::vector<double>{pb.payload->min, pb.payload->max} : std::vector<double>{0.0})
          reached = std::max(reached, exact_w_norm(pb, q, p, d, line.v_max));
      }
      EXPECT_LE(reached, box.bound_u[2]);
      EXPECT_GE(reached, box.bound_u[2] / 4.0) << "the bound " << box.bound_u[2] << " is loose";
    }
  }
}

// The P560 with its payload range as joint boxes, and the search's peak at v_max (its state and
// direction; 38.262 at payload 0.5 and rho = 10).
struct P560Peak {
  JointBoxSetup setup = joint_box_setups()[0];
  proven::box::Problem pb =
      proven::box::make_problem(setup.truth, setup.estimate, BoundsOptions{}, Vector::Ones(setup.truth.dof()));
  proven::box::Layout layout = proven::box::majorant_layout(pb);
  std::vector<double> scale = std::vector<double>(layout.dims(), 1.0);
  proven::box::JointBoxWorkspace w{pb.n};
  std::vector<double> q = {2.6796921974547367,  3.9269908169872414, -0.9984475699395046,
                           -1.3499132716723676, 0.7609625774970994, 0.2794998560292212};
  Vector d = direction();

 private:
  Vector direction() const {
    Vector v(pb.n);
    v << 5.251518733917604, 7.150655896842597, 4.573347871106203, 0.6059003826288631, -0.08393573995152584, 0.0;
    return v.normalized();
  }
};

// The tensor's norm over unit directions, sup_d ||Y m(d)||, bounded by the smaller of two
// flattenings (Y itself, and Y's symmetric slices side by side): at the P560's searched witness at
// v_max, ||Y|| is 1.63 % above the most any direction reaches and the slices 1.13 %; at random
// states of the P560 the bound is within 3 % of the directions' most on average (||Y|| alone:
// 11 %; a scratch run over 100 states). Read off joint boxes of half-width 1e-7 at v_max = 1e4,
// where rho^2 times the tensor's norm is the bound.
TEST(JointBoxBound, TensorNormFromTheSmallerFlatteningHoldsAndIsTight) {
  using namespace proven::box;
  P560Peak f;
  ASSERT_EQ(f.setup.name, "p560 payload");
  const Problem& pb = f.pb;
  const int n = pb.n;
  const Layout& layout = f.layout;
  const std::vector<double>& scale = f.scale;
  JointBoxWorkspace& w = f.w;
  SpeedLine line;
  line.l0 = line.l1 = 0.0;  // every vertex misses it: the slices are always tried
  line.v_max = 1e4;
  const double rho2 = line.v_max * line.v_max;
  std::mt19937_64 rng(53);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto tensor_bound = [&](const std::vector<double>& q, double p) {
    proven::Box box = joint_box_around(pb, layout, q, 1e-7);
    box.lo.back() = p;
    box.hi.back() = p + 1e-9;
    evaluate_joint_box(pb, layout, line, scale, box, w);
    return box.bound_u[2] / rho2;
  };
  // The most the directions reach: random ones, then a shrinking random walk from the best.
  auto most_reached = [&](const std::vector<double>& q, double p, Vector d, int tries) {
    double best = exact_w_norm(pb, q, p, d, line.v_max) / rho2;
    for (int k = 0; k < 2 * tries; ++k) {
      Vector e(n);
      for (int i = 0; i < n; ++i) e(i) = k < tries ? normal(rng) : d(i) + 0.3 * std::pow(0.99, k - tries) * normal(rng);
      e.normalize();
      const double v = exact_w_norm(pb, q, p, e, line.v_max) / rho2;
      if (v > best) best = v, d = e;
    }
    return best;
  };
  const std::vector<double>& witness = f.q;
  const Vector& d = f.d;
  // The same counts under the sanitizers (about 2 s there): fewer directions or states move the mean.
  const double at_witness = most_reached(witness, 0.5, d, 300);
  const double bound = tensor_bound(witness, 0.5);
  EXPECT_GE(bound, at_witness);
  EXPECT_LE(bound, 1.013 * at_witness);  // ||Y|| alone: 1.0163
  double ratios = 0.0;
  const int states = 24;
  for (int t = 0; t < states; ++t) {
    std::vector<double> q(n, 0.0);
    for (int j : layout.joints) {
      const double lo = std::max(pb.lower[j], -3.0), hi = std::min(pb.upper[j], 3.0);
      q[j] = lo + (hi - lo) * unit(rng);
    }
    const double p = t % 2 ? 0.5 : 1.5;
    Vector start(n);
    for (int i = 0; i < n; ++i) start(i) = normal(rng);
    start.normalize();
    const double reached = most_reached(q, p, start, 300), at = tensor_bound(q, p);
    ASSERT_GE(at, reached) << "state " << t;
    ratios += reached / at;
  }
  EXPECT_GT(ratios / states, 0.94);  // 0.976 measured; ||Y|| alone 0.920
}

// A payload's n_tilde alone is (p_hat - p) R: the joint box bounds M^-1 R and takes sup |p_hat - p|
// apart. Around the P560's searched peak at v_max, over the whole payload range, the bound holds
// and is within 1.12 of the peak's value at half-width 0.1 and 1.04 at 0.05 (1.24 and 1.09 with the
// factor inside the models, whose products with it fold R's cubic terms into the remainders).
TEST(JointBoxBound, PayloadFactorApartHoldsAndIsTight) {
  using namespace proven::box;
  P560Peak f;
  ASSERT_EQ(f.setup.name, "p560 payload");
  const Problem& pb = f.pb;
  const int n = pb.n;
  const Layout& layout = f.layout;
  const std::vector<double>& scale = f.scale;
  JointBoxWorkspace& w = f.w;
  SpeedLine line;
  line.l0 = 3.346;
  line.l1 = 3.492;
  line.v_max = 10.0;
  const std::vector<double>& witness = f.q;
  const Vector& d = f.d;
  const double peak = exact_w_norm(pb, witness, 0.5, d, line.v_max);
  ASSERT_GT(peak, 38.2);
  for (const auto& [h, within] : {std::pair{0.1, 1.12}, std::pair{0.05, 1.04}}) {
    proven::Box box = joint_box_around(pb, layout, witness, h);
    ASSERT_EQ(box.lo.back(), 0.5);
    ASSERT_EQ(box.hi.back(), 1.5);
    evaluate_joint_box(pb, layout, line, scale, box, w);
    EXPECT_GE(box.bound_u[2], peak) << h;
    EXPECT_LE(box.bound_u[2], within * peak) << h;
  }
}

// A joint box whose bound meets the line at rest and at low speeds but misses it at v_max fans out
// into the direction faces and keeps the speeds it covers: its carried points (at rest, in motion
// at 0, at speed_from) bound ||P M^-1 n_tilde|| for every direction, speed up to speed_from and
// point of the box, and the faces' boxes then start at speed_from.
TEST(JointBoxBound, LowSpeedsKeptForTheFacesHoldForEveryDirection) {
  using namespace proven::box;
  std::mt19937_64 rng(37);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal;
  const int points = DYRA_UNDER_ASAN ? 100 : 400;
  int carried = 0;
  for (const JointBoxSetup& setup : joint_box_setups()) {
    SCOPED_TRACE(setup.name);
    const Problem pb = make_problem(setup.truth, setup.estimate, BoundsOptions{}, Vector::Ones(setup.truth.dof()));
    const int n = pb.n;
    const Layout layout = majorant_layout(pb);
    std::vector<double> scale(layout.dims(), 1.0);
    JointBoxWorkspace jw(n);
    Workspace sw(n);
    for (int b = 0; b < (DYRA_UNDER_ASAN ? 2 : 6); ++b) {
      const double h = 0.01 + 0.03 * unit(rng);
      std::vector<double> centre(n, 0.0);
      for (int j : layout.joints) {
        const double lo = std::max(pb.lower[j], -3.0), hi = std::min(pb.upper[j], 3.0);
        centre[j] = lo + h + (hi - lo - 2 * h) * unit(rng);
      }
      // The line: flat, 10 % above the box's bound in motion at 0, so low speeds pass and the
      // tensor's rho^2 term misses it at v_max.
      SpeedLine line;
      line.l0 = line.l1 = 1e300;
      line.v_max = 10.0;
      proven::Box probe = joint_box_around(pb, layout, centre, h);
      evaluate_joint_box(pb, layout, line, scale, probe, jw);
      line.l0 = 1.1 * std::max(probe.bound_u[0], probe.bound_u[1]);
      line.l1 = 0.0;
      proven::Box box = joint_box_around(pb, layout, centre, h);
      evaluate_joint_box(pb, layout, line, scale, box, jw);
      if (box.fan_out == 0 || !(box.speed_from > 0.0)) continue;
      ++carried;
      ASSERT_EQ(box.carried_x.size(), 3u);
      EXPECT_LE(box.speed_from, line.v_max);
      for (std::size_t k = 0; k < 3; ++k) EXPECT_LE(box.carried_u[k], line.at(box.carried_x[k]));
      const double rest = box.carried_u[0], moving = box.carried_u[1], reach = box.carried_u[2];
      for (int k = 0; k < points; ++k) {
        const JointBoxState x = random_state_in(pb, layout, box, rng);
        const double rho = k % 4 == 0 ? 0.0 : box.speed_from * unit(rng);
        const double bound = rho == 0.0 ? rest : moving + (reach - moving) * rho / box.speed_from;
        EXPECT_LE(exact_w_norm(pb, x.q, x.p, x.d, rho), bound) << "box " << b << " rho " << rho;
      }
      // Its faces' boxes bound the speeds from speed_from on and keep the carried points.
      for (int t = 0; t < box.fan_out; ++t) {
        proven::Box face = box;
        face.tag = t;
        face.fan_out = 0;
        evaluate_state_box(pb, layout, line, scale, face, sw);
        EXPECT_EQ(face.speed_from, box.speed_from);
        ASSERT_GE(face.bound_x.size(), 5u);
        for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(face.bound_u[k], box.carried_u[k]);
        for (std::size_t k = 3; k < face.bound_x.size(); ++k) EXPECT_GE(face.bound_x[k], box.speed_from);
      }
    }
  }
  EXPECT_GT(carried, 0);
}

// w_Psi = M^-1 n_tilde of the elbow's AID loop over a state box (q1, q2, the direction's face
// coordinate, the speed), half-width h around a fixed state: its enclosure (affine forms or
// second-order Taylor models, D) is above the box's sampled maximum, and the excess falls with h^2
// (affine; measured: 1.6 % at h = 0.01, 0.14 % at 0.003; plain intervals 170 % and 47 %) or h^3
// (Taylor models).
template <class D>
double enclosure_excess(const Case& c, double h) {
  using namespace proven::box;
  const Problem pb = make_problem(c.truth, c.estimate, c.options, c.searched.diagonal);
  Layout layout;
  layout.joints = pb.state_joints;
  layout.state = true;
  layout.n = 2;
  const std::vector<double> centre = {0.7, -1.2, 0.3, 8.0};
  proven::Box box;
  for (double x : centre) {
    box.lo.push_back(x - h);
    box.hi.push_back(x + h);
  }
  Evaluation<D> af(2);
  std::vector<D> direction(2), x(2);
  D rho;
  const D p = decode_variables(pb, layout, box, af, direction.data(), &rho);
  masses(pb, p, af);
  smooth_n_tilde(pb, p, af, direction.data(), rho);
  proven::SolveScratch<D> scratch;
  EXPECT_TRUE(proven::preconditioned_solve(2, af.M.data(), af.n_tilde.data(), scratch, x.data()));
  const double bound = std::sqrt(proven::range(proven::square(x[0]) + proven::square(x[1])).upper());
  Evaluation<double> ev(2);
  std::vector<double> d(2);
  double sampled = 0.0;
  const int grid = 10;
  proven::Box point = box;
  for (int k = 0; k < 14641; ++k) {
    for (int j = 0, code = k; j < 4; ++j, code /= grid + 1)
      point.lo[j] = point.hi[j] = box.lo[j] + (box.hi[j] - box.lo[j]) * (code % (grid + 1)) / grid;
    double speed = 0.0;
    const double payload = decode(pb, layout, point, ev, &speed, d.data());
    masses(pb, payload, ev);
    smooth_n_tilde(pb, payload, ev, d.data(), speed);
    sampled = std::max(sampled, as_matrix(ev.M, 2).llt().solve(Eigen::Map<const Vector>(ev.n_tilde.data(), 2)).norm());
  }
  EXPECT_GE(bound, sampled);
  return bound / sampled - 1.0;
}

TEST(ProvenBounds, AffineEnclosureOfWPsiIsSecondOrderInTheBoxWidth) {
  const Case& c = elbow_case(InnerLoop::kAID);
  const double wide = enclosure_excess<proven::Affine>(c, 0.01), narrow = enclosure_excess<proven::Affine>(c, 0.003);
  EXPECT_LT(narrow, 0.005);
  EXPECT_GT(wide / narrow, 6.0);  // h^2 would give 11.1
}

TEST(ProvenBounds, TaylorEnclosureOfWPsiIsThirdOrderInTheBoxWidth) {
  const Case& c = elbow_case(InnerLoop::kAID);
  const double wide = enclosure_excess<proven::Taylor2>(c, 0.03), narrow = enclosure_excess<proven::Taylor2>(c, 0.01);
  const double affine = enclosure_excess<proven::Affine>(c, 0.01);
  EXPECT_LT(narrow, affine / 4.0);
  EXPECT_GT(wide / narrow, 12.0);  // h^3 would give 27, h^2 9
}

TEST(ProvenBounds, AidWithTheTruthsKinematicsIsBoundedOnOneDifferenceChain) {
  Case c = elbow_case(InnerLoop::kPFL);  // a copy: the estimate changes below
  c.estimate.loop = InnerLoop::kAID;
  c.estimate.model = reweighted(c.truth);
  c.searched = compute_bounds(c.truth, c.estimate, c.options);
  ProvenBoundsOptions o;
  o.gap_tolerance = kMassGap;
  o.max_boxes = kBoxBudget;
  const ProvenBoundsSummary s = prove_bounds(c.truth, c.estimate, c.options, c.searched, o);
  double alpha_M = 0.0;
  for (int k = 0; k <= 100000; ++k) {
    const double q2 = -M_PI + 2.0 * M_PI * k / 100000;
    const Eigen::Matrix2d M = elbow_mass(c.truth, q2), Mhat = elbow_mass(*c.estimate.model, q2);
    alpha_M = std::max(alpha_M, Eigen::JacobiSVD<Eigen::Matrix2d>(M.inverse() * (Mhat - M)).singularValues()(0));
  }
  EXPECT_GE(s.alpha_M.proven, alpha_M);
  EXPECT_TRUE(s.alpha_M.within_tolerance) << s.alpha_M.gap;
  EXPECT_GE(s.alpha_Psi, c.searched.tightest_minv.alpha_Psi * (1.0 - 1e-12));
}

// A child box keeps its parent's bound where its own enclosure is looser (they are not nested), so
// more boxes never give a larger proven value. On the P560 with its payload range, alpha_M's own
// enclosures alone rose at 9 of 29 budget steps of 200 boxes, here at 2 200 (7.73 after 7.08) and
// 2 600 boxes.
TEST(ProvenBounds, MoreBoxesNeverRaiseAProvenMaximum) {
  const PayloadCase c = searched_payload_case("p560.toml", {1.0, 0.5, 1.5, Eigen::Vector3d(0.0, 0.0, 0.1)});
  ProvenBoundsOptions o = mass_bounds_only(0.01);
  double previous = std::numeric_limits<double>::infinity();
  int steps = 0;
  for (long boxes = DYRA_UNDER_ASAN ? 200 : 2000; boxes <= (DYRA_UNDER_ASAN ? 600 : 2600); boxes += 200, ++steps) {
    o.max_boxes = boxes;
    const ProvenBoundsSummary s = prove_bounds(c.robot, c.estimate, c.options, c.searched, o);
    EXPECT_LE(s.alpha_M.proven, previous) << boxes << " boxes";
    EXPECT_LE(s.M_u.proven, s.M_u.searched * 1.1);
    EXPECT_GE(s.alpha_M.proven, c.searched.alpha_M.value);
    previous = s.alpha_M.proven;
  }
  EXPECT_GE(steps, 3);
  // The majorant's boxes keep their parent's points where those miss the line by less: without it,
  // alpha_Psi went from 1.0e4 at 1 000 boxes to 4.3e5 at 2 000.
  if (DYRA_UNDER_ASAN) return;
  o.majorant = true;
  previous = std::numeric_limits<double>::infinity();
  for (long boxes : {1000, 2000}) {
    o.max_boxes = boxes;
    const ProvenBoundsSummary s = prove_bounds(c.robot, c.estimate, c.options, c.searched, o);
    EXPECT_LE(s.tightest_minv.alpha_Psi.proven, previous) << boxes << " boxes";
    EXPECT_GE(s.tightest_minv.alpha_Psi.proven, c.searched.tightest_minv.alpha_Psi * (1.0 - 1e-12));
    previous = s.tightest_minv.alpha_Psi.proven;
  }
}

TEST(ProvenBounds, OneAndTwoThreadsGiveTheSameBits) {
  const Case& c = elbow_case(InnerLoop::kAID);
  ProvenBoundsOptions o;
  o.gap_tolerance = 1e-3;
  o.max_boxes = kBoxBudget;
  o.threads = 1;
  const ProvenBoundsSummary one = prove_bounds(c.truth, c.estimate, c.options, c.searched, o);
  o.threads = 2;
  const ProvenBoundsSummary two = prove_bounds(c.truth, c.estimate, c.options, c.searched, o);
  EXPECT_EQ(one.alpha_M.proven, two.alpha_M.proven);
  EXPECT_EQ(one.M_u.proven, two.M_u.proven);
  EXPECT_EQ(one.tightest_minv.alpha0, two.tightest_minv.alpha0);
  EXPECT_EQ(one.tightest_minv.alpha1, two.tightest_minv.alpha1);
  EXPECT_EQ(one.alpha_M.boxes, two.alpha_M.boxes);
  EXPECT_EQ(one.tightest_minv.alpha_Psi.boxes, two.tightest_minv.alpha_Psi.boxes);
}

TEST(ProvenBounds, ChainsPastTheAffineFormsSymbolsAreRefusedWithTheReason) {
  // A state box of 8 joints is q (8), the direction face (7) and the speed: 16 symbols; a payload
  // range makes it 17.
  const RobotDescription elbow = load_robot_file(model_path("elbow.toml")).robot;
  RobotDescription eight = elbow;
  while (eight.dof() < 8) eight.links.push_back(elbow.links[1]);
  Estimate sid;
  sid.loop = InnerLoop::kSID;
  const BoundsOptions options;
  EXPECT_EQ(proven_bounds_unsupported(eight, sid, options), "");
  Estimate payload;
  payload.payload = PayloadRange{};
  const std::string why = proven_bounds_unsupported(eight, payload, options);
  EXPECT_NE(why.find("the robot has 8 joints"), std::string::npos) << why;
  EXPECT_NE(why.find("expected at most 7 joints with a payload range"), std::string::npos) << why;
  RobotDescription nine = eight;
  nine.links.push_back(elbow.links[1]);
  EXPECT_NE(proven_bounds_unsupported(nine, sid, options).find("expected at most 8 joints"), std::string::npos);
}

}  // namespace
}  // namespace dyra
