#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dyra/io/config.hpp"
#include "dyra/search/refine.hpp"
#include "search_fixtures.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

using testing::elbow;
using testing::golden_maximum;
using testing::MatrixNear;
using testing::RelativeNear;
using testing::single_joint;

Matrix random_matrix(Index rows, Index cols, std::mt19937_64& rng, double scale = 1.0) {
  std::normal_distribution<double> normal(0.0, scale);
  Matrix m(rows, cols);
  for (Index i = 0; i < m.size(); ++i) m.data()[i] = normal(rng);
  return m;
}

TEST(BallParameterization, StaysInsideTheBallsAndInvertsOnIt) {
  std::mt19937_64 rng(3);
  for (auto [m, pr, pc] : {std::tuple<Index, Index, Index>{2, 2, 3}, {6, 3, 4}, {1, 1, 2}, {3, 2, 5}}) {
    const UncertaintyStructure s = manipulator_uncertainty(m, pr, pc);
    const UncertaintyBounds bounds{0.7, 40.0};
    BallParameterization p(s, bounds);
    ASSERT_EQ(p.size(), m * m + pr * pc);
    for (int trial = 0; trial < 20; ++trial) {
      const Vector y = random_matrix(p.size(), 1, rng, trial < 10 ? 0.5 : 5.0);
      Matrix delta(s.rows(), s.cols());
      p.to_delta(y.data(), delta);
      const std::vector<double> norms = block_norms(s, delta);
      EXPECT_LE(norms[0], bounds.alpha_M() * (1 + 1e-14));
      EXPECT_LE(norms[1], bounds.alpha_Psi() * (1 + 1e-14));
      check_block_diagonal(s, delta);
      // from_delta finds a preimage: Delta(from_delta(Delta)) = Delta.
      Vector back(p.size());
      p.from_delta(delta, back.data());
      Matrix again(s.rows(), s.cols());
      p.to_delta(back.data(), again);
      EXPECT_TRUE(MatrixNear(again, delta, 1e-12));
    }
    // The sphere itself has a finite preimage: Delta = alpha * (orthogonal part).
    Matrix boundary = Matrix::Zero(s.rows(), s.cols());
    boundary.topLeftCorner(m, m) = bounds.alpha_M() * Matrix::Identity(m, m);
    Vector y(p.size());
    p.from_delta(boundary, y.data());
    EXPECT_TRUE(y.allFinite());
    Matrix again(s.rows(), s.cols());
    p.to_delta(y.data(), again);
    EXPECT_TRUE(MatrixNear(again, boundary, 1e-14));
  }
}

TEST(BallParameterization, PullBackMatchesFiniteDifferences) {
  std::mt19937_64 rng(5);
  const UncertaintyStructure s = manipulator_uncertainty(3, 2, 4);
  BallParameterization p(s, {0.5, 20.0});
  for (int trial = 0; trial < 12; ++trial) {
    Vector y = random_matrix(p.size(), 1, rng, trial < 6 ? 0.8 : 2.0);
    if (trial == 11) {
      // Near-equal singular values: the divided differences switch to the midpoint derivative.
      Matrix block = 1.3 * Matrix::Identity(3, 3);
      block(0, 1) = 1e-7;
      Eigen::Map<Matrix>(y.data(), 3, 3) = block;
    }
    const Matrix weight = random_matrix(s.rows(), s.cols(), rng);
    auto phi = [&](const Vector& v) {
      Matrix delta(s.rows(), s.cols());
      p.to_delta(v.data(), delta);
      return (weight.cwiseProduct(delta)).sum();
    };
    Vector gradient(p.size());
    p.pull_back(y.data(), weight, gradient.data());
    Vector fd(p.size());
    for (Index i = 0; i < p.size(); ++i) {
      const double h = 1e-6 * (1.0 + std::abs(y[i]));
      Vector plus = y, minus = y;
      plus[i] += h;
      minus[i] -= h;
      fd[i] = (phi(plus) - phi(minus)) / (2 * h);
    }
    EXPECT_TRUE(MatrixNear(gradient, fd, 1e-7)) << "trial " << trial;
  }
}

// Central differences of an objective over the block entries of Delta.
template <typename Objective>
Matrix finite_difference_gradient(const UncertaintyStructure& s, const Matrix& delta, Objective f) {
  Matrix fd = Matrix::Zero(delta.rows(), delta.cols());
  auto visit = [&](Index r0, Index c0, Index rows, Index cols) {
    for (Index i = r0; i < r0 + rows; ++i) {
      for (Index j = c0; j < c0 + cols; ++j) {
        const double h = 1e-6 * std::max(1.0, std::abs(delta(i, j)));
        Matrix plus = delta, minus = delta;
        plus(i, j) += h;
        minus(i, j) -= h;
        fd(i, j) = (f(plus) - f(minus)) / (2 * h);
      }
    }
  };
  for (std::size_t k = 0; k < s.size(); ++k)
    visit(s.row_offset(k), s.col_offset(k), s.blocks[k].rows, s.blocks[k].cols);
  return fd;
}

void expect_gradients_match(const DualYoulaModel& model, const UncertaintyBounds& bounds, int samples) {
  HinfOptions tight;
  tight.tolerance = 1e-13;
  WorstCaseWorkspace ws(model, tight);
  const DeltaSampler sampler(model.uncertainty(), 9);
  for (int i = 0; i < samples; ++i) {
    Matrix delta(model.uncertainty().rows(), model.uncertainty().cols());
    sampler.sample(static_cast<std::uint64_t>(i), bounds, ws.sample.sampler, delta);
    Matrix gradient;
    const ObjectiveValue norm = hinf_objective(model, delta, ws, &gradient);
    ASSERT_TRUE(norm.stable);
    const Matrix fd = finite_difference_gradient(
        model.uncertainty(), delta, [&](const Matrix& d) { return hinf_objective(model, d, ws, nullptr).value; });
    EXPECT_TRUE(MatrixNear(gradient, fd, 1e-5)) << "norm gradient, sample " << i;

    const ObjectiveValue abscissa = abscissa_objective(model, delta, ws, &gradient);
    ASSERT_TRUE(abscissa.stable);
    const Matrix fd_abscissa = finite_difference_gradient(
        model.uncertainty(), delta, [&](const Matrix& d) { return abscissa_objective(model, d, ws, nullptr).value; });
    EXPECT_TRUE(MatrixNear(gradient, fd_abscissa, 1e-5)) << "abscissa gradient, sample " << i;
  }
}

TEST(Objectives, GradientsMatchCentralDifferences) {
  const Config aid = elbow("aid");
  expect_gradients_match(aid.make_model(), {0.5, 30.0}, 8);
  const Config filtered = elbow("aid_filtered");
  expect_gradients_match(filtered.make_model(), {0.4, 20.0}, 4);
  const Config p560 = load_config(std::string(DYRA_SOURCE_DIR) + "/configs/p560.toml");
  expect_gradients_match(p560.make_model(), p560.bounds, 3);
}

TEST(Objectives, GradientsWithFeedthroughMatchCentralDifferences) {
  GeneralizedPlant plant = make_manipulator_plant({});
  std::mt19937_64 rng(13);
  plant.D11 = 0.01 * random_matrix(plant.D11.rows(), plant.D11.cols(), rng);
  for (Index i = 0; i < 4; ++i)
    for (Index j = 0; j < plant.D31.cols(); ++j) plant.D31(i, j) = 1e-4 * random_matrix(1, 1, rng)(0, 0);
  DualYoulaModel model(plant, make_pd({Vector::Constant(2, 1000.0), Vector::Constant(2, 63.3), Vector::Zero(2)}));
  ASSERT_TRUE(model.has_feedthrough());
  expect_gradients_match(model, {0.3, 15.0}, 4);
}

TEST(Refine, SingleJointWorstNormEqualsTheOneDimensionalMaximum) {
  // alpha_Psi = 0 leaves one scalar delta_M in [-alpha, alpha]: the worst norm is a 1-D maximum.
  const DualYoulaModel model = single_joint(100.0, 20.0);
  const UncertaintyBounds bounds{0.6, 0.0};
  HinfOptions tight;
  tight.tolerance = 1e-13;
  SampleWorkspace ws(model, tight);
  auto norm = [&](double d) {
    Matrix delta = Matrix::Zero(model.uncertainty().rows(), model.uncertainty().cols());
    delta(0, 0) = d;
    return evaluate_sample(model, delta, ws).hinf.value;
  };
  // Coarse scan, then golden section around the best point (the norm is smooth in d here).
  double best = -1, at = 0;
  for (int i = 0; i <= 600; ++i) {
    const double d = -0.6 + 1.2 * i / 600.0;
    if (norm(d) > best) best = norm(d), at = d;
  }
  const double exact = golden_maximum(norm, std::max(-0.6, at - 0.002), std::min(0.6, at + 0.002));
  MonteCarloOptions mc;
  mc.samples = 200;
  RefineOptions options;
  options.starts = 3;
  options.random_starts = 1;
  const RefineSummary r = refine_worst_case(model, bounds, mc, options);
  ASSERT_EQ(r.status, RefineStatus::kFinite);
  EXPECT_TRUE(RelativeNear(r.gamma_lower, std::max(exact, best), 1e-6));
  EXPECT_GE(r.gamma_lower, r.gamma_mc);
}

TEST(Refine, LowerBoundBeatsSamplingAndItsWitnessReproducesIt) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> am(0.05, 0.6), ap(1.0, 40.0);
  for (int point = 0; point < 4; ++point) {
    const double alpha_m = am(rng), alpha_psi = ap(rng);
    const Config c = elbow(
        "aid", {fmt::format("uncertainty.alpha_M={}", alpha_m), fmt::format("uncertainty.alpha_Psi={}", alpha_psi)});
    const DualYoulaModel model = c.make_model();
    MonteCarloOptions mc = c.monte_carlo;
    mc.samples = 300;
    mc.seed = 100 + point;
    const RefineSummary r = refine_worst_case(model, c.bounds, mc, {});
    ASSERT_NE(r.status, RefineStatus::kNotRun);
    const std::vector<double> norms = block_norms(model.uncertainty(), r.delta);
    EXPECT_LE(norms[0], c.bounds.alpha_M() * (1 + 1e-12)) << "point " << point;
    EXPECT_LE(norms[1], c.bounds.alpha_Psi() * (1 + 1e-12)) << "point " << point;
    SampleWorkspace ws(model, c.monte_carlo.hinf);
    const SampleEvaluation e = evaluate_sample(model, r.delta, ws);
    if (r.destabilizing) {
      EXPECT_FALSE(e.stable) << "point " << point;
      EXPECT_TRUE(std::isinf(r.gamma_lower));
    } else {
      EXPECT_GE(r.gamma_lower, r.gamma_mc) << "point " << point;
      EXPECT_EQ(e.hinf.value, r.gamma_lower) << "point " << point;
      EXPECT_LT(r.max_real_part, 0.0);
    }
  }
}

TEST(Refine, FindsTheDestabilizingDeltaThatSamplingMisses) {
  // alpha_M = 0.9 > the elbow's margin 0.866 (see the margin test): 300 samples miss it.
  const Config c = elbow("aid", {"uncertainty.alpha_M=0.9", "uncertainty.alpha_Psi=0"});
  const DualYoulaModel model = c.make_model();
  MonteCarloOptions mc = c.monte_carlo;
  mc.samples = 300;
  const RefineSummary r = refine_worst_case(model, c.bounds, mc, {});
  EXPECT_EQ(r.monte_carlo.status, MonteCarloStatus::kFinite);
  EXPECT_TRUE(r.destabilizing);
  EXPECT_GT(r.max_real_part, 0.0);
  SampleWorkspace ws(model, {});
  EXPECT_FALSE(check_sample(model, r.delta, ws).stable);
  EXPECT_LE(block_norms(model.uncertainty(), r.delta)[0], 0.9 * (1 + 1e-12));
}

TEST(Refine, ResultsDoNotDependOnTheThreadCount) {
  const Config c = elbow("aid", {"uncertainty.alpha_M=0.5", "uncertainty.alpha_Psi=25"});
  const DualYoulaModel model = c.make_model();
  MonteCarloOptions mc = c.monte_carlo;
  mc.samples = 500;
  RefineOptions o;
  o.threads = 1;
  const RefineSummary one = refine_worst_case(model, c.bounds, mc, o);
  o.threads = 3;
  const RefineSummary three = refine_worst_case(model, c.bounds, mc, o);
  EXPECT_EQ(one.gamma_lower, three.gamma_lower);
  EXPECT_EQ(one.max_real_part, three.max_real_part);
  EXPECT_EQ(one.evaluations, three.evaluations);
  EXPECT_TRUE(MatrixNear(one.delta, three.delta, 0.0));
}

}  // namespace
}  // namespace dyra
