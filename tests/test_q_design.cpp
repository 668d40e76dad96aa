// Designing Q: the parameterization (stable by construction, its DC gains in closed form), the
// projection onto the certified set against a frequency-grid oracle, and the search (every
// candidate certified, the same Q for any thread count, never worse than K0, and as good as an
// exhaustive grid on a small problem).

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <numbers>

#include "dyra/core/sampling.hpp"
#include "dyra/io/robot_file.hpp"
#include "dyra/robot/q_design.hpp"
#include "elbow_fixture.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

using testing::elbow_model;
using testing::elbow_scenario;
using testing::source_file;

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

ComplexMatrix response(const YoulaParameter& q, double w) {
  const StateSpace& s = q.system;
  const ComplexMatrix a = s.A.cast<std::complex<double>>();
  const ComplexMatrix jw = std::complex<double>(0.0, w) * ComplexMatrix::Identity(s.states(), s.states());
  if (s.states() == 0) return s.D.cast<std::complex<double>>();
  return s.C.cast<std::complex<double>>() * (jw - a).inverse() * s.B.cast<std::complex<double>>() +
         s.D.cast<std::complex<double>>();
}

TEST(QParameterization, ScalingTheGainsScalesTheTransferFunction) {
  for (QStructure structure : {QStructure::kDecentralized, QStructure::kFull}) {
    QParameterization p;
    p.dof = 2;
    p.order = 2;
    p.structure = structure;
    std::vector<double> theta = random_theta(p.dimension(), 55);
    for (double& t : theta) t *= 0.9;
    const YoulaParameter q = p.build(theta.data());
    p.scale_gains(theta, 0.37);
    const YoulaParameter scaled = p.build(theta.data());
    for (double w : {0.0, 0.3, 4.0, 150.0})
      EXPECT_LE((response(scaled, w) - 0.37 * response(q, w)).norm(), 1e-12 * response(q, w).norm()) << w;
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

// A network design: every number of the loop certified (gamma_Q gamma <= rho from the weights), the
// same network for 1 and 2 threads, never worse than K0 on the training cases (its first point is
// K0: output weights 0), and its held-out error is what a plain simulation of the network gives.
TEST(QDesign, ANetworkDesignIsCertifiedDeterministicAndReproducible) {
  const DualYoulaModel model = elbow_model();
  QDesignOptions o = small_design();
  o.family = DesignFamily::kNetwork;
  o.network.hidden = 2;
  o.budget = 80;
  o.starts = 1;
  o.threads = 1;
  const QDesignSummary one = design_q(model, elbow_scenario(), o);
  o.threads = 2;
  const QDesignSummary two = design_q(model, elbow_scenario(), o);
  ASSERT_TRUE(one.network.has_value());
  EXPECT_EQ(one.theta, two.theta);
  EXPECT_EQ(one.test_error_design, two.test_error_design);
  EXPECT_EQ(one.dimension, 2 * 10 + 2 + 2 * 2);  // every row of r moves under K0 on the elbow's task
  const NetworkGainBound bound = network_gain_bound(*one.network);
  EXPECT_TRUE(testing::RelativeNear(bound.gain, one.q_norm, 1e-12));
  EXPECT_LE(bound.gain * o.gamma, o.rho);
  EXPECT_TRUE(one.certified);
  EXPECT_LE(one.max_candidate_loop_norm, o.rho);
  EXPECT_LE(one.train_objective, 1.0 + 1e-6);
  EXPECT_LT(one.train_objective, 0.99);  // it found something better than K0
  RobotScenario test = elbow_scenario();
  test.payload = 0.2;
  SimulationOptions sim = o.simulation;
  sim.continuous_controller = true;
  sim.record = false;
  NetworkOperator q(*one.network);
  SimulationWorkspace ws;
  const SimulationSummary s = simulate_robot_continuous_q(test, central_system(model), q, sim, ws);
  EXPECT_EQ(s.error_l2, one.test_error_design);
}

// A Pareto sweep's warm start: the next rho starts from the design before it, whose Q it rebuilds
// exactly, so the larger set's design is never worse on the training cases.
TEST(QDesign, AWarmStartAtALargerRhoRebuildsThePreviousDesign) {
  const DualYoulaModel model = elbow_model();
  QDesignOptions o = small_design();
  o.parameterization.order = 1;
  o.rho = 0.05;
  const QDesignSummary small = design_q(model, elbow_scenario(), o);
  o.rho = 0.5;
  o.budget = 2;
  o.starts = 2;  // Q = 0, then the warm start alone
  o.warm_start = warm_start_for(small, o);
  std::vector<YoulaParameter> candidates;
  o.on_candidate = [&](const YoulaParameter& q, double) { candidates.push_back(q); };
  const QDesignSummary large = design_q(model, elbow_scenario(), o);
  ASSERT_EQ(candidates.size(), 2u);
  for (double w : {0.0, 1.0, 30.0})
    EXPECT_LE((response(candidates[1], w) - response(small.q, w)).norm(), 1e-12 * response(small.q, w).norm()) << w;
  EXPECT_EQ(large.train_objective, small.train_objective);
}

// The sweep is the loop a user would write: each design is design_q's, warm-started from the one
// before, and the chosen one is the certified design with the lowest training objective.
// Two rho, the second larger: order 1, 20 evaluations each.
QDesignSweepOptions small_sweep() {
  QDesignSweepOptions sweep;
  sweep.design = small_design();
  sweep.design.parameterization.order = 1;
  sweep.design.budget = 20;
  sweep.rho = {0.05, 0.5};
  return sweep;
}

TEST(QDesign, ASweepIsTheWarmStartedDesignsAndChoosesTheBestCertifiedOne) {
  const DualYoulaModel model = elbow_model();
  QDesignSweepOptions sweep = small_sweep();
  std::vector<std::size_t> reported;
  sweep.progress = [&](std::size_t k, int, int, double) {
    if (reported.empty() || reported.back() != k) reported.push_back(k);
  };
  const QDesignSweepSummary s = design_q_sweep(model, elbow_scenario(), sweep);
  ASSERT_EQ(s.designs.size(), 2u);
  EXPECT_TRUE(s.complete);
  EXPECT_EQ(reported, (std::vector<std::size_t>{0, 1}));

  QDesignOptions o = sweep.design;
  o.rho = 0.05;
  const QDesignSummary first = design_q(model, elbow_scenario(), o);
  o.rho = 0.5;
  o.warm_start = warm_start_for(first, o);
  const QDesignSummary second = design_q(model, elbow_scenario(), o);
  EXPECT_EQ(s.designs[0].theta, first.theta);
  EXPECT_EQ(s.designs[1].theta, second.theta);
  EXPECT_LE(s.designs[1].train_objective, s.designs[0].train_objective);
  ASSERT_TRUE(s.designs[0].certified && s.designs[1].certified);
  ASSERT_TRUE(s.chosen.has_value());
  EXPECT_EQ(*s.chosen, s.designs[1].train_objective < s.designs[0].train_objective ? 1u : 0u);

  sweep.rho.clear();
  EXPECT_THROW(design_q_sweep(model, elbow_scenario(), sweep), std::invalid_argument);
  sweep.rho = {0.5, 1.5};  // a loop norm >= 1 only with allow_uncertified
  std::string error;
  EXPECT_FALSE(sweep.IsValid(&error));
  EXPECT_NE(error.find("rho = 1.5"), std::string::npos) << error;
}

// Resuming by replay: the recorded evaluations of an interrupted sweep, given back, take the place of
// their simulations (a changed value changes the result), and the search then continues to the
// uninterrupted sweep's designs exactly; a record the search does not ask for again is refused.
TEST(QDesign, AReplayOfRecordedEvaluationsResumesASweepExactly) {
  const DualYoulaModel model = elbow_model();
  QDesignSweepOptions sweep = small_sweep();
  sweep.design.threads = 1;
  std::vector<std::vector<RecordedEvaluation>> recorded;
  sweep.on_evaluation = [&](std::size_t k, int evaluation, const RecordedEvaluation& e) {
    if (recorded.size() <= k) recorded.resize(k + 1);
    recorded[k].push_back(e);
    EXPECT_EQ(evaluation, static_cast<int>(recorded[k].size()));
  };
  const QDesignSweepSummary full = design_q_sweep(model, elbow_scenario(), sweep);
  ASSERT_EQ(recorded.size(), 2u);
  ASSERT_EQ(static_cast<int>(recorded[0].size()), full.designs[0].evaluations);
  ASSERT_EQ(static_cast<int>(recorded[1].size()), full.designs[1].evaluations);
  ASSERT_GT(recorded[1].size(), 7u);

  std::vector<std::vector<RecordedEvaluation>> cut = {recorded[0], {recorded[1].begin(), recorded[1].begin() + 7}};
  std::vector<int> reported;  // a resumed sweep reports only what it computes
  sweep.on_evaluation = [&](std::size_t k, int evaluation, const RecordedEvaluation& e) {
    EXPECT_EQ(k, 1u);
    reported.push_back(evaluation);
    EXPECT_EQ(e.theta, recorded[k][static_cast<std::size_t>(evaluation - 1)].theta);
  };
  sweep.replay = &cut;
  sweep.design.threads = 2;
  const QDesignSweepSummary resumed = design_q_sweep(model, elbow_scenario(), sweep);
  ASSERT_EQ(resumed.designs.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(resumed.designs[k].theta, full.designs[k].theta) << k;
    EXPECT_EQ(resumed.designs[k].train_objective, full.designs[k].train_objective) << k;
    EXPECT_EQ(resumed.designs[k].test_error_design, full.designs[k].test_error_design) << k;
    EXPECT_EQ(resumed.designs[k].evaluations, full.designs[k].evaluations) << k;
  }
  EXPECT_EQ(resumed.chosen, full.chosen);
  ASSERT_EQ(reported.size(), recorded[1].size() - 7);
  EXPECT_EQ(reported.front(), 8);
  sweep.on_evaluation = nullptr;

  cut[1].back().value = 0.0;  // below any training error: the design becomes this point
  const QDesignSweepSummary changed = design_q_sweep(model, elbow_scenario(), sweep);
  EXPECT_EQ(changed.designs[1].train_objective, 0.0);
  EXPECT_EQ(changed.designs[1].theta, cut[1].back().theta);

  cut[1][3].theta[0] += 0.25;
  try {
    design_q_sweep(model, elbow_scenario(), sweep);
    ADD_FAILURE() << "a replay the search does not follow was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("evaluation 4 asks for another point"), std::string::npos) << e.what();
  }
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
  const int steps = 5;  // 625 points; a 3-step grid's best is K0 itself (theta = 0): nothing to find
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
  EXPECT_NE(error.find("held-out cases must be new"), std::string::npos) << error;
  EXPECT_THROW(design_q(model, elbow_scenario(), o), std::invalid_argument);
  o = small_design();
  o.rho = 1.5;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("uncertified"), std::string::npos) << error;
  o.allow_uncertified = true;
  EXPECT_TRUE(o.IsValid(&error)) << error;
}

// The closed form of the PFL loop: with the exact inverse dynamics S = 0, so the residual r does not
// depend on Q (youla_controller.hpp) and the sampled error is affine in Q, e(D) = e0 + sum_j D_j phi_j
// for a static Q = D. The l2 objective is then a least-squares problem, solved here by its normal
// equations from simulated basis responses; the derivative-free search must find the same optimum
// (no norm limit binds: gamma is tiny).
TEST(QDesign, UnderPerfectLinearizationTheSearchFindsTheLeastSquaresOptimum) {
  const DualYoulaModel model = elbow_model();
  RobotScenario pfl = elbow_scenario();
  pfl.estimate = Estimate{};
  pfl.estimate.loop = InnerLoop::kPFL;
  QDesignOptions o = small_design();
  o.train_payloads = {0.0};
  o.test_payloads = {0.3};
  o.gamma = 1e-6;
  o.starts = 1;
  o.budget = 400;

  SimulationOptions sim = o.simulation;
  SimulationWorkspace ws;
  const int n = 2;
  auto error_series = [&](const Matrix& d) {
    YoulaParameter q = zero_parameter(model);
    q.system.D.leftCols(2 * n) = d;
    const SimulationSummary s = simulate_robot(pfl, implemented_controller(model, q, false, sim.ts), sim, ws);
    EXPECT_TRUE(s.stable());
    return Matrix(s.series.middleCols(1 + 3 * n, n));
  };
  const Matrix e0 = error_series(Matrix::Zero(n, 2 * n));
  const Index samples = e0.rows();
  Vector w = Vector::Constant(samples, sim.ts);  // the trapezoidal rule of error_l2
  w(0) = w(samples - 1) = sim.ts / 2;
  auto flat = [&](const Matrix& e) {
    Vector v(samples * n);
    for (Index k = 0; k < samples; ++k)
      for (Index i = 0; i < n; ++i) v(k * n + i) = std::sqrt(w(k)) * e(k, i);
    return v;
  };
  // The basis: one unit gain per decentralized entry (position and velocity residual of each joint).
  Matrix phi(samples * n, 2 * n);
  for (int j = 0; j < n; ++j)
    for (int c = 0; c < 2; ++c) {
      Matrix d = Matrix::Zero(n, 2 * n);
      d(j, c * n + j) = 1.0;
      phi.col(2 * j + c) = flat(error_series(d)) - flat(e0);
    }
  const Vector f0 = flat(e0);
  const Vector best = (phi.transpose() * phi).ldlt().solve(-phi.transpose() * f0);
  const double optimum = (f0 + phi * best).norm() / f0.norm();
  ASSERT_LT(optimum, 0.99);  // Q can help: the test has something to find

  o.parameterization.gain = 2.0 * best.cwiseAbs().maxCoeff();  // the optimum lies inside the box
  const QDesignSummary design = design_q(model, pfl, o);
  std::printf("least squares %.9f, search %.9f (%d evaluations)\n", optimum, design.train_objective,
              design.evaluations);
  EXPECT_GE(design.train_objective, optimum * (1 - 1e-4));  // no better than the optimum (affine to rtol)
  EXPECT_LE(design.train_objective, optimum * (1 + 1e-3));  // and finds it
  for (int j = 0; j < n; ++j)
    for (int c = 0; c < 2; ++c)
      EXPECT_NEAR(design.q.system.D(j, c * n + j), best(2 * j + c), 2e-2 * best.cwiseAbs().maxCoeff()) << j << c;
}

// Trajectories as cases: the elbow trained on one task and tested on another; a test trajectory
// equal to a training one (at the same payload) is not held out.
TEST(QDesign, HeldOutTrajectoriesAreSimulatedFromTheirOwnStart) {
  const DualYoulaModel model = elbow_model();
  QDesignOptions o = small_design();
  o.train_payloads = o.test_payloads = {0.0};
  o.train_trajectories = {load_trajectory_toml(source_file("models/elbow_trajectory.toml"), 2)};
  o.test_trajectories = {load_trajectory_toml(source_file("models/elbow_trajectory_c.toml"), 2),
                         load_trajectory_toml(source_file("models/elbow_trajectory_d.toml"), 2)};
  o.budget = 30;
  const QDesignSummary d = design_q(model, elbow_scenario(), o);
  ASSERT_EQ(d.test.size(), 2u);
  EXPECT_EQ(d.test[0].trajectory, 0);
  EXPECT_EQ(d.test[1].trajectory, 1);
  // K0 on the held-out task c, simulated directly from that task's start.
  RobotScenario c = elbow_scenario();
  c.reference = o.test_trajectories[0];
  c.x0.setZero();
  c.x0.head(2) = c.reference.q0;
  SimulationOptions sim = o.simulation;
  sim.record = false;
  SimulationWorkspace ws;
  const double k0 =
      simulate_robot(c, implemented_controller(model, zero_parameter(model), false, sim.ts), sim, ws).error_l2;
  EXPECT_EQ(d.test[0].error_q0, k0);
  EXPECT_NE(d.test[0].error_q0, d.test[1].error_q0);

  o.test_trajectories.push_back(o.train_trajectories[0]);
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("held-out cases must be new"), std::string::npos) << error;
  o.test_trajectories.clear();
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("both training and test trajectories"), std::string::npos) << error;
}

}  // namespace
}  // namespace dyra
