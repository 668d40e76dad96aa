// Uncertainty bounds from robot models: closed forms on one joint, the planar elbow of Table C1,
// witnesses that re-evaluate to the reported values, and the affine bound as a true majorant.

#include <gtest/gtest.h>

#include <boost/random/sobol.hpp>
#include <cmath>
#include <random>
#include <set>

#include "dyra/io/estimate_spec.hpp"
#include "dyra/io/robot_file.hpp"
#include "dyra/robot/bounds.hpp"
#include "pendulum_fixture.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

using testing::RelativeNear;

std::string model_path(const char* name) { return std::string(DYRA_SOURCE_DIR) + "/models/" + name; }

using testing::pendulum;

BoundsOptions small_options() {
  BoundsOptions o;
  o.sobol_points = 1 << 12;
  return o;
}

TEST(Sobol, EveryDimensionIsStratifiedAndTheFirstPointsAreKnown) {
  SobolSequence sobol(SobolSequence::kMaxDimensions);
  const int n = 1 << 10;
  std::vector<std::vector<int>> counts(SobolSequence::kMaxDimensions, std::vector<int>(n, 0));
  std::vector<double> p(SobolSequence::kMaxDimensions);
  // With the origin skipped, points 1..2^m-1 plus the origin form a (0, m, 1)-net in every dimension.
  for (int i = 1; i < n; ++i) {
    sobol.next(p.data());
    if (i == 1)
      for (double v : p) EXPECT_EQ(v, 0.5);
    if (i == 2) {
      EXPECT_EQ(p[0], 0.75);
      EXPECT_EQ(p[1], 0.25);
    }
    for (int d = 0; d < SobolSequence::kMaxDimensions; ++d) ++counts[d][static_cast<int>(p[d] * n)];
  }
  for (int d = 0; d < SobolSequence::kMaxDimensions; ++d) {
    EXPECT_EQ(counts[d][0], 0) << "dimension " << d;  // the origin's cell
    for (int k = 1; k < n; ++k) ASSERT_EQ(counts[d][k], 1) << "dimension " << d << " cell " << k;
  }
  // Two-dimensional projections are nets with a small quality parameter t: every 2^-4 x 2^-4 box
  // of 2^(8 + t) points holds 2^t of them; t = 3 here (random points would miss this badly).
  // Checked over the first 16 dimensions (the 8-joint arms' searches); 3667^2/2 pairs would take minutes.
  constexpr int kPairDims = 16;
  for (int a = 0; a < kPairDims; ++a) {
    for (int b = a + 1; b < kPairDims; ++b) {
      SobolSequence s(kPairDims);
      std::vector<int> cells(256, 0);
      cells[0] = 1;  // the skipped origin
      for (int i = 1; i < 2048; ++i) {
        s.next(p.data());
        ++cells[static_cast<int>(p[a] * 16) * 16 + static_cast<int>(p[b] * 16)];
      }
      for (int c = 0; c < 256; ++c) ASSERT_EQ(cells[c], 8) << "dimensions " << a << ", " << b << " cell " << c;
    }
  }
  EXPECT_THROW(SobolSequence(SobolSequence::kMaxDimensions + 1), std::invalid_argument);
  EXPECT_THROW(SobolSequence(0), std::invalid_argument);
}

TEST(Sobol, EqualsBoostRandomsGrayCodeEngineInEveryDimension) {
  // An independent implementation of the same recurrence (Bratley-Fox form, Boost.Random): the
  // points must agree bit for bit, the origin skipped, up to the table's last dimension.
  for (const int dims : {1, 2, 17, 61, SobolSequence::kMaxDimensions}) {
    SobolSequence ours(dims);
    boost::random::sobol_engine<std::uint32_t, 32> boost_sobol(dims);
    std::vector<double> p(dims);
    const int points = dims > 100 ? 1000 : 20000;
    for (int i = 0; i < points; ++i) {
      ours.next(p.data());
      for (int d = 0; d < dims; ++d)
        ASSERT_EQ(p[d], boost_sobol() * 0x1p-32) << dims << " dimensions, point " << i << ", coordinate " << d;
    }
  }
}

TEST(Bounds, OneJointClosedForms) {
  const double m = 2.0, l = 0.5, J = 0.3, b = 0.8, g0 = 9.81;
  const RobotDescription robot = pendulum(m, l, J, b);
  const double M = J + m * l * l;
  BoundsOptions options = small_options();
  options.v_max = 5.0;

  // NID: M_hat = 1, n_hat = 0 -> ||n_tilde|| = |m g l cos q + b q'| <= m g l + b |q'|. The
  // min-norm majorant is (m g l, b): the projection onto the r = v_max constraint has alpha0 < m g l.
  Estimate nid;
  nid.loop = InnerLoop::kNID;
  const BoundsSummary s = compute_bounds(robot, nid, options);
  EXPECT_TRUE(RelativeNear(s.M_u.value, 1.0 / M, 1e-12));
  EXPECT_TRUE(RelativeNear(s.alpha_M.value, std::abs(1.0 / M - 1.0), 1e-12));
  EXPECT_TRUE(RelativeNear(s.g_u.value, m * g0 * l, 1e-9));
  EXPECT_TRUE(RelativeNear(s.tightest.alpha0, m * g0 * l, 1e-8));
  EXPECT_TRUE(RelativeNear(s.tightest.alpha1, b, 1e-7));
  EXPECT_TRUE(RelativeNear(s.alpha_Psi, std::hypot(m * g0 * l, b) / M, 1e-7));
  EXPECT_DOUBLE_EQ(s.F_u, b);
  EXPECT_EQ(s.C_u.value, 0.0);  // one revolute joint has no Coriolis terms
  // M is constant: the bound on ||M^-1 n_tilde|| is the bound on ||n_tilde|| divided by M.
  EXPECT_TRUE(RelativeNear(s.tightest_minv.alpha0, s.tightest.alpha0 / M, 1e-8));
  EXPECT_TRUE(RelativeNear(s.tightest_minv.alpha1, s.tightest.alpha1 / M, 1e-7));

  // SID with a given diagonal: alpha_M = |d / M - 1| everywhere; n_tilde = -b q' -> (0, b).
  Estimate sid;
  sid.loop = InnerLoop::kSID;
  sid.diagonal = Vector::Constant(1, 0.5);
  const BoundsSummary t = compute_bounds(robot, sid, options);
  EXPECT_TRUE(RelativeNear(t.alpha_M.value, std::abs(0.5 / M - 1.0), 1e-12));
  // The min-norm line through (v_max, b v_max) is the projection: alpha = b v / (1 + v^2) (1, v).
  const double v = options.v_max;
  EXPECT_TRUE(RelativeNear(t.tightest.alpha0, b * v / (1 + v * v), 1e-7));
  EXPECT_TRUE(RelativeNear(t.tightest.alpha1, b * v * v / (1 + v * v), 1e-7));
  EXPECT_TRUE(RelativeNear(t.a1.alpha1, b, 1e-12));

  // Payload on the pendulum tip: M(p) = M + p l^2, M_hat = M + p_nom l^2:
  // alpha_M = max over p of |p_nom - p| l^2 / (M + p l^2), at an end of the range.
  Estimate payload;
  payload.loop = InnerLoop::kAID;
  payload.payload = PayloadRange{1.0, 0.5, 1.5, Eigen::Vector3d::Zero()};
  const BoundsSummary u = compute_bounds(robot, payload, options);
  const double at_min = 0.5 * l * l / (M + 0.5 * l * l), at_max = 0.5 * l * l / (M + 1.5 * l * l);
  EXPECT_TRUE(RelativeNear(u.alpha_M.value, std::max(at_min, at_max), 1e-10));
  EXPECT_NEAR(u.alpha_M.payload, 0.5, 1e-9);
  EXPECT_TRUE(RelativeNear(u.M_u.value, 1.0 / (M + 0.5 * l * l), 1e-10));
  // n_tilde = (p_nom - p) g l cos q: friction compensated, alpha0 = 0.5 g l, alpha1 = 0.
  EXPECT_TRUE(RelativeNear(u.tightest.alpha0, 0.5 * g0 * l, 1e-9));
  EXPECT_NEAR(u.tightest.alpha1, 0.0, 1e-9);
  EXPECT_EQ(u.F_err, 0.0);
}

struct TableRow {
  const char* spec;
  double alpha_M, alpha_Psi;
};

Estimate estimate_for(const std::string& spec) {
  Estimate e;
  e.spec = spec;
  if (spec == "AID") {
    e.loop = InnerLoop::kAID;
    e.model = load_robot_file(model_path("elbow_aid_estimate.toml")).robot;
  } else {
    EXPECT_TRUE(from_string(spec, &e.loop));
  }
  return e;
}

TEST(Bounds, PlanarElbowReproducesTableC1) {
  // Table C1 and (41). alpha_M and M_u within 0.5 %; alpha_Psi within 2 % by the table's own
  // construction (C taken as max ||C_hat - C|| over ||q'|| <= v_max) at v_max = 9.8 rad/s; at the
  // v_max = 10 of (41) the same construction is 1.3-3.3 % above the table.
  const RobotDescription elbow = load_robot_file(model_path("elbow.toml")).robot;
  const TableRow rows[] = {{"PFL", 0.0, 0.0},     {"AID", 0.2523, 9.092}, {"SID", 0.6457, 59.37},
                           {"DS", 0.6457, 77.99}, {"GC", 2.765, 59.37},   {"NID", 2.765, 77.99}};
  for (const TableRow& row : rows) {
    SCOPED_TRACE(row.spec);
    BoundsOptions options = small_options();
    options.v_max = 9.8;
    options.psi_method = PsiMethod::kTableC1;
    const BoundsSummary s = compute_bounds(elbow, estimate_for(row.spec), options);
    EXPECT_NEAR(s.M_u.value, 3.765, 0.005 * 3.765);
    if (row.alpha_M == 0.0) {
      EXPECT_LT(s.alpha_M.value, 1e-12);
      EXPECT_LT(s.alpha_Psi, 1e-12);
      continue;
    }
    EXPECT_NEAR(s.alpha_M.value, row.alpha_M, 0.005 * row.alpha_M);
    EXPECT_NEAR(s.alpha_Psi, row.alpha_Psi, 0.02 * row.alpha_Psi);
    // The tightest affine bound is a valid majorant no larger than the composed ones.
    const double Mu = s.M_u.value;
    const double tight = std::hypot(Mu * s.tightest.alpha0, Mu * s.tightest.alpha1);
    EXPECT_LE(tight, std::hypot(Mu * s.a1.alpha0, Mu * s.a1.alpha1) * (1 + 1e-9));
    // ||M^-1 n_tilde|| <= M_u ||n_tilde|| pointwise, so bounding it directly is no looser.
    EXPECT_LE(std::hypot(s.tightest_minv.alpha0, s.tightest_minv.alpha1), tight * (1 + 1e-9));
    EXPECT_LE(std::hypot(s.a1.alpha0, s.a1.alpha1), std::hypot(s.table_c1.alpha0, s.table_c1.alpha1) + 1e-12);
    // (B3) in one place: each method's alpha_Psi, and the chosen one is the summary's.
    EXPECT_EQ(s.alpha_psi(PsiMethod::kTightest), tight);
    EXPECT_EQ(s.alpha_psi(PsiMethod::kTightestMinv), std::hypot(s.tightest_minv.alpha0, s.tightest_minv.alpha1));
    EXPECT_EQ(s.alpha_psi(PsiMethod::kA1), std::hypot(Mu * s.a1.alpha0, Mu * s.a1.alpha1));
    EXPECT_EQ(s.alpha_psi(PsiMethod::kTableC1), s.alpha_Psi);
  }
  EXPECT_EQ(alpha_psi_b3(2.0, 3.0, 4.0), 10.0);  // ||[6, 8]||
  // (41): C_u per unit speed is 0.1330 for (40a), not 1.289; g_u = 13.44, F_u = 3.
  const BoundsSummary s = compute_bounds(elbow, estimate_for("SID"), small_options());
  EXPECT_NEAR(s.C_u.value, 0.0809 * 1.6444905, 1e-5);
  EXPECT_NEAR(s.g_u.value, 13.44, 0.005 * 13.44);
  EXPECT_DOUBLE_EQ(s.F_u, 3.0);
}

TEST(Bounds, EveryWitnessReevaluatesToItsValue) {
  const RobotDescription elbow = load_robot_file(model_path("elbow.toml")).robot;
  for (const char* spec : {"AID", "SID", "DS"}) {
    SCOPED_TRACE(spec);
    const Estimate e = estimate_for(spec);
    const BoundsOptions options = small_options();
    const BoundsSummary s = compute_bounds(elbow, e, options);
    auto check = [&](const char* name, const BoundWitness& w) {
      EXPECT_TRUE(RelativeNear(evaluate_bound(elbow, e, options, name, w, s.diagonal), w.value, 1e-12)) << name;
    };
    check("alpha_M", s.alpha_M);
    check("M_u", s.M_u);
    check("M_l", s.M_l);
    check("g_u", s.g_u);
    check("g_err", s.g_err);
    check("C_u", s.C_u);
    check("C_err", s.C_err);
    EXPECT_TRUE(s.tightest.converged);
    EXPECT_TRUE(s.tightest_minv.converged);
    ASSERT_FALSE(s.tightest_minv.active.empty());
    for (const BoundWitness& w : s.tightest_minv.active) {
      check("minv_n_tilde", w);
      const double x = evaluate_bound(elbow, e, options, "x_norm", w, s.diagonal);
      EXPECT_NEAR(s.tightest_minv.alpha0 + s.tightest_minv.alpha1 * x, w.value, 1e-8 * (1 + w.value));
    }
    ASSERT_FALSE(s.tightest.active.empty());
    for (const BoundWitness& w : s.tightest.active) {
      check("n_tilde", w);
      // The bound touches ||n_tilde|| there.
      const double x = evaluate_bound(elbow, e, options, "x_norm", w, s.diagonal);
      EXPECT_NEAR(s.tightest.alpha0 + s.tightest.alpha1 * x, w.value, 1e-8 * (1 + w.value));
    }
  }
}

TEST(Bounds, ATwelveJointChainIsSearchedAndItsWitnessesReevaluate) {
  // 2 x 12 state coordinates and a payload: 25 Sobol dimensions, past the old 16-dimension table.
  const RobotDescription elbow = load_robot_file(model_path("elbow.toml")).robot;
  RobotDescription twelve = elbow;
  while (twelve.dof() < 12) twelve.links.push_back(elbow.links[twelve.dof() % 2]);
  Estimate e;
  e.spec = "payload:min=0,max=1";
  e.loop = InnerLoop::kAID;
  e.payload = PayloadRange{0.5, 0.0, 1.0};
  BoundsOptions options = small_options();
  options.sobol_points = 1 << 9;
  options.starts = 1;
  const BoundsSummary s = compute_bounds(twelve, e, options);
  for (const auto& [name, w] : {std::pair<const char*, const BoundWitness&>{"alpha_M", s.alpha_M},
                                {"M_u", s.M_u},
                                {"g_err", s.g_err},
                                {"C_err", s.C_err}}) {
    EXPECT_GT(w.value, 0.0) << name;
    EXPECT_EQ(w.q.size(), 12) << name;
    EXPECT_TRUE(RelativeNear(evaluate_bound(twelve, e, options, name, w, s.diagonal), w.value, 1e-12)) << name;
  }
  ASSERT_FALSE(s.tightest_minv.active.empty());
  for (const BoundWitness& w : s.tightest_minv.active)
    EXPECT_TRUE(RelativeNear(evaluate_bound(twelve, e, options, "minv_n_tilde", w, s.diagonal), w.value, 1e-12));
  EXPECT_TRUE(std::isfinite(s.alpha_Psi));
}

TEST(Bounds, TightestAffineBoundHoldsOnRandomStates) {
  const RobotDescription elbow = load_robot_file(model_path("elbow.toml")).robot;
  for (const char* spec : {"AID", "DS"}) {
    SCOPED_TRACE(spec);
    const Estimate e = estimate_for(spec);
    const BoundsOptions options = small_options();
    const BoundsSummary s = compute_bounds(elbow, e, options);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> angle(-M_PI, M_PI), unit(-1.0, 1.0), radius(0.0, 1.0);
    double worst = -1e300;
    for (int i = 0; i < 20000; ++i) {
      BoundWitness w;
      w.q = Vector(2);
      w.q << angle(rng), angle(rng);
      Vector dir(2);
      dir << unit(rng), unit(rng);
      w.qdot = dir.normalized() * options.v_max * std::sqrt(radius(rng));
      const double h = evaluate_bound(elbow, e, options, "n_tilde", w, s.diagonal);
      const double x = evaluate_bound(elbow, e, options, "x_norm", w, s.diagonal);
      worst = std::max(worst, h - s.tightest.alpha0 - s.tightest.alpha1 * x);
    }
    EXPECT_LE(worst, 1e-9 * (s.tightest.alpha0 + s.tightest.alpha1 * options.v_max));
  }
}

// The speed limit's one rule (dyra bounds and the Python module both call it): given, else the
// norm of the joint velocity limits when every joint has one, else 10 rad/s.
TEST(Bounds, TheSpeedLimitComesFromTheUserTheJointLimitsOrTheDefault) {
  RobotDescription robot = load_robot_file(std::string(DYRA_SOURCE_DIR) + "/models/elbow.toml").robot;
  SpeedLimit s = resolve_v_max(robot, std::nullopt, false, "--vmax");
  EXPECT_EQ(s.v_max, 10.0);
  EXPECT_NE(s.source.find("default"), std::string::npos);
  robot.links[0].velocity_limit = 3.0;
  EXPECT_EQ(resolve_v_max(robot, std::nullopt, false, "--vmax").v_max, 10.0);  // one joint without a limit
  robot.links[1].velocity_limit = 4.0;
  s = resolve_v_max(robot, std::nullopt, false, "--vmax");
  EXPECT_EQ(s.v_max, 5.0);
  EXPECT_NE(s.source.find("velocity limits"), std::string::npos);
  s = resolve_v_max(robot, 7.5, false, "--vmax");
  EXPECT_EQ(s.v_max, 7.5);
  EXPECT_EQ(s.source, "--vmax");
  EXPECT_NE(resolve_v_max(robot, std::nullopt, true, "--vmax").source.find("trajectory"), std::string::npos);
}

// A payload range for a model without [payload] and no nominal: the controller assumes its middle
// (not the P560's 1 kg, which may lie outside it); the model's [payload] and nominal= take precedence.
TEST(Bounds, APayloadRangeWithoutANominalIsCentred) {
  const RobotFile elbow = load_robot_file(std::string(DYRA_SOURCE_DIR) + "/models/elbow.toml");
  ASSERT_FALSE(elbow.has_payload);
  EXPECT_EQ(parse_estimate("payload:min=0,max=0.5", elbow).payload->nominal, 0.25);
  EXPECT_EQ(parse_estimate("payload:min=0,max=0.5,nominal=0.4", elbow).payload->nominal, 0.4);
  const RobotFile p560 = load_robot_file(std::string(DYRA_SOURCE_DIR) + "/models/p560.toml");
  EXPECT_EQ(parse_estimate("payload:min=0,max=0.5", p560).payload->nominal, p560.payload_mass);
}

TEST(Bounds, BadEstimatesAndOptionsAreRejected) {
  const RobotDescription elbow = load_robot_file(model_path("elbow.toml")).robot;
  Estimate aid;
  aid.loop = InnerLoop::kAID;
  EXPECT_THROW(compute_bounds(elbow, aid, small_options()), std::invalid_argument);  // no estimate given
  aid.model = pendulum(1.0, 1.0, 0.0, 0.0);
  EXPECT_THROW(compute_bounds(elbow, aid, small_options()), std::invalid_argument);  // wrong joint count
  Estimate sid;
  sid.loop = InnerLoop::kSID;
  sid.diagonal = Vector::Constant(2, -1.0);
  EXPECT_THROW(compute_bounds(elbow, sid, small_options()), std::invalid_argument);
  BoundsOptions options = small_options();
  options.v_max = 0.0;
  EXPECT_THROW(compute_bounds(elbow, estimate_for("SID"), options), std::invalid_argument);
  options = small_options();
  options.psi_joints = {5};
  EXPECT_THROW(compute_bounds(elbow, estimate_for("SID"), options), std::invalid_argument);
  options.psi_joints = {0, 0};  // a joint listed twice would count its row twice
  std::string error;
  EXPECT_FALSE(options.IsValid(2, &error));
  EXPECT_NE(error.find("psi_joints: joint 1 listed twice"), std::string::npos) << error;
  // A payload range out of scale for the robot is named as such, with the payload it failed at.
  Estimate heavy;
  heavy.payload = PayloadRange{1.0, 0.0, 1e300};
  try {
    compute_bounds(elbow, heavy, small_options());
    ADD_FAILURE() << "no error for a 1e300 kg payload";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("the payload range [0, 1e+300] kg of the estimate is out of scale"),
              std::string::npos)
        << e.what();
  }
  // Past the Sobol table (3667 dimensions): said in joints, not in Sobol dimensions.
  RobotDescription long_arm = elbow;
  while (long_arm.dof() < 1834) long_arm.links.push_back(elbow.links[1]);
  try {
    compute_bounds(long_arm, estimate_for("SID"), small_options());
    ADD_FAILURE() << "no error for 1834 joints";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("the robot has 1834 joints"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("at most 1833 joints"), std::string::npos) << e.what();
  }
  // A massless arm without rotor inertia has a singular M: named, not a silent infinity.
  try {
    compute_bounds(pendulum(0.0, 1.0, 0.0, 0.0), estimate_for("NID"), small_options());
    ADD_FAILURE() << "no error for a singular inertia";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not positive definite"), std::string::npos) << e.what();
  }
}

TEST(Bounds, AlongATrajectoryTheBoundsAreThoseOfItsStates) {
  // Pendulum on q(t) = 0.3 + 0.5 sin(2 pi 0.5 t): top speed 0.5 pi; |cos q| peaks at q = 0 (t with
  // sin = -0.6), so g_u = m g l; NID's n_tilde = -(m g l cos q + b q').
  const double m = 2.0, l = 0.5, J = 0.3, b = 0.8, g0 = 9.81;
  const RobotDescription robot = pendulum(m, l, J, b);
  BoundsOptions options = small_options();
  SinusoidTrajectory t;
  t.q0 = Vector::Constant(1, 0.3);
  t.amplitude = Vector::Constant(1, 0.5);
  t.frequency = Vector::Constant(1, 0.5);
  t.duration = 2.0;
  options.trajectory = t;
  Estimate nid;
  nid.loop = InnerLoop::kNID;
  const BoundsSummary s = compute_bounds(robot, nid, options);
  EXPECT_TRUE(RelativeNear(s.options.v_max, 0.5 * M_PI, 1e-9));
  EXPECT_TRUE(RelativeNear(s.g_u.value, m * g0 * l, 1e-9));
  // The majorant holds at every state of the trajectory and touches ||n_tilde|| at an active one.
  double worst = -1e300;
  Vector q(1), v(1);
  for (int i = 0; i <= 20000; ++i) {
    t.at(t.duration * i / 20000.0, q, v);
    const double h = std::abs(m * g0 * l * std::cos(q(0)) + b * v(0));
    worst = std::max(worst, h - s.tightest.alpha0 - s.tightest.alpha1 * std::abs(v(0)));
  }
  EXPECT_LE(worst, 1e-9 * (s.tightest.alpha0 + s.tightest.alpha1 * s.options.v_max));
  EXPECT_GT(worst, -1e-6);
  ASSERT_FALSE(s.tightest.active.empty());
  for (const BoundWitness& w : s.tightest.active)
    EXPECT_TRUE(RelativeNear(evaluate_bound(robot, nid, s.options, "n_tilde", w, s.diagonal), w.value, 1e-12));
  SinusoidTrajectory bad = t;
  bad.q0 = Vector::Zero(2);
  options.trajectory = bad;
  EXPECT_THROW(compute_bounds(robot, nid, options), std::invalid_argument);
}

TEST(Bounds, SameInputsGiveBitIdenticalBounds) {
  const RobotDescription elbow = load_robot_file(model_path("elbow.toml")).robot;
  const BoundsSummary a = compute_bounds(elbow, estimate_for("AID"), small_options());
  const BoundsSummary b = compute_bounds(elbow, estimate_for("AID"), small_options());
  EXPECT_EQ(a.alpha_M.value, b.alpha_M.value);
  EXPECT_EQ(a.alpha_Psi, b.alpha_Psi);
  EXPECT_EQ(a.tightest.alpha0, b.tightest.alpha0);
}

}  // namespace
}  // namespace dyra
