#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <algorithm>
#include <random>

#include "dyra/core/sampling.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

constexpr int kDraws = 20000;

struct Moments {
  std::vector<double> top;  // sigma_max^(nm), uniform on [0, 1] for an exact sampler
  double frob = 0, frob_sq = 0, positive = 0, cross = 0, cross_sq = 0, entry_sq = 0, entry4 = 0, smax = 0, smax_sq = 0,
         smin = 0, smin_sq = 0;
};

template <typename Draw>
Moments collect(Index n, Index m, Draw draw) {
  Moments s;
  Matrix x(n, m);
  for (int k = 0; k < kDraws; ++k) {
    draw(k, x);
    Eigen::JacobiSVD<Matrix> svd(x);
    const double hi = svd.singularValues()(0), lo = svd.singularValues()(svd.singularValues().size() - 1);
    s.top.push_back(std::pow(hi, static_cast<double>(n * m)));
    const double f = x.squaredNorm();
    s.frob += f;
    s.frob_sq += f * f;
    s.positive += x(0, 0) > 0.0;
    if (n > 1 && m > 1) {
      s.cross += x(0, 0) * x(1, 1);
      s.cross_sq += std::pow(x(0, 0) * x(1, 1), 2);
    }
    s.entry_sq += x(0, 0) * x(0, 0);
    s.entry4 += std::pow(x(0, 0), 4);
    s.smax += hi;
    s.smax_sq += hi * hi;
    s.smin += lo;
    s.smin_sq += lo * lo;
  }
  return s;
}

double ks_statistic(std::vector<double> u) {
  std::sort(u.begin(), u.end());
  double d = 0.0;
  const double n = static_cast<double>(u.size());
  for (std::size_t i = 0; i < u.size(); ++i) d = std::max({d, (i + 1) / n - u[i], u[i] - i / n});
  return d;
}

// |mean - expected| within 4 standard errors.
::testing::AssertionResult MeanWithin(double sum, double sum_sq, double expected, const char* what) {
  const double mean = sum / kDraws;
  const double var = std::max(sum_sq / kDraws - mean * mean, 1e-300);
  const double se = std::sqrt(var / kDraws);
  if (std::abs(mean - expected) <= 4.0 * se) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << what << ": mean " << mean << ", expected " << expected << " +- " << 4 * se;
}

class SpectralBall : public ::testing::TestWithParam<std::pair<int, int>> {};

TEST_P(SpectralBall, IsExactlyUniform) {
  const auto [n, m] = GetParam();
  const UncertaintyStructure structure{{{"X", n, m}}};  // one block, for the statistics
  const DeltaSampler sampler(structure, 12345);
  SamplerWorkspace ws;
  const Moments s = collect(n, m, [&](int k, Matrix& x) {
    Matrix delta(structure.rows(), structure.cols());
    sampler.sample_unit(static_cast<std::uint64_t>(k), ws, delta);
    x = delta;
  });
  // KS critical value at level 0.001 is 1.95 / sqrt(N).
  EXPECT_LT(ks_statistic(s.top), 1.95 / std::sqrt(static_cast<double>(kDraws))) << n << "x" << m;
  const double nm1 = n + m + 1;
  EXPECT_TRUE(MeanWithin(s.frob, s.frob_sq, n * m / nm1, "E||Delta||_F^2"));
  EXPECT_TRUE(MeanWithin(s.positive, s.positive, 0.5, "P(Delta_11 > 0)"));
  EXPECT_TRUE(MeanWithin(s.entry_sq, s.entry4, 1.0 / nm1, "E Delta_11^2"));
  if (n > 1 && m > 1) EXPECT_TRUE(MeanWithin(s.cross, s.cross_sq, 0.0, "E Delta_11 Delta_22"));
  if (n == 2 && m == 2) {
    EXPECT_TRUE(MeanWithin(s.smax, s.smax_sq, 0.8, "E sigma_max"));
    EXPECT_TRUE(MeanWithin(s.smin, s.smin_sq, 0.3, "E sigma_min"));
  }
}

INSTANTIATE_TEST_SUITE_P(Shapes, SpectralBall,
                         ::testing::Values(std::pair{2, 2}, std::pair{2, 3}, std::pair{6, 6}, std::pair{3, 4}));

TEST(SpectralBall, ARadiusOnlySamplerFailsTheFrobeniusTest) {
  // The note's trap: direction from a Gaussian, radius U^(1/nm). It passes the KS test on sigma_max
  // but not E||Delta||_F^2, which is why both are checked above.
  const Index n = 3, m = 4;
  std::mt19937_64 rng(1);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform;
  const Moments s = collect(n, m, [&](int, Matrix& x) {
    for (Index i = 0; i < x.size(); ++i) x.data()[i] = normal(rng);
    x /= Eigen::JacobiSVD<Matrix>(x).singularValues()(0);
    x *= std::pow(uniform(rng), 1.0 / (n * m));
  });
  EXPECT_LT(ks_statistic(s.top), 1.95 / std::sqrt(static_cast<double>(kDraws)));
  EXPECT_FALSE(MeanWithin(s.frob, s.frob_sq, n * m / double(n + m + 1), "E||Delta||_F^2"));
}

TEST(DeltaSampler, IsBlockDiagonalScaledAndInsideTheBalls) {
  const UncertaintyStructure s = manipulator_uncertainty(6, 3, 4);
  const DeltaSampler sampler(s, 7);
  SamplerWorkspace ws;
  Matrix unit(s.rows(), s.cols()), scaled(s.rows(), s.cols());
  for (std::uint64_t i = 0; i < 200; ++i) {
    sampler.sample_unit(i, ws, unit);
    sampler.sample(i, {0.3438, 39.627}, ws, scaled);
    EXPECT_TRUE(unit.topRightCorner(6, 4).isZero(0.0));
    EXPECT_TRUE(unit.bottomLeftCorner(3, 6).isZero(0.0));
    const std::vector<double> norms = block_norms(s, scaled);
    EXPECT_LE(norms[0], 0.3438 * (1 + 1e-14));
    EXPECT_LE(norms[1], 39.627 * (1 + 1e-14));
    EXPECT_EQ(scaled.topLeftCorner(6, 6), Matrix(0.3438 * unit.topLeftCorner(6, 6)));
  }
}

TEST(DeltaSampler, SampleDependsOnlyOnSeedAndIndex) {
  const UncertaintyStructure s = manipulator_uncertainty(2, 2, 3);
  const DeltaSampler a(s, 11), b(s, 11), c(s, 12);
  SamplerWorkspace wa, wb;
  Matrix x(s.rows(), s.cols()), y(s.rows(), s.cols()), z(s.rows(), s.cols());
  // Different order and different workspace history give the same sample.
  for (std::uint64_t i : {5u, 1u, 3u}) a.sample_unit(i, wa, x);
  b.sample_unit(3, wb, y);
  EXPECT_EQ(x, y);
  c.sample_unit(3, wb, z);
  EXPECT_NE(x, z);
  a.sample_unit(4, wa, z);
  EXPECT_NE(x, z);
  // Indices beyond 32 bits are distinct streams too.
  a.sample_unit(3 + (std::uint64_t{1} << 32), wa, z);
  EXPECT_NE(x, z);
}

TEST(RandomStream, UniformsAreInTheOpenUnitInterval) {
  RandomStream stream(0, 0, 0);
  double lo = 1, hi = 0, sum = 0;
  for (int i = 0; i < 100000; ++i) {
    const double u = stream.uniform();
    lo = std::min(lo, u);
    hi = std::max(hi, u);
    sum += u;
  }
  EXPECT_GT(lo, 0.0);
  EXPECT_LT(hi, 1.0);
  EXPECT_NEAR(sum / 100000, 0.5, 4 * std::sqrt(1.0 / 12 / 100000));
}

}  // namespace
}  // namespace dyra
