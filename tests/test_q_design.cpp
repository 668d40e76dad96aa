// Designing Q: the parameterization (stable by construction, its DC gains in closed form), the
// projection onto the certified set against a frequency-grid oracle, and the search (every
// candidate certified, the same Q for any thread count, never worse than K0, and as good as an
// exhaustive grid on a small problem).

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <numbers>

#include "dyra/io/robot_file.hpp"
#include "dyra/q_design.hpp"
#include "dyra/sampling.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

std::string source(const char* path) { return std::string(DYRA_SOURCE_DIR) + "/" + path; }

DualYoulaModel elbow_model() {
  return DualYoulaModel(make_manipulator_plant({}),
                        make_pd({Vector::Constant(2, 1000.0), Vector::Constant(2, 63.3), Vector::Zero(2)}));
}

RobotScenario elbow_scenario() {
  RobotScenario s;
  s.unloaded = load_robot_file(source("models/elbow.toml")).robot;
  s.estimate.loop = InnerLoop::kAID;
  s.estimate.model = load_robot_file(source("models/elbow_aid_estimate.toml")).robot;
  s.reference = load_trajectory_toml(source("models/elbow_trajectory.toml"), 2);
  s.x0 = Vector::Zero(4);
  s.x0.head(2) = s.reference.q0;
  return s;
}

// sigma_max(Q(jw)) from its modal form directly (A is diagonal here): an oracle independent of the
// H-infinity code. Its maximum over a grid is a lower bound of ||Q||_inf.
double grid_norm(const YoulaParameter& q) {
  const StateSpace& s = q.system;
  double best = 0.0;
  for (int k = 0; k <= 400; ++k) {
    const double w = k == 0 ? 0.0 : std::pow(10.0, -3.0 + 7.0 * (k - 1) / 399.0);
    ComplexMatrix g = s.D.cast<std::complex<double>>();
    for (Index x = 0; x < s.states(); ++x)
      g += s.C.col(x).cast<std::complex<double>>() * (1.0 / (std::complex<double>(0.0, w) - s.A(x, x))) *
           s.B.row(x).cast<std::complex<double>>();
    best = std::max(best, Eigen::JacobiSVD<ComplexMatrix>(g).singularValues()(0));
  }
  return best;
}

std::vector<double> random_theta(int dims, std::uint64_t sample) {
  RandomStream stream(7, sample, 3);
  std::vector<double> theta(static_cast<std::size_t>(dims));
  for (double& t : theta) t = 2.0 * stream.uniform() - 1.0;
  return theta;
}

TEST(QParameterization, EveryPointIsAStableFeedbackOnlyQWithItsClosedFormDcGain) {
  for (QStructure structure : {QStructure::kDecentralized, QStructure::kFull})
    for (int order : {0, 1, 3}) {
      QParameterization p;
      p.dof = 3;
      p.order = order;
      p.structure = structure;
      p.gain = 2.5;
      for (std::uint64_t i = 0; i < 20; ++i) {
        const std::vector<double> theta = random_theta(p.dimension(), i);
        const YoulaParameter q = p.build(theta.data());
        const StateSpace& s = q.system;
        ASSERT_EQ(s.inputs(), 15);
        ASSERT_EQ(s.outputs(), 3);
        if (s.states() > 0) EXPECT_EQ(s.B.rightCols(9).cwiseAbs().maxCoeff(), 0.0);  // Q_ff = 0
        EXPECT_EQ(s.D.rightCols(9).cwiseAbs().maxCoeff(), 0.0);
        for (Index x = 0; x < s.states(); ++x) {
          EXPECT_LE(-s.A(x, x), p.pole_max * (1 + 1e-12));
          EXPECT_GE(-s.A(x, x), p.pole_min * (1 - 1e-12));
        }
        // Q(0) = D - C A^-1 B; with B scaled by the poles, each term's DC gain is gain * theta.
        const Matrix dc = s.states() ? Matrix(s.D - s.C * s.A.inverse() * s.B) : s.D;
        if (structure == QStructure::kDecentralized) {
          const int per = 3 * order + 2;
          for (int j = 0; j < 3; ++j) {
            double pos = p.gain * theta[per * j + 3 * order], vel = p.gain * theta[per * j + 3 * order + 1];
            for (int k = 0; k < order; ++k) {
              pos += p.gain * theta[per * j + 3 * k + 1];
              vel += p.gain * theta[per * j + 3 * k + 2];
            }
            EXPECT_NEAR(dc(j, j), pos, 1e-12 * p.gain * (order + 1));
            EXPECT_NEAR(dc(j, 3 + j), vel, 1e-12 * p.gain * (order + 1));
            for (int c = 0; c < 6; ++c)
              if (c != j && c != 3 + j) EXPECT_EQ(dc(j, c), 0.0);  // joint j sees only its own residuals
          }
        }
      }
    }
}

TEST(QParameterization, ProjectionLandsOnTheCertifiedSet) {
  QParameterization p;
  p.dof = 2;
  p.order = 2;
  p.gain = 40.0;
  for (std::uint64_t i = 0; i < 30; ++i) {
    const std::vector<double> theta = random_theta(p.dimension(), 100 + i);
    const double gamma = 0.01 * (1 + static_cast<double>(i)), rho = 0.95;
    const ProjectedParameter q = project_onto_certified_set(p.build(theta.data()), gamma, rho);
    const double oracle = grid_norm(q.q);
    EXPECT_LE(oracle * gamma, rho * (1 + 1e-9)) << i;
    EXPECT_LE(q.loop_norm, rho * (1 + 1e-9)) << i;
    EXPECT_TRUE(testing::RelativeNear(q.q_norm, parameter_norm(q.q), 1e-12));
    EXPECT_LE(oracle, q.q_norm * (1 + 1e-9)) << i;  // the grid never beats the norm...
    EXPECT_GE(oracle, q.q_norm * (1 - 1e-2)) << i;  // ...and comes close to it
    if (q.scale < 1.0)
      EXPECT_TRUE(testing::RelativeNear(q.loop_norm, rho, 1e-8)) << i;
    else
      EXPECT_EQ(q.q_norm, q.raw_norm);
  }
}

QDesignOptions small_design() {
  QDesignOptions o;
  o.gamma = 0.0071657;  // the elbow's gamma_hat (README, Table C1 row AID)
  o.rho = 0.95;
  o.parameterization.order = 0;
  o.train_payloads = {0.0, 0.4};
  o.test_payloads = {0.2};
  o.budget = 60;
  o.starts = 2;
  o.simulation.duration = 1.0;
  return o;
}

TEST(QDesign, EveryCandidateIsStableAndCertifiedAndThreadsDoNotChangeTheQ) {
  const DualYoulaModel model = elbow_model();
  QDesignOptions o = small_design();
  o.parameterization.order = 1;
  int candidates = 0;
  o.on_candidate = [&](const YoulaParameter& q, double loop_norm) {
    ++candidates;
    std::string error;
    EXPECT_TRUE(q.IsValid(model, &error)) << error;  // sizes, finite, Hurwitz
    EXPECT_LE(loop_norm, o.rho * (1 + 1e-9));
    EXPECT_LE(grid_norm(q) * o.gamma, o.rho * (1 + 1e-9));
  };
  o.threads = 1;
  const QDesignSummary one = design_q(model, elbow_scenario(), o);
  EXPECT_EQ(candidates, o.budget);
  o.on_candidate = nullptr;
  o.threads = 2;
  const QDesignSummary two = design_q(model, elbow_scenario(), o);
  EXPECT_EQ(one.theta, two.theta);
  EXPECT_EQ(one.train_objective, two.train_objective);
  EXPECT_EQ(one.test_error_design, two.test_error_design);
  EXPECT_TRUE(one.certified);
  EXPECT_LE(one.max_candidate_loop_norm, o.rho * (1 + 1e-9));
  EXPECT_LE(one.train_objective, 1.0);  // the first start is K0 itself
  EXPECT_EQ(one.evaluations, o.budget);
  ASSERT_EQ(one.test.size(), 1u);
  EXPECT_EQ(one.test[0].payload, 0.2);
  EXPECT_TRUE(std::isnan(one.compare_improvement));
}

// The search against an exhaustive grid over the same box: a static decentralized Q on the elbow
// has 4 numbers; the design must reach the best of 5^4 grid points (the continuum holds better
// points than the grid, so a working search does at least as well).
TEST(QDesign, FindsAtLeastTheBestPointOfAnExhaustiveGrid) {
  const DualYoulaModel model = elbow_model();
  QDesignOptions o = small_design();
  o.budget = 400;
  o.starts = 2;
  o.parameterization.gain = 30.0;  // the box: static gains up to 30 (||Q||_inf up to 132 is allowed)
  const RobotScenario scenario = elbow_scenario();
  const QDesignSummary design = design_q(model, scenario, o);

  // The grid, through the same objective (a design with budget 1 from each grid point would be
  // slower; simulate directly).
  QParameterization p = o.parameterization;
  p.dof = 2;
  SimulationOptions sim = o.simulation;
  sim.record = false;
  SimulationWorkspace ws;
  auto error_at = [&](const StateSpace& k, double payload) {
    RobotScenario run = scenario;
    run.payload = payload;
    return simulate_robot(run, k, sim, ws);
  };
  std::vector<double> k0_error;
  const StateSpace k0 = implemented_controller(model, zero_parameter(model), false, sim.ts);
  for (double payload : o.train_payloads) k0_error.push_back(error_at(k0, payload).error_l2);
  double grid_best = 1.0;
  const int steps = 5;
  std::vector<double> theta(4);
  for (int a = 0; a < steps * steps * steps * steps; ++a) {
    for (int d = 0, rest = a; d < 4; ++d, rest /= steps)
      theta[static_cast<std::size_t>(d)] = -1.0 + 2.0 * (rest % steps) / (steps - 1);
    const ProjectedParameter q = project_onto_certified_set(p.build(theta.data()), o.gamma, o.rho);
    const StateSpace k = implemented_controller(model, q.q, false, sim.ts);
    double value = 0.0;
    for (std::size_t i = 0; i < o.train_payloads.size(); ++i) {
      const SimulationSummary s = error_at(k, o.train_payloads[i]);
      value += s.stable() ? s.error_l2 / k0_error[i] : kUnstablePenalty;
    }
    grid_best = std::min(grid_best, value / static_cast<double>(o.train_payloads.size()));
  }
  std::printf("grid best %.9f, design %.9f (%d evaluations)\n", grid_best, design.train_objective, design.evaluations);
  EXPECT_LT(grid_best, 1.0);  // the grid finds an improvement: the test has something to find
  EXPECT_LE(design.train_objective, grid_best * (1 + 1e-6)) << "grid " << grid_best;
}

TEST(QDesign, HeldOutPayloadsMustBeNewAndLoopNormsAtOrAboveOneMustBeAskedFor) {
  const DualYoulaModel model = elbow_model();
  QDesignOptions o = small_design();
  o.test_payloads = {0.4};
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("held-out"), std::string::npos) << error;
  EXPECT_THROW(design_q(model, elbow_scenario(), o), std::invalid_argument);
  o = small_design();
  o.rho = 1.5;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("uncertified"), std::string::npos) << error;
  o.allow_uncertified = true;
  EXPECT_TRUE(o.IsValid(&error)) << error;
}

}  // namespace
}  // namespace dyra
