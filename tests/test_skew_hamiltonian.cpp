#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "core/skew_hamiltonian.hpp"
#include "random_systems.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

Matrix random_hamiltonian(std::mt19937_64& rng, Index n, double scale) {
  std::normal_distribution<double> normal;
  Matrix a(n, n), g(n, n), q(n, n);
  for (auto* m : {&a, &g, &q})
    for (Index i = 0; i < m->size(); ++i) m->data()[i] = scale * normal(rng);
  g = (g + g.transpose()).eval();
  q = (q + q.transpose()).eval();
  Matrix h(2 * n, 2 * n);
  h << a, g, q, -a.transpose();
  return h;
}

using oracle::random_matrix;

std::vector<Complex> sorted(std::vector<Complex> v) {
  std::sort(v.begin(), v.end(),
            [](Complex x, Complex y) { return x.real() != y.real() ? x.real() < y.real() : x.imag() < y.imag(); });
  return v;
}

// The structured reduction against the oracle of a general eigensolver on the full 2n x 2n W, whose
// eigenvalues are the reduction's, each twice.
template <class Reduction>
void expect_eigenvalues_of(Reduction& reduction, const Matrix& w, const std::string& what) {
  const Index n = w.rows() / 2;
  reduction.resize(n);
  reduction.w11() = w.topLeftCorner(n, n);
  reduction.w12() = w.topRightCorner(n, n);
  reduction.w21() = w.bottomLeftCorner(n, n);
  ASSERT_TRUE(reduction.reduce()) << what;
  EXPECT_NEAR(reduction.scale(), w.norm(), 1e-14 * w.norm()) << what;
  Eigen::EigenSolver<Matrix> general(w, false);
  std::vector<Complex> twice(general.eigenvalues().data(), general.eigenvalues().data() + 2 * n);
  twice = sorted(twice);
  std::vector<Complex> once(reduction.eigenvalues().data(), reduction.eigenvalues().data() + n);
  once = sorted(once);
  for (Index i = 0; i < n; ++i) {
    // A double eigenvalue of W is ill-conditioned only up to its non-normality; the pair's nearer
    // member must match.
    const double err = std::min(std::abs(once[i] - twice[2 * i]), std::abs(once[i] - twice[2 * i + 1]));
    EXPECT_LE(err, 1e-9 * reduction.scale()) << what << ", eigenvalue " << once[i];
  }
}

Matrix random_skew_hamiltonian(std::mt19937_64& rng, Index n) {
  const Matrix w11 = random_matrix(rng, n), x = random_matrix(rng, n), y = random_matrix(rng, n);
  Matrix w(2 * n, 2 * n);
  w << w11, x - x.transpose(), y - y.transpose(), w11.transpose();
  return w;
}

TEST(SkewHamiltonianReduction, EigenvaluesMatchAGeneralSolverOnTheFullMatrix) {
  std::mt19937_64 rng(11);
  SkewHamiltonianReduction dynamic;
  BasicSkewHamiltonianReduction<8> fixed8;
  for (Index n : {1, 2, 3, 5, 8, 12, 24}) {
    for (int trial = 0; trial < 10; ++trial) {
      const std::string what = "n = " + std::to_string(n) + ", trial " + std::to_string(trial);
      // A general skew-Hamiltonian matrix, and the square of a Hamiltonian one (the certificates' W).
      const Matrix general = random_skew_hamiltonian(rng, n);
      const Matrix h = random_hamiltonian(rng, n, 1.0);
      Matrix squared = h * h;
      squared.topRightCorner(n, n) =
          (0.5 * (squared.topRightCorner(n, n) - squared.topRightCorner(n, n).transpose())).eval();
      squared.bottomLeftCorner(n, n) =
          (0.5 * (squared.bottomLeftCorner(n, n) - squared.bottomLeftCorner(n, n).transpose())).eval();
      squared.bottomRightCorner(n, n) = squared.topLeftCorner(n, n).transpose();
      expect_eigenvalues_of(dynamic, general, "general, " + what);
      expect_eigenvalues_of(dynamic, squared, "H^2, " + what);
      if (n == 8) {
        expect_eigenvalues_of(fixed8, general, "general, fixed size, " + what);
        expect_eigenvalues_of(fixed8, squared, "H^2, fixed size, " + what);
      }
    }
  }
}

TEST(SkewHamiltonianReduction, EigenvaluesAreTheSquaresOfAHamiltoniansEigenvalues) {
  // W = H^2 for a random Hamiltonian H: each mu appears twice among the squares of eig(H) (Eigen's
  // general solver on H itself), including the negative real mu of a pair near the imaginary axis.
  std::mt19937_64 rng(3);
  SkewHamiltonianReduction reduction;
  for (Index n : {1, 2, 3, 8, 12, 24}) {
    for (int trial = 0; trial < 10; ++trial) {
      Matrix h = random_hamiltonian(rng, n, 1.0);
      if (trial == 0) {
        // G(0, 0) = -Q(0, 0) = 25 dominates: H gets a pair near +-25j, mu near -625.
        h(0, n) += 25.0;
        h(n, 0) -= 25.0;
      }
      const Matrix w = h * h;
      reduction.resize(n);
      reduction.w11() = w.topLeftCorner(n, n);
      reduction.w12() = w.topRightCorner(n, n);
      reduction.w21() = w.bottomLeftCorner(n, n);
      ASSERT_TRUE(reduction.reduce());
      Eigen::EigenSolver<Matrix> general(h, false);
      std::vector<Complex> squares;
      for (Index i = 0; i < 2 * n; ++i) squares.push_back(general.eigenvalues()[i] * general.eigenvalues()[i]);
      squares = sorted(squares);
      std::vector<Complex> mu(reduction.eigenvalues().data(), reduction.eigenvalues().data() + n);
      mu = sorted(mu);
      for (Index i = 0; i < n; ++i) {
        // The squares pair up; the nearer of each adjacent pair must match mu.
        const double err = std::min(std::abs(mu[i] - squares[2 * i]), std::abs(mu[i] - squares[2 * i + 1]));
        EXPECT_LE(err, 1e-9 * reduction.scale()) << "n = " << n << ", trial " << trial << ", mu = " << mu[i];
      }
      if (trial == 0) EXPECT_LT(mu.front().real(), -400.0) << n;
    }
  }
}

TEST(SkewHamiltonianReduction, ReductionIsPvlFormAndOrthogonal) {
  std::mt19937_64 rng(8);
  const Index n = 7;
  const Matrix w = random_skew_hamiltonian(rng, n);
  SkewHamiltonianReduction reduction;
  reduction.resize(n);
  reduction.w11() = w.topLeftCorner(n, n);
  reduction.w12() = w.topRightCorner(n, n);
  reduction.w21() = w.bottomLeftCorner(n, n);
  ASSERT_TRUE(reduction.reduce());
  const double tol = 1e-13 * reduction.scale();
  EXPECT_LE(reduction.reduced_w21().norm(), tol);
  EXPECT_LE((reduction.reduced_w12() + reduction.reduced_w12().transpose()).norm(), tol);
  // An orthogonal similarity keeps ||W||_F and trace(W11) (= trace(W) / 2).
  const Matrix& w11 = reduction.reduced_w11();
  EXPECT_NEAR(std::sqrt(2.0 * w11.squaredNorm() + reduction.reduced_w12().squaredNorm()), w.norm(), 1e-12 * w.norm());
  EXPECT_NEAR(w11.trace(), w.topLeftCorner(n, n).trace(), 1e-12 * w.norm());
  for (Index j = 0; j < n; ++j)
    for (Index i = j + 2; i < n; ++i) EXPECT_EQ(w11(i, j), 0.0) << i << "," << j;
}

TEST(SkewHamiltonianReduction, ImaginaryPairBecomesANegativeRealEigenvalue) {
  Matrix h(2, 2);
  h << 0.0, 3.0, -3.0, 0.0;
  const Matrix w = h * h;
  BasicSkewHamiltonianReduction<Eigen::Dynamic> reduction;
  reduction.resize(1);
  reduction.w11() = w.topLeftCorner(1, 1);
  reduction.w12().setZero();
  reduction.w21().setZero();
  ASSERT_TRUE(reduction.reduce());
  EXPECT_NEAR(reduction.eigenvalues()[0].real(), -9.0, 1e-12);
  EXPECT_EQ(reduction.eigenvalues()[0].imag(), 0.0);
}

}  // namespace
}  // namespace dyra
