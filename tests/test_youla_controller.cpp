// K(Q) = F_l(J, Q): against the Youla formula K = (U0 + M0 Q)(V0 + N0 Q)^-1 of the (B4) factors,
// Q = 0 against K0, the separation of the closed-loop modes (S = 0 for the exact double integrator,
// continuous and sampled), and the Q file.

#include <gtest/gtest.h>

#include <random>

#include "dyra/core/discrete.hpp"
#include "dyra/core/random_system.hpp"
#include "dyra/core/youla_controller.hpp"
#include "dyra/io/config.hpp"
#include "dyra/io/q_file.hpp"
#include "oracles.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

using testing::MatrixNear;

DualYoulaModel elbow_model(bool filtered) {
  const PdGains gains{Vector::Constant(2, 1000.0), Vector::Constant(2, 63.3), Vector::Constant(2, 0.5)};
  return DualYoulaModel(make_manipulator_plant({}), filtered ? make_filtered_pd(gains, 0.01) : make_pd(gains));
}

YoulaParameter random_q(const DualYoulaModel& model, std::uint64_t seed, Index order, bool feedforward = true) {
  RandomStream stream(seed, 0, 7);
  YoulaParameter q;
  const Index ny = model.outputs(), n = model.inputs();
  q.system = random_stable_system(stream, order, ny, n);
  if (!feedforward) {
    q.system.B.rightCols(ny - model.plant().states()).setZero();
    q.system.D.rightCols(ny - model.plant().states()).setZero();
  }
  return q;
}

// Sorted eigenvalues (by real, then imaginary part) for set comparisons.
std::vector<Complex> sorted_eigenvalues(const Matrix& a) {
  EigenvalueSolver solver(a.rows());
  EXPECT_TRUE(solver.compute(a));
  std::vector<Complex> v(solver.eigenvalues().data(), solver.eigenvalues().data() + a.rows());
  std::sort(v.begin(), v.end(), [](Complex x, Complex y) {
    return x.real() < y.real() - 1e-9 || (std::abs(x.real() - y.real()) <= 1e-9 && x.imag() < y.imag());
  });
  return v;
}

void expect_same_spectrum(const Matrix& a, const std::vector<const Matrix*>& blocks) {
  Index n = 0;
  for (const Matrix* b : blocks) n += b->rows();
  Matrix diagonal = Matrix::Zero(n, n);
  Index at = 0;
  for (const Matrix* b : blocks) {
    diagonal.block(at, at, b->rows(), b->rows()) = *b;
    at += b->rows();
  }
  const auto x = sorted_eigenvalues(a), y = sorted_eigenvalues(diagonal);
  ASSERT_EQ(x.size(), y.size());
  const double scale = std::max(1.0, a.norm());
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_LT(std::abs(x[i] - y[i]), 1e-6 * scale) << i;
}

TEST(YoulaController, KqEqualsTheYoulaFormulaOfTheFactors) {
  for (bool filtered : {false, true}) {
    const DualYoulaModel model = elbow_model(filtered);
    const StateSpace r = oracle::right_factors(model);
    const Index n = model.inputs(), ny = model.outputs();
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      const YoulaParameter q = random_q(model, seed, 1 + seed % 4);
      const StateSpace k = augmented_controller(model, q);
      for (double w : {0.01, 0.7, 5.0, 40.0, 300.0}) {
        const ComplexMatrix rw = oracle::transfer(r, Complex(0, w));
        const ComplexMatrix m0 = rw.topLeftCorner(n, n), u0 = rw.topRightCorner(n, ny);
        const ComplexMatrix n0 = rw.bottomLeftCorner(ny, n), v0 = rw.bottomRightCorner(ny, ny);
        const ComplexMatrix qw = oracle::transfer(q.system, Complex(0, w));
        const ComplexMatrix expected = (u0 + m0 * qw) * (v0 + n0 * qw).inverse();
        EXPECT_TRUE(MatrixNear(oracle::transfer(k, Complex(0, w)), expected, 1e-9))
            << "filtered " << filtered << " seed " << seed << " w " << w;
      }
    }
  }
}

TEST(YoulaController, ZeroQGivesK0) {
  for (bool filtered : {false, true}) {
    const DualYoulaModel model = elbow_model(filtered);
    const StateSpace k = augmented_controller(model, zero_parameter(model));
    EXPECT_EQ(k.D, model.controller().D);
    const Controller& k0 = model.controller();
    for (double w : {0.0, 1.0, 30.0})
      EXPECT_TRUE(MatrixNear(oracle::transfer(k, Complex(0, w)),
                             oracle::transfer(k0.A, k0.B, k0.C, k0.D, Complex(0, w)), 1e-12));
  }
}

// On the exact double integrator the closed loop of K(Q) has the modes of the nominal loop, of J's
// factor dynamics and of Q, whatever Q: S = 0, and only (Q, S) could couple them.
TEST(YoulaController, ClosedLoopModesSeparateOnTheExactPlant) {
  const DualYoulaModel model = elbow_model(false);
  const GeneralizedPlant& p = model.plant();
  const Index nx = p.states();
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    YoulaParameter q = random_q(model, seed, 3);
    q.system.C *= 1e3;  // a large norm changes nothing
    q.system.D *= 1e3;
    {
      const StateSpace k = augmented_controller(model, q);
      const Index nk = k.states();
      Matrix a = Matrix::Zero(nx + nk, nx + nk);
      a.topLeftCorner(nx, nx) = p.A11 + p.B13 * k.D * p.C31;
      a.topRightCorner(nx, nk) = p.B13 * k.C;
      a.bottomLeftCorner(nk, nx) = k.B * p.C31;
      a.bottomRightCorner(nk, nk) = k.A;
      expect_same_spectrum(a, {&model.nominal_loop(), &model.factor_dynamics(), &q.system.A});
    }
    {
      const double ts = 0.005;
      const StateSpace k = discrete_augmented_controller(model, q, ts);
      const StateSpace plant = zoh_discretize(StateSpace(p.A11, p.B13, p.C31, Matrix::Zero(p.C31.rows(), 2)), ts);
      const Index nk = k.states();
      Matrix a = Matrix::Zero(nx + nk, nx + nk);
      a.topLeftCorner(nx, nx) = plant.A + plant.B * k.D * p.C31;
      a.topRightCorner(nx, nk) = plant.B * k.C;
      a.bottomLeftCorner(nk, nx) = k.B * p.C31;
      a.bottomRightCorner(nk, nk) = k.A;
      const Matrix loop = plant.A + plant.B * model.controller().D * p.C31;
      const Matrix factor = plant.A + plant.B * model.gains().FG;
      const Matrix qd = zoh_discretize(q.system, ts).A;
      expect_same_spectrum(a, {&loop, &factor, &qd});
    }
  }
}

TEST(YoulaController, InvalidParametersAreRejected) {
  const DualYoulaModel model = elbow_model(false);
  YoulaParameter q = random_q(model, 1, 2);
  std::string error;
  EXPECT_TRUE(q.IsValid(model, &error)) << error;
  YoulaParameter unstable = q;
  unstable.system.A(0, 0) = 5.0;
  unstable.system.A(1, 1) = 5.0;
  EXPECT_FALSE(unstable.IsValid(model, &error));
  EXPECT_NE(error.find("not stable"), std::string::npos) << error;
  YoulaParameter wrong = q;
  wrong.system.B = Matrix::Zero(2, 4);
  EXPECT_FALSE(wrong.IsValid(model, &error));
  EXPECT_NE(error.find("B is 2x4; expected 2x10"), std::string::npos) << error;
  YoulaParameter nan = q;
  nan.system.D(0, 0) = std::nan("");
  EXPECT_FALSE(nan.IsValid(model, &error));
  EXPECT_NE(error.find("non-finite"), std::string::npos) << error;
  EXPECT_THROW(augmented_controller(model, unstable), std::invalid_argument);
  YoulaParameter discrete = q;
  discrete.ts = 0.01;
  discrete.system = zoh_discretize(q.system, 0.01);
  EXPECT_TRUE(discrete.IsValid(model, &error)) << error;
  EXPECT_THROW(discrete_augmented_controller(model, discrete, 0.005), std::invalid_argument);
  EXPECT_NO_THROW(discrete_augmented_controller(model, discrete, 0.01));
}

TEST(YoulaController, QFileRoundTripsAndNamesItsErrors) {
  const DualYoulaModel model = elbow_model(false);
  const YoulaParameter q = random_q(model, 2, 3, /*feedforward=*/false);
  const std::string text = q_file_text(q, 2, "test");
  EXPECT_NE(text.find("inputs = \"feedback\""), std::string::npos);
  const QFile back = parse_q_file(text, "q.toml", model);
  EXPECT_EQ(back.q.system.A, q.system.A);
  EXPECT_EQ(back.q.system.B, q.system.B);
  EXPECT_EQ(back.q.system.C, q.system.C);
  EXPECT_EQ(back.q.system.D, q.system.D);
  EXPECT_DOUBLE_EQ(parameter_norm(back.q), parameter_norm(q));
  auto message = [&](const std::string& body) {
    try {
      parse_q_file(body, "bad.toml", model);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("[q]\nA = [[1.0]]\nB = [[1,0,0,0]]\nC = [[1],[0]]\ninputs = \"feedback\"\n").find("not stable"),
            std::string::npos);
  EXPECT_NE(message("[q]\nA = [[-1.0]]\nB = [[1,0,0]]\nC = [[1],[0]]\n").find("bad.toml: key 'q.B'"),
            std::string::npos);
  EXPECT_NE(message("[q]\nD = [[nan, 0, 0, 0], [0, 0, 0, 0]]\ninputs = \"feedback\"\n").find("not a finite number"),
            std::string::npos);
  EXPECT_NE(message("[q]\nts = -1\nD = [[0, 0, 0, 0], [0, 0, 0, 0]]\ninputs = \"feedback\"\n").find("q.ts"),
            std::string::npos);
  EXPECT_NE(message("[q]\nE = 1\n").find("unknown key 'q.E'"), std::string::npos);
  EXPECT_NE(message("[p]\nx = 1\n").find("unknown key 'p.x'"), std::string::npos);
  EXPECT_NE(message("").find("no [q] table"), std::string::npos);
}

}  // namespace
}  // namespace dyra
