#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core/hessenberg_eigenvalues.hpp"
#include "random_systems.hpp"

namespace dyra {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

using oracle::random_matrix;

Matrix random_orthogonal(std::mt19937_64& rng, Index n) {
  return Eigen::HouseholderQR<Matrix>(random_matrix(rng, n)).householderQ();
}

Matrix hessenberg_of(const Matrix& m) { return Eigen::HessenbergDecomposition<Matrix>(m).matrixH(); }

// The smallest singular value of H - lambda I over ||H||_F: lambda's backward error.
double backward_error(const Matrix& h, Complex lambda) {
  const ComplexMatrix shifted = h.cast<Complex>() - lambda * ComplexMatrix::Identity(h.rows(), h.cols());
  const Eigen::JacobiSVD<ComplexMatrix> svd(shifted);
  return svd.singularValues()(h.rows() - 1) / h.norm();
}

// Each computed eigenvalue matched with a distinct expected one, nearest first.
double worst_match(const ComplexVector& computed, std::vector<Complex> expected) {
  double worst = 0.0;
  for (Index i = 0; i < computed.size(); ++i) {
    auto nearest = std::min_element(expected.begin(), expected.end(), [&](Complex a, Complex b) {
      return std::abs(a - computed[i]) < std::abs(b - computed[i]);
    });
    worst = std::max(worst, std::abs(*nearest - computed[i]));
    expected.erase(nearest);
  }
  return worst;
}

// Complex pairs adjacent, positive imaginary part first, exact conjugates.
void expect_pairs_conjugate(const ComplexVector& values, const std::string& what) {
  for (Index i = 0; i < values.size(); ++i) {
    if (values[i].imag() == 0.0) continue;
    ASSERT_GT(values[i].imag(), 0.0) << what << ", eigenvalue " << i;
    ASSERT_LT(i + 1, values.size()) << what;
    EXPECT_EQ(values[i + 1], std::conj(values[i])) << what << ", eigenvalue " << i;
    ++i;
  }
}

ComplexVector eigenvalues_of(Matrix h, bool* ok = nullptr) {
  ComplexVector values;
  const bool converged = hessenberg_eigenvalues(h, values);
  if (ok) *ok = converged;
  EXPECT_TRUE(converged);
  return values;
}

TEST(HessenbergEigenvalues, NormalMatricesGiveTheirSpectrumToRounding) {
  // Q diag(real values, rotation-scaling blocks) Q^T is normal: every eigenvalue has condition 1, so
  // a backward-stable method must return each within a few n eps ||H||.
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> uniform(-3.0, 3.0);
  for (Index n : {1, 2, 3, 4, 5, 8, 10, 13, 24, 30, 50}) {
    for (int trial = 0; trial < 8; ++trial) {
      Matrix t = Matrix::Zero(n, n);
      std::vector<Complex> expected;
      for (Index i = 0; i < n;) {
        if (i + 1 < n && (trial + i) % 3 != 0) {
          const double re = uniform(rng), im = std::abs(uniform(rng)) + 0.1;
          t.block(i, i, 2, 2) << re, im, -im, re;
          expected.emplace_back(re, im);
          expected.emplace_back(re, -im);
          i += 2;
        } else {
          t(i, i) = uniform(rng);
          expected.emplace_back(t(i, i), 0.0);
          i += 1;
        }
      }
      const Matrix q = random_orthogonal(rng, n);
      const Matrix h = hessenberg_of(q * t * q.transpose());
      const ComplexVector values = eigenvalues_of(h);
      const std::string what = "n = " + std::to_string(n) + ", trial " + std::to_string(trial);
      ASSERT_EQ(values.size(), n) << what;
      EXPECT_LE(worst_match(values, expected), 20.0 * n * kEps * h.norm()) << what;
      expect_pairs_conjugate(values, what);
    }
  }
}

TEST(HessenbergEigenvalues, RandomMatricesMatchEigenAndAreBackwardStable) {
  std::mt19937_64 rng(4);
  for (Index n : {2, 3, 6, 8, 10, 17, 24, 30, 48}) {
    for (int trial = 0; trial < 6; ++trial) {
      const Matrix h = hessenberg_of(random_matrix(rng, n));
      const ComplexVector values = eigenvalues_of(h);
      const std::string what = "n = " + std::to_string(n) + ", trial " + std::to_string(trial);
      Eigen::EigenSolver<Matrix> oracle(h, false);
      const ComplexVector& reference = oracle.eigenvalues();
      EXPECT_LE(worst_match(values, {reference.data(), reference.data() + n}), 1e-9 * h.norm()) << what;
      // A complex SVD per eigenvalue: every one for the small sizes, a spread of five above.
      const Index step = n <= 17 ? 1 : n / 5;
      for (Index i = 0; i < n; i += step) EXPECT_LE(backward_error(h, values[i]), 10.0 * n * kEps) << what << ", " << i;
      expect_pairs_conjugate(values, what);
      // The trace is the sum of the eigenvalues.
      Complex sum = 0.0;
      for (Index i = 0; i < n; ++i) sum += values[i];
      EXPECT_NEAR(sum.real(), h.trace(), 100.0 * n * kEps * h.norm()) << what;
      EXPECT_NEAR(sum.imag(), 0.0, 100.0 * n * kEps * h.norm()) << what;
    }
  }
}

TEST(HessenbergEigenvalues, FixedSizeMatchesDynamicBitForBit) {
  std::mt19937_64 rng(9);
  Eigen::Matrix<double, 8, 8> fixed = hessenberg_of(random_matrix(rng, 8));
  Matrix dynamic = fixed;
  Eigen::Matrix<Complex, 8, 1> fixed_values;
  ComplexVector dynamic_values;
  ASSERT_TRUE(hessenberg_eigenvalues(fixed, fixed_values));
  ASSERT_TRUE(hessenberg_eigenvalues(dynamic, dynamic_values));
  for (Index i = 0; i < 8; ++i) EXPECT_EQ(fixed_values[i], dynamic_values[i]) << i;
}

TEST(HessenbergEigenvalues, CyclicShiftNeedsTheExceptionalShifts) {
  // The cyclic permutation: the standard shifts are 0 and the iteration stalls without the
  // exceptional ones. Eigenvalues: the n-th roots of unity.
  for (Index n : {3, 4, 5, 8, 12}) {
    Matrix h = Matrix::Zero(n, n);
    for (Index i = 1; i < n; ++i) h(i, i - 1) = 1.0;
    h(0, n - 1) = 1.0;
    std::vector<Complex> roots;
    for (Index k = 0; k < n; ++k) roots.push_back(std::polar(1.0, 2.0 * M_PI * k / n));
    const ComplexVector values = eigenvalues_of(h);
    EXPECT_LE(worst_match(values, roots), 1e-12) << n;
  }
}

TEST(HessenbergEigenvalues, KnownClosedForms) {
  // Companion matrix of (x - 1)(x - 2)(x - 3)(x - 4): x^4 - 10x^3 + 35x^2 - 50x + 24.
  Matrix companion = Matrix::Zero(4, 4);
  companion.row(0) << 10.0, -35.0, 50.0, -24.0;
  for (Index i = 1; i < 4; ++i) companion(i, i - 1) = 1.0;
  EXPECT_LE(worst_match(eigenvalues_of(companion), {1.0, 2.0, 3.0, 4.0}), 1e-10);
  // Tridiagonal Toeplitz [1 on the sub- and superdiagonal, 0 on the diagonal]: 2 cos(k pi / (n + 1)).
  const Index n = 9;
  Matrix toeplitz = Matrix::Zero(n, n);
  std::vector<Complex> cosines;
  for (Index i = 0; i + 1 < n; ++i) toeplitz(i + 1, i) = toeplitz(i, i + 1) = 1.0;
  for (Index k = 1; k <= n; ++k) cosines.emplace_back(2.0 * std::cos(k * M_PI / (n + 1)), 0.0);
  EXPECT_LE(worst_match(eigenvalues_of(toeplitz), cosines), 50.0 * kEps * n);
  // Already triangular, and split by exact zeros on the subdiagonal.
  Matrix split = Matrix::Zero(5, 5);
  split << 1, 2, 3, 4, 5,  //
      0, 2, 1, 0, 1,       //
      0, -4, 2, 1, 1,      //
      0, 0, 0, -7, 3,      //
      0, 0, 0, 0, 0.5;
  EXPECT_LE(worst_match(eigenvalues_of(split), {1.0, Complex(2, 2), Complex(2, -2), -7.0, 0.5}), 1e-14 * 8);
  EXPECT_LE(worst_match(eigenvalues_of(Matrix::Zero(6, 6)), std::vector<Complex>(6, 0.0)), 0.0);
}

TEST(HessenbergEigenvalues, ScalingByPowersOfTwoIsExactAndExtremeScalesAreAccurate) {
  // Every operation scales with H, so a power-of-two scaling (no underflow, no overflow) scales the
  // eigenvalues exactly. Far out in the exponent range the reflectors take the hypot path, which
  // rounds differently but must stay as accurate.
  std::mt19937_64 rng(17);
  const Index n = 10;
  const Matrix h = hessenberg_of(random_matrix(rng, n));
  const ComplexVector values = eigenvalues_of(h);
  for (int exponent : {200, -200}) {
    const double factor = std::ldexp(1.0, exponent);
    const ComplexVector scaled = eigenvalues_of(h * factor);
    for (Index i = 0; i < n; ++i) EXPECT_EQ(scaled[i], values[i] * factor) << exponent << ", " << i;
  }
  for (int exponent : {600, -600, 1000, -1000}) {
    const double factor = std::ldexp(1.0, exponent);
    const ComplexVector scaled = eigenvalues_of(h * factor);
    std::vector<Complex> expected;
    for (Index i = 0; i < n; ++i) expected.push_back(values[i] * factor);
    EXPECT_LE(worst_match(scaled, expected), 1e-12 * h.norm() * factor) << exponent;
  }
}

TEST(HessenbergEigenvalues, AnEntryThatIsNotFiniteIsAFailure) {
  ComplexVector values;
  for (Index n : {1, 2, 6}) {
    for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
      Matrix h = Matrix::Ones(n, n);
      h(n - 1, n - 1) = bad;
      EXPECT_FALSE(hessenberg_eigenvalues(h, values)) << n << " " << bad;
    }
  }
}

TEST(HessenbergEigenvalues, GradedAndDefectiveMatricesAreBackwardStable) {
  // Entries graded over 30 orders of magnitude, and a Jordan block (eigenvalue 2, defective, so
  // only the backward error is small): each eigenvalue is exact for a nearby matrix.
  const Index n = 12;
  Matrix graded(n, n);
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < n; ++j)
      graded(i, j) = i > j + 1 ? 0.0 : std::pow(10.0, -2.5 * (i + j) / 2.0) * (1 + i - j % 3);
  for (Index i = 0; i < n; ++i) EXPECT_LE(backward_error(graded, eigenvalues_of(graded)[i]), 10.0 * n * kEps) << i;
  Matrix jordan = 2.0 * Matrix::Identity(n, n);
  for (Index i = 0; i + 1 < n; ++i) jordan(i, i + 1) = 1.0;
  jordan(n - 1, 0) = 1e-12;  // nearly defective, not triangular: needs iteration
  jordan = hessenberg_of(jordan);
  const ComplexVector values = eigenvalues_of(jordan);
  for (Index i = 0; i < n; ++i) EXPECT_LE(backward_error(jordan, values[i]), 10.0 * n * kEps) << i;
}

TEST(HessenbergEigenvalues, TwoByTwoBlocksMatchTheQuadraticFormula) {
  std::mt19937_64 rng(2);
  std::normal_distribution<double> normal;
  auto expect_roots = [](double a, double b, double c, double d) {
    Complex rt1, rt2;
    hessenberg_detail::two_by_two_eigenvalues(a, b, c, d, rt1, rt2);
    const Complex half = 0.5 * (a - d), root = std::sqrt(half * half + b * c);
    const Complex x1 = 0.5 * (a + d) + root, x2 = 0.5 * (a + d) - root;
    const double scale = std::abs(a) + std::abs(b) + std::abs(c) + std::abs(d);
    const double err =
        std::min(std::max(std::abs(rt1 - x1), std::abs(rt2 - x2)), std::max(std::abs(rt1 - x2), std::abs(rt2 - x1)));
    EXPECT_LE(err, 1e-14 * scale) << a << " " << b << " " << c << " " << d;
    if (rt1.imag() != 0.0) {
      EXPECT_GT(rt1.imag(), 0.0);
      EXPECT_EQ(rt2, std::conj(rt1));
    }
  };
  for (int trial = 0; trial < 200; ++trial) expect_roots(normal(rng), normal(rng), normal(rng), normal(rng));
  expect_roots(1.0, 2.0, 0.0, 3.0);    // triangular
  expect_roots(1.0, 0.0, 2.0, 3.0);    // lower triangular
  expect_roots(1.0, 2.0, -3.0, 1.0);   // standardized complex block
  expect_roots(1.0, 1e-20, 1.0, 1.0);  // nearly equal real eigenvalues
  expect_roots(0.0, 1.0, -1.0, 0.0);   // +-i
}

}  // namespace
}  // namespace dyra
