#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <algorithm>
#include <limits>
#include <random>

#include "dyra/core/state_space.hpp"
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

TEST(StateSpace, MaxSingularValueSurvivesEntriesWhoseSquaresOverflowOrUnderflow) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  for (Index r : {1, 2, 3, 6})
    for (Index c : {2, 3, 5}) {
      Matrix m(r, c);
      for (Index i = 0; i < m.size(); ++i) m.data()[i] = normal(rng);
      const double unit = Eigen::JacobiSVD<Matrix>(m).singularValues()(0);
      for (double scale : {1e-200, 1e-160, 1e160, 1e200, 1e300}) {
        const Matrix scaled = m * scale;
        EXPECT_TRUE(testing::RelativeNear(max_singular_value(scaled), unit * scale, 1e-13)) << r << "x" << c << scale;
        const ComplexMatrix complex = scaled.cast<Complex>();
        ComplexMatrix gram;
        Eigen::SelfAdjointEigenSolver<ComplexMatrix> solver;
        EXPECT_TRUE(testing::RelativeNear(max_singular_value(complex, gram, solver), unit * scale, 1e-13));
      }
    }
  Matrix bad = Matrix::Ones(3, 3);
  bad(1, 1) = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(std::isinf(max_singular_value(bad)));
  bad(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(std::isnan(max_singular_value(bad)));
  EXPECT_EQ(max_singular_value(Matrix(Matrix::Zero(3, 3))), 0.0);
}

TEST(StateSpace, HurwitzFailureStatesTheRelativeBar) {
  Matrix a = Matrix::Zero(2, 2);
  a(0, 0) = -31.65;
  a(1, 1) = -1e14;
  double abscissa = 0.0;
  ASSERT_FALSE(is_hurwitz(a, 1e-10, &abscissa));
  const std::string message = hurwitz_failure(a, 1e-10, abscissa);
  EXPECT_NE(message.find("-31.65; expected < -1e-10 ||A||_F = -10000"), std::string::npos) << message;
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

namespace dyra {
namespace {

TEST(Balance, IsAnExactPowerOfTwoSimilarityThatEqualizesRowsAndColumns) {
  // A = T M T^-1 with T = diag(10^k) spreads the entries over 1e-8 .. 1e8; balancing undoes it up to
  // powers of 2 and leaves the eigenvalues where they were (to the accuracy of the balanced problem).
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  const Index n = 8;
  Matrix m(n, n);
  for (Index i = 0; i < m.size(); ++i) m.data()[i] = normal(rng);
  Vector t(n);
  for (Index i = 0; i < n; ++i) t[i] = std::pow(10.0, static_cast<double>(i) - 4.0);
  const Matrix a = t.asDiagonal() * m * t.cwiseInverse().asDiagonal();
  Matrix b = a;
  balance(b);
  // Exact: b = D^-1 a D with D a diagonal of powers of 2, recovered entry by entry.
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < n; ++j) {
      const double ratio = b(i, j) / a(i, j);
      int exponent = 0;
      EXPECT_EQ(std::frexp(ratio, &exponent), 0.5) << i << "," << j;
    }
  const auto spread = [](const Matrix& x) { return x.cwiseAbs().maxCoeff() / x.cwiseAbs().minCoeff(); };
  EXPECT_GT(spread(a), 1e12);
  EXPECT_LT(spread(b), 1e4);
  EigenvalueSolver ea, eb, em;
  ASSERT_TRUE(ea.compute(a) && eb.compute(b) && em.compute(m));
  const auto sorted = [](ComplexVector v) {
    std::sort(v.begin(), v.end(), [](Complex x, Complex y) {
      return x.real() < y.real() || (x.real() == y.real() && x.imag() < y.imag());
    });
    return v;
  };
  const ComplexVector exact = sorted(em.eigenvalues()), balanced = sorted(eb.eigenvalues()),
                      raw = sorted(ea.eigenvalues());
  const double balanced_error = (balanced - exact).cwiseAbs().maxCoeff(),
               raw_error = (raw - exact).cwiseAbs().maxCoeff();
  EXPECT_LT(balanced_error, 1e-12 * m.norm());
  EXPECT_LT(balanced_error, raw_error);
  Matrix zero = Matrix::Zero(3, 3);
  balance(zero);  // rows and columns without off-diagonal entries are left alone
  EXPECT_TRUE(zero.isZero(0.0));
}

TEST(EigenvalueSolver, SurvivesAMatrixEigensRealQrGivesUpOn) {
  // A stable closed loop of the elbow (Kp = 10 840, Kd = 142.5, one AID sample): Eigen's real QR
  // reports NoConvergence with its default iteration budget; it once made this sample "unstable".
  Matrix a(4, 4);
  a << 0, 0, 1, 0, 0, 0, 0, 1, -10461.909057776751, 2092.9514923239112, -138.22647801292757, 25.637571560890162,
      1065.889375130655, -11979.978468137975, 13.888221702262781, -159.18811219596788;
  Eigen::EigenSolver<Matrix> plain(a, false);
  EXPECT_NE(plain.info(), Eigen::Success) << "Eigen converges now; the fallback is still right, update this note";
  EigenvalueSolver robust(4);
  ASSERT_TRUE(robust.compute(a));
  EXPECT_GT(robust.attempts(), 1);
  Eigen::ComplexEigenSolver<ComplexMatrix> reference(a.cast<Complex>(), false);
  std::vector<double> got, want;
  for (Index i = 0; i < 4; ++i) got.push_back(robust.eigenvalues()[i].real() * 1e3 + robust.eigenvalues()[i].imag());
  for (Index i = 0; i < 4; ++i)
    want.push_back(reference.eigenvalues()[i].real() * 1e3 + reference.eigenvalues()[i].imag());
  std::sort(got.begin(), got.end());
  std::sort(want.begin(), want.end());
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(got[i], want[i], 1e-6 * std::abs(want[i]));
  EXPECT_LT(robust.eigenvalues().real().maxCoeff(), -60.0);
  EXPECT_TRUE(is_hurwitz(a, 1e-10));
}

}  // namespace
}  // namespace dyra
