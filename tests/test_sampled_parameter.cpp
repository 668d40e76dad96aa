// J in continuous time closed with a Q at the sampling instants, and the gain tank around any Q:
// J closed with a linear Q is augmented_controller's K(Q); the sampled loop with a fine ts tracks the
// continuous one; a Q far outside the certified set destabilizes the robot, and the same Q behind
// the tank does not, with the energy inequality held at every instant, also against a learner that
// tries to break it; a tank that never binds changes nothing.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "dyra/core/discrete.hpp"
#include "dyra/core/online_learner.hpp"
#include "dyra/core/sampled_parameter.hpp"
#include "dyra/core/simulation.hpp"
#include "dyra/core/youla_controller.hpp"
#include "dyra/robot/inner_loop.hpp"
#include "dyra/robot/robot_plant.hpp"
#include "elbow_fixture.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

using testing::MatrixNear;

// F_l(J, Q) for a continuous Q, written out: s = C_Q x_Q + D_Q r, x_Q' = A_Q x_Q + B_Q r with r from J.
StateSpace close(const StateSpace& j, const StateSpace& q, Index nu) {
  const Index ny = j.inputs() - nu, nj = j.states(), nq = q.states();
  const Matrix cu = j.C.topRows(nu), cr = j.C.bottomRows(ny);
  const Matrix duy = j.D.topLeftCorner(nu, ny), dus = j.D.topRightCorner(nu, nu);
  const Matrix dry = j.D.bottomLeftCorner(ny, ny);
  const Matrix by = j.B.leftCols(ny), bs = j.B.rightCols(nu);
  // r = cr x_J + dry y; s = C_Q x_Q + D_Q r.
  StateSpace k;
  k.A = Matrix::Zero(nj + nq, nj + nq);
  k.A.topLeftCorner(nj, nj) = j.A + bs * q.D * cr;
  if (nq > 0) {
    k.A.topRightCorner(nj, nq) = bs * q.C;
    k.A.bottomLeftCorner(nq, nj) = q.B * cr;
    k.A.bottomRightCorner(nq, nq) = q.A;
  }
  k.B = Matrix::Zero(nj + nq, ny);
  k.B.topRows(nj) = by + bs * q.D * dry;
  if (nq > 0) k.B.bottomRows(nq) = q.B * dry;
  k.C = Matrix::Zero(nu, nj + nq);
  k.C.leftCols(nj) = cu + dus * q.D * cr;
  if (nq > 0) k.C.rightCols(nq) = dus * q.C;
  k.D = duy + dus * q.D * dry;
  return k;
}

// A stable Q of the elbow's size: a first-order filter on the position error rows.
YoulaParameter filter_q(double gain, double pole) {
  YoulaParameter q;
  q.system.A = -pole * Matrix::Identity(2, 2);
  q.system.B = Matrix::Zero(2, 10);
  q.system.B.leftCols(2) = gain * pole * Matrix::Identity(2, 2);
  q.system.C = Matrix::Identity(2, 2);
  q.system.D = Matrix::Zero(2, 10);
  return q;
}

TEST(CentralSystem, ClosedWithALinearQItIsKOfQ) {
  const DualYoulaModel model = testing::elbow_model();
  const StateSpace j = central_system(model);
  EXPECT_EQ(j.inputs(), 12);
  EXPECT_EQ(j.outputs(), 12);
  for (const YoulaParameter& q : {zero_parameter(model), filter_q(3.0, 20.0)}) {
    const StateSpace k = augmented_controller(model, q);
    const StateSpace closed = close(j, q.system, 2);
    EXPECT_TRUE(MatrixNear(closed.A, k.A, 1e-14));
    EXPECT_TRUE(MatrixNear(closed.B, k.B, 1e-14));
    EXPECT_TRUE(MatrixNear(closed.C, k.C, 1e-14));
    EXPECT_TRUE(MatrixNear(closed.D, k.D, 1e-14));
  }
}

using testing::ElbowLoop;

TEST(SampledQ, WithAFineSamplingItTracksTheContinuousLoop) {
  ElbowLoop loop;
  loop.options.ts = 1e-3;
  for (double gain : {0.0, 5.0}) {
    const YoulaParameter q = filter_q(gain, 20.0);
    LinearSampledParameter sampled(zoh_discretize(q.system, loop.options.ts));
    const SimulationSummary a = loop.continuous(q), b = loop.sampled(sampled);
    ASSERT_TRUE(a.stable() && b.stable()) << a.reason << b.reason;
    // Q = 0: the same loop (the integrator's steps differ: 1e-7); the filter held over 1 ms: 1e-2.
    EXPECT_TRUE(testing::RelativeNear(b.error_l2, a.error_l2, gain == 0.0 ? 1e-7 : 1e-2))
        << gain << ": " << b.error_l2 << " vs " << a.error_l2;
  }
}

// The certified limit on the elbow's AID loop is ||Q||_inf < 175 (results/bounds, proven radii): a
// static Q of norm 100 times that on the position errors destabilizes the robot (above the speed
// limit at the first instant); behind a tank with gamma_Q = 17.5 (gamma_Q gamma_upper = 0.1) the loop
// stays stable, and the energy inequality holds at every instant. (With gamma_Q = 100, 0.57 of the
// limit, the arm left its joint range at 0.245 s: the guarantee is an L2 bound, not a region.)
TEST(GainTank, KeepsAQFarOutsideTheCertifiedSetFromDestabilizingTheRobot) {
  ElbowLoop loop;
  YoulaParameter big;
  big.system = StateSpace(Matrix(0, 0), Matrix(0, 10), Matrix(2, 0), Matrix::Zero(2, 10));
  big.system.D.leftCols(2) = 17500.0 * Matrix::Identity(2, 2);
  LinearSampledParameter raw(big.system);
  const SimulationSummary without = loop.sampled(raw);
  EXPECT_FALSE(without.stable()) << "||Q|| = 17 500 did not destabilize: " << without.error_l2;
  LinearSampledParameter inner(big.system);
  GainTank tank(inner, 17.5, 0.0);
  const SimulationSummary with = loop.sampled(tank);
  EXPECT_TRUE(with.stable()) << with.reason;
  EXPECT_GT(tank.scaled_samples(), 0);
  for (const GainTankRecord& r : tank.records())
    EXPECT_LE(r.output_energy, 17.5 * 17.5 * r.input_energy * (1 + 1e-12) + 1e-300) << r.t;
  RecordProperty("errors", fmt::format("without: {} ({}), with: {} (scaled {} of {}, min scale {:.3g})",
                                       to_string(without.verdict), without.reason, with.error_l2, tank.scaled_samples(),
                                       tank.records().size(), tank.min_scale()));
}

// A learner that tries to break the tank: outputs that grow, flip sign, jump to 1e300 and to NaN.
class Adversary final : public SampledParameter {
 public:
  Index inputs() const override { return 10; }
  Index outputs() const override { return 2; }
  void reset() override { k_ = 0; }
  void step(const SampleInstant&, ConstVectorRef r, VectorRef s) override {
    ++k_;
    const double big = k_ % 97 == 0 ? 1e300 : std::pow(1.05, std::min(k_, 400L));
    s(0) = (k_ % 2 ? big : -big) * (1.0 + std::abs(r(0)));
    s(1) = k_ % 131 == 0 ? std::numeric_limits<double>::quiet_NaN() : big;
  }

 private:
  long k_ = 0;
};

TEST(GainTank, HoldsTheEnergyInequalityAgainstALearnerThatTriesToBreakIt) {
  ElbowLoop loop;
  Adversary adversary;
  GainTank tank(adversary, 50.0, 1e-4);
  const SimulationSummary s = loop.sampled(tank);
  EXPECT_TRUE(s.stable()) << s.reason;
  ASSERT_EQ(tank.records().size(), static_cast<std::size_t>(loop.options.duration / loop.options.ts) + 1);
  for (const GainTankRecord& r : tank.records()) {
    EXPECT_LE(r.output_energy, (50.0 * 50.0 * r.input_energy + 1e-4) * (1 + 1e-12)) << r.t;
    EXPECT_GE(r.scale, 0.0);
    EXPECT_LE(r.scale, 1.0);
  }
  EXPECT_EQ(tank.min_scale(), 0.0);  // the NaN and 1e300 outputs are cut to nothing
}

// A good Q never reaches its budget: the tank passes it through and the run is the same, bit for bit.
TEST(GainTank, ThatNeverBindsChangesNothing) {
  ElbowLoop loop;
  const YoulaParameter q = filter_q(2.0, 20.0);
  LinearSampledParameter plain(zoh_discretize(q.system, loop.options.ts));
  const SimulationSummary a = loop.sampled(plain);
  LinearSampledParameter inner(zoh_discretize(q.system, loop.options.ts));
  GainTank tank(inner, 1e3, 1.0);
  const SimulationSummary b = loop.sampled(tank);
  EXPECT_EQ(tank.scaled_samples(), 0);
  EXPECT_EQ(b.error_l2, a.error_l2);
  EXPECT_TRUE(MatrixNear(b.series, a.series, 0.0));
}

// RMS of the tracking error over the samples in [t0, t1) of a run's series.
double window_rms(const Matrix& series, int n, double t0, double t1) {
  double sum = 0.0;
  int count = 0;
  for (Index k = 0; k < series.rows(); ++k)
    if (series(k, 0) >= t0 && series(k, 0) < t1) {
      sum += series.row(k).segment(1 + 3 * n, n).squaredNorm();
      ++count;
    }
  return std::sqrt(sum / std::max(count, 1));
}

// The online learner behind a tank improves the tracking during the run: its error over the last
// seconds is well below K0's over the same seconds and below its own over the first; the tank's
// inequality holds at every instant.
TEST(OnlineLearner, BehindATankItImprovesTrackingDuringTheRun) {
  ElbowLoop loop;
  loop.options.duration = 10.0;
  LinearSampledParameter zero(zero_parameter(loop.model).system);
  const SimulationSummary k0 = loop.sampled(zero);
  OnlineLearner learner(loop.model, loop.options.ts);
  GainTank tank(learner, 0.5 / 0.0071657, 1e-4);  // gamma_Q gamma_upper = 0.5
  const SimulationSummary s = loop.sampled(tank);
  ASSERT_TRUE(k0.stable() && s.stable()) << k0.reason << s.reason;
  const double k0_late = window_rms(k0.series, 2, 7.0, 10.0), late = window_rms(s.series, 2, 7.0, 10.0);
  const double early = window_rms(s.series, 2, 0.0, 3.0);
  EXPECT_LT(late, 0.5 * k0_late) << late << " vs K0 " << k0_late;
  EXPECT_LT(late, early);
  EXPECT_LT(s.error_l2, k0.error_l2);
  EXPECT_GT(learner.updates(), 20);
  // The tank never had to act here, so it cost nothing: the learner alone gives the same run.
  EXPECT_EQ(tank.scaled_samples(), 0);
  OnlineLearner alone(loop.model, loop.options.ts);
  EXPECT_TRUE(MatrixNear(loop.sampled(alone).series, s.series, 0.0));
  for (const GainTankRecord& r : tank.records())
    EXPECT_LE(r.output_energy, (tank.gain() * tank.gain() * r.input_energy + tank.budget()) * (1 + 1e-12)) << r.t;
  RecordProperty(
      "learner",
      fmt::format("last 3 s RMS {:.4g} (K0 {:.4g}), first 3 s {:.4g}; error_l2 {:.4g} (K0 {:.4g}); "
                  "tank scaled {} of {}",
                  late, k0_late, early, s.error_l2, k0.error_l2, tank.scaled_samples(), tank.records().size()));
}

TEST(GainTank, RefusesANegativeOrNonFiniteGainOrBudget) {
  LinearSampledParameter q(StateSpace(Matrix(0, 0), Matrix(0, 10), Matrix(2, 0), Matrix::Zero(2, 10)));
  EXPECT_THROW(GainTank(q, -1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(GainTank(q, 1.0, std::numeric_limits<double>::infinity()), std::invalid_argument);
  EXPECT_THROW(GainTank(q, std::nan(""), 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace dyra
