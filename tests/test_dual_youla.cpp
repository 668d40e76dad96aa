#include <gtest/gtest.h>

#include <random>

#include "dyra/core/dual_youla.hpp"
#include "dyra/core/hinf.hpp"
#include "dyra/core/montecarlo.hpp"
#include "dyra/core/sampling.hpp"
#include "oracles.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

using testing::MatrixNear;

PdGains elbow_gains(double kp = 1000.0, double kd = 63.3, double kff = 0.0) {
  return {Vector::Constant(2, kp), Vector::Constant(2, kd), Vector::Constant(2, kff)};
}

Matrix random_delta(const UncertaintyStructure& s, double alpha_m, double alpha_psi, std::uint64_t index) {
  DeltaSampler sampler(s, 42);
  SamplerWorkspace ws;
  Matrix delta(s.rows(), s.cols());
  sampler.sample(index, {alpha_m, alpha_psi}, ws, delta);
  return delta;
}

std::vector<double> test_frequencies() {
  std::vector<double> w;
  // 0.5 .. 1e4 rad/s. Below that the LFT oracle itself loses digits: T11 sums terms of size
  // 1/w^2 (the open-loop double integrator) to a result of size |S| ~ 1e-6.
  for (int i = 0; i < 24; ++i) w.push_back(0.5 * std::pow(10.0, 4.3 * i / 23.0));
  return w;
}

// S(Delta) of the loop realization against both oracles at every test frequency.
void expect_matches_oracles(const DualYoulaModel& model, const Matrix& delta, double tolerance = 1e-9) {
  DualYoulaWorkspace ws(model);
  ASSERT_EQ(assemble_dual_youla(model, delta, ws), AssemblyStatus::kOk);
  EXPECT_EQ(ws.system.states(), 2 * model.plant().states() + model.controller().states());
  FrequencyResponse response(ws.system);
  ComplexMatrix s;
  for (double w : test_frequencies()) {
    ASSERT_TRUE(response.evaluate(w, s));
    const ComplexMatrix lft = oracle::dual_youla_from_lft(model, delta, w);
    const ComplexMatrix prop2 = oracle::dual_youla_from_plant(model, delta, w);
    EXPECT_TRUE(MatrixNear(s, lft, tolerance)) << "LFT oracle, w = " << w;
    EXPECT_TRUE(MatrixNear(s, prop2, tolerance)) << "Proposition 2 oracle, w = " << w;
  }
}

TEST(DualYoula, StaticPdDefaultGainsMatchesOracles) {
  DualYoulaModel model(make_manipulator_plant({}), make_pd(elbow_gains()));
  EXPECT_EQ(model.states(), 8);
  for (std::uint64_t i = 0; i < 6; ++i) expect_matches_oracles(model, random_delta(model.uncertainty(), 0.6, 40.0, i));
}

TEST(DualYoula, PerJointGainsAndFeedforwardMatchOracles) {
  PdGains g{Vector(2), Vector(2), Vector(2)};
  g.Kp << 800.0, 1500.0;
  g.Kd << 50.0, 80.0;
  g.Kff << 1.0, 0.5;
  DualYoulaModel model(make_manipulator_plant({}), make_pd(g));
  for (std::uint64_t i = 0; i < 4; ++i) expect_matches_oracles(model, random_delta(model.uncertainty(), 0.8, 60.0, i));
}

TEST(DualYoula, DynamicFilteredPdMatchesOracles) {
  DualYoulaModel model(make_manipulator_plant({}), make_filtered_pd(elbow_gains(), 0.002));
  EXPECT_EQ(model.states(), 10);  // 4n + nK
  EXPECT_TRUE(MatrixNear(model.gains().FG.leftCols(2), Matrix(-1000.0 * Matrix::Identity(2, 2)), 1e-14));
  EXPECT_TRUE(MatrixNear(model.gains().FG.rightCols(2), Matrix(-63.3 * Matrix::Identity(2, 2)), 1e-12));
  for (std::uint64_t i = 0; i < 4; ++i) expect_matches_oracles(model, random_delta(model.uncertainty(), 0.6, 40.0, i));
}

TEST(DualYoula, CustomFgAndFkMatchOracles) {
  GeneralizedPlant plant = make_manipulator_plant({});
  Controller k0 = make_filtered_pd(elbow_gains(), 0.005);
  StabilizingGains gains;
  gains.FG = Matrix::Zero(2, 4);
  gains.FG.leftCols(2) = -400.0 * Matrix::Identity(2, 2);
  gains.FG.rightCols(2) = -30.0 * Matrix::Identity(2, 2);
  gains.FK = Matrix::Zero(10, 2);
  gains.FK(2, 0) = -0.001;  // A_K + B_K F_K stays stable
  gains.FK(3, 1) = 0.002;
  DualYoulaModel model(plant, k0, gains);
  for (std::uint64_t i = 0; i < 4; ++i) expect_matches_oracles(model, random_delta(model.uncertainty(), 0.6, 40.0, i));

  // Static K0 with a non-default F_G changes S but not its oracles' agreement.
  StabilizingGains static_gains{gains.FG, Matrix(10, 0)};
  DualYoulaModel static_model(plant, make_pd(elbow_gains()), static_gains);
  for (std::uint64_t i = 0; i < 4; ++i)
    expect_matches_oracles(static_model, random_delta(model.uncertainty(), 0.6, 40.0, i));
}

TEST(DualYoula, NonzeroD11AndD31MatchOracles) {
  GeneralizedPlant plant = make_manipulator_plant({});
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (Index i = 0; i < plant.D11.rows(); ++i)
    for (Index j = 0; j < plant.D11.cols(); ++j) plant.D11(i, j) = 0.01 * normal(rng);
  for (Index i = 0; i < 4; ++i)  // only feedback measurements see w
    for (Index j = 0; j < plant.D31.cols(); ++j) plant.D31(i, j) = 1e-4 * normal(rng);
  for (const bool dynamic : {false, true}) {
    Controller k0 = dynamic ? make_filtered_pd(elbow_gains(), 0.002) : make_pd(elbow_gains());
    DualYoulaModel model(plant, k0);
    EXPECT_TRUE(model.has_feedthrough());
    EXPECT_TRUE(model.has_measurement_feedthrough());
    for (std::uint64_t i = 0; i < 4; ++i)
      expect_matches_oracles(model, random_delta(model.uncertainty(), 0.3, 20.0, i));
  }
}

TEST(DualYoula, GeneralStructureAndP560SelectionsMatchOracles) {
  PlantOptions general;
  general.dof = 3;
  general.structure = Structure::kGeneral;
  general.psi_joints = {0, 2};
  general.psi_velocities = {1};
  PdGains g3{Vector::Constant(3, 900.0), Vector::Constant(3, 60.0), Vector::Zero(3)};
  DualYoulaModel model(make_manipulator_plant(general), make_pd(g3));
  EXPECT_EQ(model.uncertainty().blocks[1].rows, 2);
  EXPECT_EQ(model.uncertainty().blocks[1].cols, 1 + 3 + 1);
  for (std::uint64_t i = 0; i < 3; ++i) expect_matches_oracles(model, random_delta(model.uncertainty(), 0.4, 30.0, i));

  PlantOptions p560;
  p560.dof = 6;
  p560.psi_joints = {0, 1, 2};
  p560.psi_velocities = {0, 1, 2};
  PdGains g6{Vector::Constant(6, 900.0), Vector::Constant(6, 60.0), Vector::Zero(6)};
  DualYoulaModel big(make_manipulator_plant(p560), make_pd(g6));
  EXPECT_EQ(big.uncertainty().blocks[1].rows, 3);
  EXPECT_EQ(big.uncertainty().blocks[1].cols, 4);
  EXPECT_EQ(big.states(), 24);
  for (std::uint64_t i = 0; i < 3; ++i) expect_matches_oracles(big, random_delta(big.uncertainty(), 0.3438, 39.627, i));
}

TEST(DualYoula, BezoutIdentityAndCoprimeFactorsHoldPointwise) {
  for (const bool dynamic : {false, true}) {
    GeneralizedPlant plant = make_manipulator_plant({});
    Controller k0 = dynamic ? make_filtered_pd(elbow_gains(), 0.002) : make_pd(elbow_gains());
    DualYoulaModel model(plant, k0);
    const StateSpace r = oracle::right_factors(model);
    const StateSpace l = oracle::left_factors(model);
    EXPECT_TRUE(is_hurwitz(r.A, 1e-10));
    EXPECT_TRUE(is_hurwitz(l.A, 1e-10)) << "left factors must be stable: K0 stabilizes the nominal loop";
    const Index nu = 2, ny = 10;
    for (double w : test_frequencies()) {
      const Complex s(0.0, w);
      const ComplexMatrix rj = oracle::transfer(r, s), lj = oracle::transfer(l, s);
      EXPECT_TRUE(MatrixNear(lj * rj, ComplexMatrix::Identity(nu + ny, nu + ny), 1e-12, 1e-12)) << "w = " << w;
      EXPECT_TRUE(MatrixNear(rj * lj, ComplexMatrix::Identity(nu + ny, nu + ny), 1e-12, 1e-12)) << "w = " << w;
      // N0 M0^-1 = G_yu and U0 V0^-1 = K0(jw).
      const ComplexMatrix m0 = rj.topLeftCorner(nu, nu), u0 = rj.topRightCorner(nu, ny);
      const ComplexMatrix n0 = rj.bottomLeftCorner(ny, nu), v0 = rj.bottomRightCorner(ny, ny);
      const ComplexMatrix g = oracle::transfer(plant.A11, plant.B13, plant.C31, Matrix::Zero(ny, nu), s);
      EXPECT_TRUE(MatrixNear(ComplexMatrix(n0 * m0.inverse()), g, 1e-10)) << "w = " << w;
      const ComplexMatrix k = oracle::transfer(k0.A, k0.B, k0.C, k0.D, s);
      EXPECT_TRUE(MatrixNear(ComplexMatrix(u0 * v0.inverse()), k, 1e-10)) << "w = " << w;
    }
  }
}

TEST(DualYoula, NominalLoopGivesExactlyZero) {
  DualYoulaModel model(make_manipulator_plant({}), make_pd(elbow_gains()));
  const Matrix zero = Matrix::Zero(model.uncertainty().rows(), model.uncertainty().cols());
  DualYoulaWorkspace ws(model);
  ASSERT_EQ(assemble_dual_youla(model, zero, ws), AssemblyStatus::kOk);
  // In error coordinates every Delta-dependent term carries L = 0 as a factor.
  EXPECT_TRUE(ws.system.B.topRows(model.loop_states()).isZero(0.0));
  EXPECT_TRUE(ws.system.D.isZero(0.0));
  FrequencyResponse response(ws.system);
  ComplexMatrix s;
  for (double w : test_frequencies()) {
    ASSERT_TRUE(response.evaluate(w, s));
    EXPECT_EQ(s.norm(), 0.0) << "w = " << w;
  }
  SampleWorkspace sample_ws(model, {});
  const SampleEvaluation e = evaluate_sample(model, zero, sample_ws);
  EXPECT_TRUE(e.stable);
  EXPECT_EQ(e.hinf.value, 0.0);
}

TEST(DualYoula, FeedforwardGainNeverChangesTheNorm) {
  const UncertaintyStructure s = DualYoulaModel(make_manipulator_plant({}), make_pd(elbow_gains())).uncertainty();
  for (std::uint64_t i = 0; i < 5; ++i) {
    const Matrix delta = random_delta(s, 0.25, 9.0, i);
    double norms[2];
    for (int k = 0; k < 2; ++k) {
      DualYoulaModel model(make_manipulator_plant({}), make_pd(elbow_gains(1000.0, 63.3, k == 0 ? 0.0 : 7.5)));
      DualYoulaWorkspace ws(model);
      ASSERT_EQ(assemble_dual_youla(model, delta, ws), AssemblyStatus::kOk);
      // S_ff = 0: the rows of q_d, q'_d, q''_d are identically zero.
      EXPECT_TRUE(ws.system.C.bottomRows(6).isZero(0.0));
      EXPECT_TRUE(ws.system.D.bottomRows(6).isZero(0.0));
      const HinfSummary h = hinf_norm(ws.system);
      ASSERT_EQ(h.status, HinfStatus::kStable);
      norms[k] = h.value;
    }
    EXPECT_TRUE(testing::RelativeNear(norms[0], norms[1], 1e-12));
  }
}

TEST(DualYoula, RejectsControllersThatDoNotStabilize) {
  GeneralizedPlant plant = make_manipulator_plant({});
  EXPECT_THROW(DualYoulaModel(plant, make_pd(elbow_gains(1000.0, -5.0))), std::invalid_argument);
  EXPECT_THROW(DualYoulaModel(plant, make_pd(elbow_gains(-10.0, 5.0))), std::invalid_argument);
  EXPECT_THROW(DualYoulaModel(plant, make_pd(elbow_gains(1000.0, 0.0))), std::invalid_argument);  // marginal
  StabilizingGains bad{Matrix::Zero(2, 4), Matrix(10, 0)};
  try {
    DualYoulaModel(plant, make_pd(elbow_gains()), bad);
    FAIL() << "expected F_G = 0 to be rejected";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("F_G"), std::string::npos) << e.what();
  }
}

TEST(DualYoula, DetectsIllPosedLoops) {
  GeneralizedPlant plant = make_manipulator_plant({});
  plant.D11.setZero();
  plant.D11(0, 0) = 2.0;  // z = u + 2 w_M1 + ...: M(0,0) = 2
  DualYoulaModel model(plant, make_pd(elbow_gains()));
  Matrix delta = Matrix::Zero(model.uncertainty().rows(), model.uncertainty().cols());
  delta(0, 0) = 0.5;  // (I - Delta M) has a zero on the diagonal
  DualYoulaWorkspace ws(model);
  EXPECT_EQ(assemble_dual_youla(model, delta, ws), AssemblyStatus::kIllPosed);
  delta(0, 0) = 0.25;
  EXPECT_EQ(assemble_dual_youla(model, delta, ws), AssemblyStatus::kOk);
}

TEST(DualYoula, StabilityIsDecidedByTheDeltaDependentBlock) {
  DualYoulaModel model(make_manipulator_plant({}), make_pd(elbow_gains()));
  DualYoulaWorkspace ws(model);
  for (std::uint64_t i = 0; i < 50; ++i) {
    const Matrix delta = random_delta(model.uncertainty(), 1.2, 80.0, i);
    ASSERT_EQ(assemble_dual_youla(model, delta, ws), AssemblyStatus::kOk);
    EXPECT_EQ(is_hurwitz(ws.loop_block, 1e-10), spectral_abscissa(ws.system.A) < 0.0) << "sample " << i;
  }
}

// T_Delta against the (B4)-factor blocks of (30), and F_u(T_Delta, Delta) against S(Delta).
void expect_channel_matches(const DualYoulaModel& model, double alpha_m, double alpha_psi) {
  const StateSpace t = model.uncertainty_channel();
  const Index nz = model.plant().uncertainty_outputs(), nw = model.plant().uncertainty_inputs();
  const Index nu = model.inputs(), ny = model.outputs();
  ASSERT_EQ(t.states(), model.states());
  ASSERT_EQ(t.inputs(), nw + nu);
  ASSERT_EQ(t.outputs(), nz + ny);
  EXPECT_TRUE(is_hurwitz(t.A, 1e-10));
  FrequencyResponse channel(t);
  DualYoulaWorkspace ws(model);
  ComplexMatrix tw, sw;
  for (double w : test_frequencies()) {
    ASSERT_TRUE(channel.evaluate(w, tw));
    const oracle::LftBlocks ref = oracle::lft_blocks(model, w);
    EXPECT_TRUE(MatrixNear(tw.topLeftCorner(nz, nw), ref.t11, 1e-9)) << "T11, w = " << w;
    EXPECT_TRUE(MatrixNear(tw.topRightCorner(nz, nu), ref.t12, 1e-9)) << "T12, w = " << w;
    EXPECT_TRUE(MatrixNear(tw.bottomLeftCorner(ny, nw), ref.t21, 1e-9)) << "T21, w = " << w;
    EXPECT_TRUE(tw.bottomRightCorner(ny, nu).isZero(0.0)) << "T22 = 0 exactly, w = " << w;
    for (std::uint64_t i = 0; i < 3; ++i) {
      const Matrix delta = random_delta(model.uncertainty(), alpha_m, alpha_psi, i);
      ASSERT_EQ(assemble_dual_youla(model, delta, ws), AssemblyStatus::kOk);
      FrequencyResponse s(ws.system);
      ASSERT_TRUE(s.evaluate(w, sw));
      const ComplexMatrix d = delta.cast<Complex>();
      const ComplexMatrix inner = ComplexMatrix::Identity(nz, nz) - tw.topLeftCorner(nz, nw) * d;
      const ComplexMatrix fu = tw.bottomLeftCorner(ny, nw) * d * inner.partialPivLu().solve(tw.topRightCorner(nz, nu));
      EXPECT_TRUE(MatrixNear(fu, sw, 1e-9)) << "F_u(T, Delta), sample " << i << ", w = " << w;
    }
  }
}

TEST(DualYoula, UncertaintyChannelIsTheFixedLftOfS) {
  expect_channel_matches(DualYoulaModel(make_manipulator_plant({}), make_pd(elbow_gains())), 0.6, 40.0);
  expect_channel_matches(DualYoulaModel(make_manipulator_plant({}), make_filtered_pd(elbow_gains(), 0.002)), 0.6, 40.0);
  GeneralizedPlant plant = make_manipulator_plant({});
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (Index i = 0; i < plant.D11.rows(); ++i)
    for (Index j = 0; j < plant.D11.cols(); ++j) plant.D11(i, j) = 0.01 * normal(rng);
  for (Index i = 0; i < 4; ++i)
    for (Index j = 0; j < plant.D31.cols(); ++j) plant.D31(i, j) = 1e-4 * normal(rng);
  expect_channel_matches(DualYoulaModel(plant, make_filtered_pd(elbow_gains(), 0.002)), 0.3, 20.0);
}

}  // namespace
}  // namespace dyra
