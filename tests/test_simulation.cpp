// Closed-loop simulation: the Bogacki-Shampine pair's order, energy conservation of the free robot,
// K(Q = 0) against the plain K0 loop, the linear uncertain plant against the closed-form solution of
// the linear closed loop (and its stability), and PFL with large Q.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <numbers>
#include <unsupported/Eigen/MatrixFunctions>

#include "dyra/core/random_system.hpp"
#include "dyra/core/sampling.hpp"
#include "dyra/core/simulation.hpp"
#include "dyra/core/youla_controller.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/io/robot_file.hpp"
#include "dyra/robot/inner_loop.hpp"
#include "dyra/robot/robot_mjcf.hpp"
#include "dyra/robot/robot_plant.hpp"
#include "dyra/robot/robot_simulation.hpp"
#include "elbow_fixture.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

using testing::MatrixNear;

std::string source(const char* path) { return std::string(DYRA_SOURCE_DIR) + "/" + path; }

DualYoulaModel pd_model(int dof, double kp, double kd) {
  PlantOptions options;
  options.dof = dof;
  return DualYoulaModel(make_manipulator_plant(options),
                        make_pd({Vector::Constant(dof, kp), Vector::Constant(dof, kd), Vector::Zero(dof)}));
}

YoulaParameter random_feedback_q(const DualYoulaModel& model, std::uint64_t seed, Index order, double norm) {
  RandomStream stream(seed, 0, 11);
  const Index n = model.inputs(), ny = model.outputs(), nfb = model.plant().states();
  const StateSpace fb = random_stable_system(stream, order, nfb, n);
  YoulaParameter q;
  q.system = StateSpace(fb.A, Matrix::Zero(order, ny), fb.C, Matrix::Zero(n, ny));
  q.system.B.leftCols(nfb) = fb.B;
  q.system.D.leftCols(nfb) = fb.D;
  const double scale = norm / parameter_norm(q);
  q.system.C *= scale;
  q.system.D *= scale;
  return q;
}

TEST(Integrator, BogackiShampineIsThirdOrder) {
  // y' = y cos t, y(0) = 1: y = exp(sin t).
  auto f = [](double t, const Vector& y, Vector& dy) { dy = y * std::cos(t); };
  BogackiShampine stepper(1);
  IntegratorOptions options;
  std::vector<double> errors;
  for (int steps : {50, 100, 200, 400}) {
    const double h = 2.0 / steps;
    Vector y = Vector::Ones(1), next(1);
    for (int k = 0; k < steps; ++k) {
      stepper.step(f, k * h, y, h, next, options);
      y = next;
    }
    errors.push_back(std::abs(y(0) - std::exp(std::sin(2.0))));
  }
  for (std::size_t i = 1; i < errors.size(); ++i) {
    const double order = std::log2(errors[i - 1] / errors[i]);
    EXPECT_GT(order, 2.8) << i;
    EXPECT_LT(order, 3.2) << i;
  }
}

TEST(Integrator, AdaptiveStepsMeetTheTolerance) {
  auto f = [](double t, const Vector& y, Vector& dy) { dy = y * std::cos(t); };
  BogackiShampine stepper(1);
  for (double rtol : {1e-5, 1e-8}) {
    IntegratorOptions options;
    options.relative_tolerance = rtol;
    options.absolute_tolerance = 1e-14;
    Vector y = Vector::Ones(1);
    double h = 0.1;
    IntegratorStatistics stats;
    ASSERT_EQ(stepper.integrate(f, 0.0, 10.0, y, h, options, stats), IntegrationStatus::kOk);
    EXPECT_LT(std::abs(y(0) - std::exp(std::sin(10.0))), 20 * rtol * std::exp(1.0)) << rtol;
  }
  // A blow-up in finite time (y' = y^2, y(0) = 1 at t = 1) ends as a failure, not a hang.
  auto g = [](double, const Vector& y, Vector& dy) { dy = y.cwiseProduct(y); };
  Vector y = Vector::Ones(1);
  double h = 0.1;
  IntegratorStatistics stats;
  EXPECT_NE(stepper.integrate(g, 0.0, 2.0, y, h, IntegratorOptions{}, stats), IntegrationStatus::kOk);
}

// With tau = 0, no gravity and no friction, 1/2 q'^T M(q) q' is constant.
TEST(Simulation, FreeRobotConservesEnergy) {
  for (const char* name : {"models/elbow.toml", "models/p560.toml"}) {
    RobotDescription d = load_robot_file(source(name)).robot;
    d.gravity.setZero();
    for (LinkDescription& link : d.links) link.viscous = link.coulomb_positive = link.coulomb_negative = 0.0;
    const RobotModel model(d);
    const int n = model.dof();
    Estimate nid;
    nid.loop = InnerLoop::kNID;
    const InverseDynamicsLaw law(d, d, nid, Vector(), 0.0);
    RobotPlant plant(model, law, 0.0);
    const StateSpace zero(Matrix(0, 0), Matrix(0, 5 * n), Matrix(n, 0), Matrix::Zero(n, 5 * n));
    SinusoidTrajectory still{Vector::Zero(n), Vector::Zero(n), Vector::Zero(n), 2.0};
    Vector x0(2 * n);
    x0.head(n).setConstant(0.3);
    for (int i = 0; i < n; ++i) x0(n + i) = 1.0 - 0.3 * i;
    SimulationOptions options;
    options.duration = 2.0;
    options.ts = 0.01;
    options.check_joint_limits = false;
    options.integrator.relative_tolerance = 1e-10;
    options.integrator.absolute_tolerance = 1e-12;
    SimulationWorkspace ws;
    const SimulationSummary s = simulate(plant, zero, still, x0, options, ws);
    ASSERT_TRUE(s.stable()) << s.reason;
    RobotWorkspace rws(model);
    Matrix M(n, n);
    auto energy = [&](Index row) {
      const Vector q = s.series.row(row).segment(1, n).transpose();
      const Vector qd = s.series.row(row).segment(1 + n, n).transpose();
      mass_matrix(model, rws, q, M);
      return 0.5 * qd.dot(M * qd);
    };
    const double e0 = energy(0);
    for (Index row = 1; row < s.series.rows(); row += 10) EXPECT_NEAR(energy(row), e0, 1e-7 * e0) << name << " " << row;
  }
}

// The free elbow (no gravity, no friction, no control) spinning at q' = 2 rad/s from q = 3: each
// verdict names what ended the run, and a continuous joint is never stopped or wrapped.
SimulationSummary spin_elbow(const RobotDescription& d, double speed_limit) {
  RobotDescription free = d;
  free.gravity.setZero();
  for (LinkDescription& link : free.links) link.viscous = link.coulomb_positive = link.coulomb_negative = 0.0;
  const RobotModel model(free);
  Estimate nid;
  nid.loop = InnerLoop::kNID;
  const InverseDynamicsLaw law(free, free, nid, Vector(), 0.0);
  RobotPlant plant(model, law, 0.0);
  const StateSpace zero(Matrix(0, 0), Matrix(0, 10), Matrix(2, 0), Matrix::Zero(2, 10));
  const SinusoidTrajectory still{Vector::Zero(2), Vector::Zero(2), Vector::Zero(2), 2.0};
  Vector x0(4);
  x0 << 3.0, 0.0, 2.0, 0.0;
  SimulationOptions options;
  options.duration = 2.0;
  options.ts = 0.01;
  options.speed_limit = speed_limit;
  SimulationWorkspace ws;
  return simulate(plant, zero, still, x0, options, ws);
}

TEST(Simulation, VerdictsSayWhatHappenedAndContinuousJointsAreNeverStopped) {
  const RobotDescription limited = load_robot_file(source("models/elbow.toml")).robot;  // [-pi, pi] given
  const SimulationSummary fast = spin_elbow(limited, 1.0);
  EXPECT_EQ(fast.verdict, SimulationVerdict::kAboveSpeedLimit) << fast.reason;
  EXPECT_STREQ(to_string(fast.verdict), "above_speed_limit");
  EXPECT_NE(fast.reason.find("speed limit 1"), std::string::npos) << fast.reason;
  const SimulationSummary out = spin_elbow(limited, 50.0);
  EXPECT_EQ(out.verdict, SimulationVerdict::kLeftJointLimits) << out.reason;
  EXPECT_LT(out.end_time, 0.2);  // pi - 3 at about 2 rad/s

  // The same arm without limits in its TOML: continuous joints, one turn for the bounds, no stop.
  std::string text = read_text_file(source("models/elbow.toml"), "test model");
  for (std::size_t at; (at = text.find("limits = [")) != std::string::npos;) text.erase(at, text.find('\n', at) - at);
  const RobotDescription free = parse_robot_toml(text, "elbow without limits").robot;
  for (const LinkDescription& link : free.links) {
    EXPECT_TRUE(link.continuous);
    EXPECT_EQ(link.upper, std::numbers::pi);
  }
  for (const LinkDescription& link : limited.links) EXPECT_FALSE(link.continuous);
  const SimulationSummary spun = spin_elbow(free, 50.0);
  ASSERT_TRUE(spun.stable()) << spun.reason;
  EXPECT_GT(spun.series(spun.series.rows() - 1, 1), std::numbers::pi + 1.0);  // q_1 unwrapped past pi
}

RobotScenario p560_scenario() {
  const RobotFile file = load_robot_file(source("models/p560.toml"));
  RobotScenario s;
  s.unloaded = file.robot;
  s.estimate.loop = InnerLoop::kAID;
  s.estimate.payload = PayloadRange{};
  s.payload_offset = s.estimate.payload->offset;
  s.payload = 0.7;
  s.reference = load_trajectory_toml(source("models/p560_trajectory.toml"), 6);
  s.x0 = Vector::Zero(12);
  s.x0.head(6) = s.reference.q0;
  return s;
}

TEST(Simulation, ZeroQGivesExactlyTheNominalLoop) {
  const DualYoulaModel model = pd_model(6, 900.0, 60.0);
  const RobotScenario scenario = p560_scenario();
  const StateSpace k0(Matrix(0, 0), Matrix(0, 30), Matrix(6, 0), model.controller().D);
  for (bool continuous : {false, true}) {
    SimulationOptions options;
    options.duration = 2.0;
    options.continuous_controller = continuous;
    SimulationWorkspace ws;
    const SimulationSummary plain = simulate_robot(scenario, k0, options, ws);
    const SimulationSummary kq = simulate_robot(
        scenario, implemented_controller(model, zero_parameter(model), continuous, options.ts), options, ws);
    ASSERT_TRUE(plain.stable()) << plain.reason;
    ASSERT_EQ(plain.series.rows(), kq.series.rows());
    EXPECT_TRUE(MatrixNear(kq.series.rightCols(6), plain.series.rightCols(6), 1e-14)) << continuous;  // torques
    EXPECT_TRUE(MatrixNear(kq.series, plain.series, 1e-14)) << continuous;
  }
}

// MuJoCo as the engine that integrates the robot (RK4 at 0.25 ms) against dyra's own (KDL, adaptive
// Bogacki-Shampine at rtol 1e-8) on the same truth and the same sampled K0: the elbow (viscous friction,
// MuJoCo's damping), the P560 with its inertias balanced for MuJoCo in both runs and its Coulomb
// friction in each engine's own law (MuJoCo's frictionloss against dyra's tanh-smoothed law), and an
// unstable gain that both must call unstable.
struct EngineCase {
  const char* name;
  RobotScenario scenario;
  double kp, kd, error_tolerance;
  bool stable;
};

SimulationSummary run_engine(const EngineCase& c, RobotEngine engine) {
  const int n = c.scenario.unloaded.dof();
  const DualYoulaModel model = pd_model(n, c.kp, std::abs(c.kd));
  Matrix d = model.controller().D;
  if (c.kd < 0.0) d.middleCols(n, n) *= -1.0, d.middleCols(3 * n, n) *= -1.0;  // negative damping
  const StateSpace k0(Matrix(0, 0), Matrix(0, 5 * n), Matrix(n, 0), d);
  SimulationOptions options;
  options.duration = 3.0;
  options.integrator.relative_tolerance = 1e-8;
  options.integrator.absolute_tolerance = 1e-10;
  SimulationWorkspace ws;
  EngineOptions e;
  e.engine = engine;
  return simulate_robot(c.scenario, k0, options, ws, e);
}

TEST(Simulation, MujocoAndDyraIntegrateTheSameLoopAlike) {
  RobotScenario elbow = testing::elbow_scenario();
  RobotScenario p560 = p560_scenario();
  EXPECT_EQ(balance_inertias_for_mujoco(p560.unloaded).size(), 2u);  // links 1 and 3
  RobotScenario p560_smooth = p560;  // Coulomb friction off: the engines' friction laws then agree too
  for (LinkDescription& link : p560_smooth.unloaded.links) link.coulomb_positive = link.coulomb_negative = 0.0;
  const EngineCase cases[] = {
      {"elbow", elbow, 1000.0, 63.3, 1e-5, true},
      {"p560_no_coulomb", p560_smooth, 900.0, 60.0, 1e-5, true},
      {"p560", p560, 900.0, 60.0, 0.05, true},
      // Kd < 0: the loop is unstable whatever integrates it.
      {"elbow_unstable", elbow, 100.0, -5.0, 1.0, false},
  };
  for (const EngineCase& c : cases) {
    const SimulationSummary dyra = run_engine(c, RobotEngine::kDyra);
    const SimulationSummary mujoco = run_engine(c, RobotEngine::kMujoco);
    EXPECT_EQ(dyra.stable(), c.stable) << c.name << ": " << dyra.reason;
    EXPECT_EQ(mujoco.verdict, dyra.verdict) << c.name << ": " << mujoco.reason << " / " << dyra.reason;
    if (c.stable) {
      EXPECT_TRUE(testing::RelativeNear(mujoco.error_l2, dyra.error_l2, c.error_tolerance))
          << c.name << ": " << mujoco.error_l2 << " vs " << dyra.error_l2;
      EXPECT_EQ(mujoco.series.rows(), dyra.series.rows());
    }
    RecordProperty(c.name, fmt::format("error_l2 dyra {:.9g}, mujoco {:.9g}", dyra.error_l2, mujoco.error_l2));
  }
}

TEST(Simulation, MujocoNeedsADiscreteController) {
  const EngineCase c{"elbow", testing::elbow_scenario(), 1000.0, 63.3, 0.0, true};
  const DualYoulaModel model = pd_model(2, c.kp, c.kd);
  const StateSpace k0(Matrix(0, 0), Matrix(0, 10), Matrix(2, 0), model.controller().D);
  SimulationOptions options;
  options.continuous_controller = true;
  SimulationWorkspace ws;
  EXPECT_THROW(simulate_robot(c.scenario, k0, options, ws, {RobotEngine::kMujoco, 2.5e-4}), std::invalid_argument);
}

// The linear uncertain plant under continuous K(Q), against exp(A t) of the closed loop with the
// sinusoidal reference as an exosystem (per joint: 1, sin, cos).
struct LinearLoop {
  Matrix a;  // states (x, x_K, exosystem)
  Vector z0;
  Index nx, nk;
};

LinearLoop linear_loop(const LinearUncertainPlant& plant, const StateSpace& k, const SinusoidTrajectory& ref,
                       const Vector& x0) {
  const Index n = plant.dof(), nx = 2 * n, nk = k.states(), nw = 3 * n;
  Matrix ew = Matrix::Zero(5 * n, nw), cx = Matrix::Zero(5 * n, nx), w = Matrix::Zero(nw, nw);
  cx.topRows(nx).setIdentity();
  for (Index i = 0; i < n; ++i) {
    const double om = 2 * M_PI * ref.frequency(i), a = ref.amplitude(i);
    ew(2 * n + i, 3 * i) = ref.q0(i);
    ew(2 * n + i, 3 * i + 1) = a;
    ew(3 * n + i, 3 * i + 2) = a * om;
    ew(4 * n + i, 3 * i + 1) = -a * om * om;
    w(3 * i + 1, 3 * i + 2) = om;
    w(3 * i + 2, 3 * i + 1) = -om;
  }
  LinearLoop l;
  l.nx = nx;
  l.nk = nk;
  l.a = Matrix::Zero(nx + nk + nw, nx + nk + nw);
  l.a.block(0, 0, nx, nx) = plant.a() + plant.b() * k.D * cx;
  l.a.block(0, nx, nx, nk) = plant.b() * k.C;
  l.a.block(0, nx + nk, nx, nw) = plant.b() * k.D * ew;
  l.a.block(nx, 0, nk, nx) = k.B * cx;
  l.a.block(nx, nx, nk, nk) = k.A;
  l.a.block(nx, nx + nk, nk, nw) = k.B * ew;
  l.a.block(nx + nk, nx + nk, nw, nw) = w;
  l.z0 = Vector::Zero(nx + nk + nw);
  l.z0.head(nx) = x0;
  for (Index i = 0; i < n; ++i) l.z0(nx + nk + 3 * i) = 1.0, l.z0(nx + nk + 3 * i + 2) = 1.0;  // sin 0, cos 0
  return l;
}

TEST(Simulation, LinearPlantMatchesTheClosedFormSolution) {
  DualYoulaModel model = pd_model(2, 1000.0, 63.3);
  const SinusoidTrajectory ref = load_trajectory_toml(source("models/elbow_trajectory.toml"), 2);
  DeltaSampler sampler(model.uncertainty(), 3);
  SamplerWorkspace sws;
  Matrix delta(model.uncertainty().rows(), model.uncertainty().cols());
  for (std::uint64_t i = 0; i < 4; ++i) {
    sampler.sample(i, {0.25, 9.0}, sws, delta);
    const LinearUncertainPlant plant(model.plant(), delta);
    const StateSpace k = augmented_controller(model, random_feedback_q(model, i + 1, 2 + i % 3, 20.0));
    Vector x0 = Vector::Zero(4);
    x0.head(2) = ref.q0;
    SimulationOptions options;
    options.duration = 2.0;
    options.ts = 0.01;
    options.continuous_controller = true;
    options.integrator.relative_tolerance = 1e-10;
    options.integrator.absolute_tolerance = 1e-12;
    SimulationWorkspace ws;
    LinearUncertainPlant sim_plant = plant;
    const SimulationSummary s = simulate(sim_plant, k, ref, x0, options, ws);
    ASSERT_TRUE(s.stable()) << s.reason;
    const LinearLoop l = linear_loop(plant, k, ref, x0);
    for (double t : {0.25, 1.0, 2.0}) {
      const Vector z = (l.a * t).exp() * l.z0;
      const Index row = static_cast<Index>(std::lround(t / options.ts));
      const Vector sim = s.series.row(row).segment(1, 4).transpose();
      EXPECT_TRUE(MatrixNear(sim, Vector(z.head(4)), 1e-7)) << "sample " << i << " t " << t;
    }
  }
}

TEST(Simulation, LinearPlantIsUnstableExactlyWhenTheLinearLoopIs) {
  DualYoulaModel model = pd_model(2, 1000.0, 63.3);
  const SinusoidTrajectory ref = load_trajectory_toml(source("models/elbow_trajectory.toml"), 2);
  DeltaSampler sampler(model.uncertainty(), 5);
  SamplerWorkspace sws;
  Matrix delta(model.uncertainty().rows(), model.uncertainty().cols());
  int stable = 0, unstable = 0;
  for (std::uint64_t i = 0; i < 200 && (stable < 8 || unstable < 8); ++i) {
    sampler.sample(i, {1.6, 80.0}, sws, delta);  // beyond the elbow's margins: some samples destabilize
    const LinearUncertainPlant plant(model.plant(), delta);
    const StateSpace k = augmented_controller(model, random_feedback_q(model, 100 + i, 2, 5.0));
    Vector x0 = Vector::Zero(4);
    x0.head(2) = ref.q0;
    const LinearLoop l = linear_loop(plant, k, ref, x0);
    const double abscissa = spectral_abscissa(l.a.topLeftCorner(l.nx + l.nk, l.nx + l.nk));
    if (std::abs(abscissa) < 0.5) continue;  // too slow to decide within T either way
    SimulationOptions options;
    options.duration = 10.0;
    options.continuous_controller = true;
    options.speed_limit = 1e3;
    SimulationWorkspace ws;
    LinearUncertainPlant sim_plant = plant;
    const SimulationSummary s = simulate(sim_plant, k, ref, x0, options, ws);
    EXPECT_EQ(s.stable(), abscissa < 0.0) << "sample " << i << " abscissa " << abscissa << " " << s.reason;
    ++(abscissa < 0.0 ? stable : unstable);
  }
  EXPECT_GE(stable, 8);
  EXPECT_GE(unstable, 8);
}

// An exact model (PFL) makes S = 0: every stable Q keeps the continuous loop stable, whatever its norm.
TEST(Simulation, PflIsStableForEveryStableQ) {
  const DualYoulaModel model = pd_model(2, 1000.0, 63.3);
  RobotScenario scenario;
  scenario.unloaded = load_robot_file(source("models/elbow.toml")).robot;
  scenario.estimate.loop = InnerLoop::kPFL;
  scenario.reference = load_trajectory_toml(source("models/elbow_trajectory.toml"), 2);
  scenario.x0 = Vector::Zero(4);
  scenario.x0.head(2) = scenario.reference.q0;
  SimulationOptions options;
  options.duration = 3.0;
  options.continuous_controller = true;
  options.check_joint_limits = false;
  options.speed_limit = 1e6;
  SimulationWorkspace ws;
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    const double norm = std::pow(10.0, 2.0 + 2.0 * (seed % 7) / 6.0);  // 1e2 .. 1e4
    const YoulaParameter q = random_feedback_q(model, 1000 + seed, 1 + seed % 4, norm);
    const SimulationSummary s = simulate_robot(scenario, augmented_controller(model, q), options, ws);
    EXPECT_TRUE(s.stable()) << "seed " << seed << " ||Q|| " << norm << ": " << s.reason;
  }
}

TEST(Simulation, BadOptionsAreRejected) {
  SimulationOptions o;
  std::string error;
  o.ts = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("ts = 0"), std::string::npos);
  o = SimulationOptions{};
  o.duration = -1.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("duration"), std::string::npos);
  RobotScenario s = p560_scenario();
  s.payload = 2.0;
  EXPECT_FALSE(s.IsValid(&error));
  EXPECT_NE(error.find("outside the estimate's range"), std::string::npos) << error;
}

}  // namespace
}  // namespace dyra
