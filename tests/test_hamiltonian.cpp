#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "dyra/hamiltonian.hpp"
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

std::vector<Complex> sorted(std::vector<Complex> v) {
  std::sort(v.begin(), v.end(),
            [](Complex x, Complex y) { return x.real() != y.real() ? x.real() < y.real() : x.imag() < y.imag(); });
  return v;
}

TEST(SquareReducedHamiltonian, SquaredEigenvaluesMatchAGeneralSolver) {
  std::mt19937_64 rng(3);
  SquareReducedHamiltonian solver;
  for (Index n : {1, 2, 3, 8, 12, 24}) {
    for (int trial = 0; trial < 10; ++trial) {
      const Matrix h = random_hamiltonian(rng, n, 1.0);
      ASSERT_TRUE(solver.compute(h));
      ASSERT_EQ(solver.squared_eigenvalues().size(), n);
      // Each mu appears twice among the squares of eig(H); compare with every other one.
      Eigen::EigenSolver<Matrix> general(h, false);
      std::vector<Complex> squares;
      for (Index i = 0; i < 2 * n; ++i) squares.push_back(general.eigenvalues()[i] * general.eigenvalues()[i]);
      squares = sorted(squares);
      std::vector<Complex> mu(solver.squared_eigenvalues().data(), solver.squared_eigenvalues().data() + n);
      mu = sorted(mu);
      const double scale = solver.squared_scale();
      for (Index i = 0; i < n; ++i) {
        // The squares pair up; the nearest of each adjacent pair must match mu.
        const double err = std::min(std::abs(mu[i] - squares[2 * i]), std::abs(mu[i] - squares[2 * i + 1]));
        EXPECT_LE(err, 1e-9 * scale) << "n = " << n << ", trial " << trial << ", mu = " << mu[i];
      }
    }
  }
}

TEST(SquareReducedHamiltonian, PurelyImaginaryEigenvaluesBecomeNegativeRealSquares) {
  // H = [0 w; -w 0] (n = 1) has eigenvalues +-jw.
  Matrix h(2, 2);
  h << 0.0, 3.0, -3.0, 0.0;
  SquareReducedHamiltonian solver;
  ASSERT_TRUE(solver.compute(h));
  EXPECT_NEAR(solver.squared_eigenvalues()[0].real(), -9.0, 1e-12);
  EXPECT_NEAR(solver.squared_eigenvalues()[0].imag(), 0.0, 1e-12);
}

TEST(SquareReducedHamiltonian, ReductionIsPvlForm) {
  std::mt19937_64 rng(8);
  const Matrix h = random_hamiltonian(rng, 6, 10.0);
  SquareReducedHamiltonian solver;
  ASSERT_TRUE(solver.compute(h));
  const Matrix& w = solver.reduced();
  const double tol = 1e-12 * solver.squared_scale();
  EXPECT_LE(w.bottomLeftCorner(6, 6).norm(), tol);
  for (Index j = 0; j < 6; ++j)
    for (Index i = j + 2; i < 6; ++i) EXPECT_LE(std::abs(w(i, j)), tol) << i << "," << j;
  EXPECT_LE((w.bottomRightCorner(6, 6) - w.topLeftCorner(6, 6).transpose()).norm(), tol);
  // Indirect check through the spectrum's trace: sum of mu = trace(H^2)/2.
  const Complex sum = solver.squared_eigenvalues().sum();
  EXPECT_NEAR(sum.real(), (h * h).trace() / 2.0, 1e-10 * solver.squared_scale());
  EXPECT_NEAR(sum.imag(), 0.0, 1e-10 * solver.squared_scale());
}

}  // namespace
}  // namespace dyra
