#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <random>

#include "dyra/state_space.hpp"
#include "oracles.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

TEST(StateSpace, ValidateNamesTheMismatch) {
  try {
    StateSpace(Matrix::Zero(3, 3), Matrix::Zero(2, 1), Matrix::Zero(1, 3), Matrix::Zero(1, 1));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected 3x1, got 2x1"), std::string::npos) << e.what();
  }
}

TEST(StateSpace, HessenbergFrequencyResponseMatchesDenseSolve) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> normal;
  for (Index n : {1, 2, 5, 17, 40}) {
    Matrix a(n, n), b(n, 3), c(4, n), d(4, 3);
    for (auto* m : {&a, &b, &c, &d})
      for (Index i = 0; i < m->size(); ++i) m->data()[i] = normal(rng);
    const StateSpace sys(a, b, c, d);
    FrequencyResponse response(sys);
    ComplexMatrix g;
    for (double w : {0.0, 0.01, 0.7, 3.0, 50.0, 1e4}) {
      ASSERT_TRUE(response.evaluate(w, g));
      EXPECT_TRUE(testing::MatrixNear(g, oracle::transfer(sys, Complex(0.0, w)), 1e-10))
          << "n = " << n << ", w = " << w;
    }
  }
}

TEST(StateSpace, PoleOnTheAxisIsReported) {
  Matrix a(2, 2);
  a << 0.0, 2.0, -2.0, 0.0;  // poles at +-2j
  const StateSpace sys(a, Matrix::Identity(2, 1), Matrix::Identity(1, 2), Matrix::Zero(1, 1));
  FrequencyResponse response(sys);
  EXPECT_TRUE(std::isinf(response.max_singular_value(2.0)));
  EXPECT_TRUE(std::isfinite(response.max_singular_value(1.0)));
}

TEST(StateSpace, MaxSingularValueMatchesSvd) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  for (Index r : {1, 2, 3, 10})
    for (Index c : {1, 2, 3, 4}) {
      ComplexMatrix m(r, c);
      for (Index i = 0; i < m.size(); ++i) m.data()[i] = Complex(normal(rng), normal(rng));
      Eigen::JacobiSVD<ComplexMatrix> svd(m);
      EXPECT_TRUE(testing::RelativeNear(max_singular_value(m), svd.singularValues()(0), 1e-13));
    }
}

TEST(StateSpace, HurwitzMarginIsRelative) {
  Matrix a = Matrix::Zero(2, 2);
  a(0, 0) = -1e-13;
  a(1, 1) = -1000.0;
  double abscissa = 0.0;
  EXPECT_FALSE(is_hurwitz(a, 1e-10, &abscissa));  // -1e-13 is within rounding of the axis at this scale
  EXPECT_DOUBLE_EQ(abscissa, -1e-13);
  a(0, 0) = -1e-3;
  EXPECT_TRUE(is_hurwitz(a, 1e-10));
}

}  // namespace
}  // namespace dyra
