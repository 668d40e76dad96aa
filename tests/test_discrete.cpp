// Discrete-time systems: ZOH against the closed form of the double integrator, the Cayley map's
// frequency response, and the discrete H-infinity norm against a dense sweep of the unit circle.

#include <gtest/gtest.h>

#include <random>

#include "dyra/core/discrete.hpp"
#include "oracles.hpp"
#include "random_systems.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

using testing::MatrixNear;

TEST(Discrete, ZohOfTheDoubleIntegratorIsTheClosedForm) {
  const double ts = 0.005;
  StateSpace di(Matrix::Zero(2, 2), Matrix::Zero(2, 1), Matrix::Identity(2, 2), Matrix::Zero(2, 1));
  di.A(0, 1) = 1.0;
  di.B(1, 0) = 1.0;
  const StateSpace d = zoh_discretize(di, ts);
  Matrix phi(2, 2), gamma(2, 1);
  phi << 1, ts, 0, 1;
  gamma << ts * ts / 2, ts;
  EXPECT_TRUE(MatrixNear(d.A, phi, 1e-15));
  EXPECT_TRUE(MatrixNear(d.B, gamma, 1e-15));
  EXPECT_THROW(zoh_discretize(di, 0.0), std::invalid_argument);
}

TEST(Discrete, ZohOfAStableSystemKeepsItsDcGain) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    const StateSpace c = oracle::random_stable_system(rng, 5, 2, 3, true);
    const StateSpace d = zoh_discretize(c, 0.01);
    const ComplexMatrix dc_c = oracle::transfer(c, Complex(0, 0));
    const ComplexMatrix dc_d = oracle::transfer(d, Complex(1, 0));  // z = 1
    EXPECT_TRUE(MatrixNear(dc_d, dc_c, 1e-9));
    EXPECT_TRUE(is_schur_stable(d.A));
  }
}

TEST(Discrete, CayleyMapKeepsTheFrequencyResponse) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 10; ++trial) {
    const StateSpace d = zoh_discretize(oracle::random_stable_system(rng, 6, 2, 2, true), 0.05);
    const StateSpace c = cayley_to_continuous(d);
    for (double w : {0.0, 0.1, 1.0, 7.0, 100.0}) {
      const Complex z = (1.0 + Complex(0, w)) / (1.0 - Complex(0, w));
      EXPECT_TRUE(MatrixNear(oracle::transfer(c, Complex(0, w)), oracle::transfer(d, z), 1e-10));
    }
  }
}

TEST(Discrete, NormEqualsTheUnitCircleMaximum) {
  std::mt19937_64 rng(9);
  for (int trial = 0; trial < 10; ++trial) {
    const StateSpace d = zoh_discretize(oracle::random_stable_system(rng, 4, 2, 2, trial % 2 == 0), 0.1);
    const HinfSummary s = discrete_hinf_norm(d);
    ASSERT_EQ(s.status, HinfStatus::kStable);
    // A dense sweep of [0, pi], then two finer sweeps around its best point.
    auto gain = [&](double theta) {
      return max_singular_value(ComplexMatrix(oracle::transfer(d, std::polar(1.0, theta))));
    };
    double best = 0.0, at = 0.0, width = M_PI;
    for (int round = 0; round < 3; ++round) {
      const double lo = std::max(0.0, at - width), hi = std::min(M_PI, at + width);
      for (int k = 0; k <= 20000; ++k) {
        const double theta = lo + (hi - lo) * k / 20000.0;
        const double g = gain(theta);
        if (g > best) best = g, at = theta;
      }
      width = 2 * (hi - lo) / 20000.0;
    }
    EXPECT_GE(s.value * (1 + 1e-8), best);
    EXPECT_LE(s.value, best * (1 + 1e-8));
  }
  StateSpace unstable(Matrix::Constant(1, 1, 1.01), Matrix::Ones(1, 1), Matrix::Ones(1, 1), Matrix::Zero(1, 1));
  EXPECT_EQ(discrete_hinf_norm(unstable).status, HinfStatus::kUnstable);
}

}  // namespace
}  // namespace dyra
