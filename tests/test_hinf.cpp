#include <gtest/gtest.h>

#include <Eigen/QR>
#include <complex>
#include <optional>
#include <random>

#include "dyra/core/hinf.hpp"
#include "oracles.hpp"
#include "random_systems.hpp"
#include "sanitizers.hpp"
#include "slicot_oracle.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

using testing::RelativeNear;

StateSpace siso(double a, double b, double c, double d) {
  return StateSpace(Matrix::Constant(1, 1, a), Matrix::Constant(1, 1, b), Matrix::Constant(1, 1, c),
                    Matrix::Constant(1, 1, d));
}

// w_n^2 / (s^2 + 2 zeta w_n s + w_n^2) in companion form.
StateSpace resonance(double wn, double zeta) {
  Matrix a(2, 2);
  a << 0.0, 1.0, -wn * wn, -2.0 * zeta * wn;
  Matrix b(2, 1);
  b << 0.0, 1.0;
  Matrix c(1, 2);
  c << wn * wn, 0.0;
  return StateSpace(a, b, c, Matrix::Zero(1, 1));
}

TEST(Hinf, FirstOrderLagPeaksAtZeroFrequency) {
  const HinfSummary h = hinf_norm(siso(-3.0, 1.0, 7.5, 0.0));
  ASSERT_EQ(h.status, HinfStatus::kStable);
  EXPECT_TRUE(RelativeNear(h.value, 2.5, 1e-8));  // k / a
  EXPECT_EQ(h.peak_frequency, 0.0);
}

TEST(Hinf, SecondOrderResonancePeakIsTheClosedForm) {
  for (double zeta : {0.005, 0.05, 0.2, 0.5}) {
    const double wn = 31.6;
    const HinfSummary h = hinf_norm(resonance(wn, zeta));
    ASSERT_EQ(h.status, HinfStatus::kStable);
    EXPECT_TRUE(RelativeNear(h.value, 1.0 / (2.0 * zeta * std::sqrt(1.0 - zeta * zeta)), 2e-8)) << zeta;
    EXPECT_TRUE(RelativeNear(h.peak_frequency, wn * std::sqrt(1.0 - 2.0 * zeta * zeta), 1e-3)) << zeta;
  }
  // Past zeta = 1/sqrt(2) there is no resonance: the peak is the DC gain 1.
  const HinfSummary flat = hinf_norm(resonance(10.0, 0.9));
  EXPECT_TRUE(RelativeNear(flat.value, 1.0, 1e-8));
}

TEST(Hinf, ASmoothPeakIsClimbedToRoundingAndProvedByOneLevelSetTest) {
  // The local climb from the start puts the gain within rounding of the peak, so the first
  // Hamiltonian test at (1 + tol) gamma finds no crossing and ends the iteration (Bruinsma-Steinbuch
  // alone stops anywhere within tol below the peak, after a second test).
  for (double zeta : {0.005, 0.05, 0.2, 0.5}) {
    const HinfSummary h = hinf_norm(resonance(31.6, zeta));
    ASSERT_EQ(h.status, HinfStatus::kStable);
    EXPECT_TRUE(RelativeNear(h.value, 1.0 / (2.0 * zeta * std::sqrt(1.0 - zeta * zeta)), 1e-13)) << zeta;
    EXPECT_EQ(h.iterations, 1) << zeta;
  }
}

TEST(Hinf, DiagonalMimoTakesTheLargestChannel) {
  const StateSpace r = resonance(5.0, 0.1);
  Matrix a = Matrix::Zero(4, 4), b = Matrix::Zero(4, 3), c = Matrix::Zero(3, 4);
  a(0, 0) = -1.0;
  b(0, 0) = 1.0;
  c(0, 0) = 2.0;  // 2/(s+1): 2
  a(1, 1) = -4.0;
  b(1, 1) = 1.0;
  c(1, 1) = 12.0;  // 12/(s+4): 3
  a.bottomRightCorner(2, 2) = r.A;
  b.bottomRightCorner(2, 1) = r.B;
  c.bottomRightCorner(1, 2) = r.C;  // resonance: 1/(2 0.1 sqrt(0.99)) = 5.025
  const HinfSummary h = hinf_norm(StateSpace(a, b, c, Matrix::Zero(3, 3)));
  EXPECT_TRUE(RelativeNear(h.value, 1.0 / (0.2 * std::sqrt(0.99)), 2e-8));
}

TEST(Hinf, FeedthroughIsSupported) {
  // (s + 5)/(s + 1) = 1 + 4/(s + 1): peak 5 at w = 0.
  HinfSummary h = hinf_norm(siso(-1.0, 1.0, 4.0, 1.0));
  EXPECT_TRUE(RelativeNear(h.value, 5.0, 1e-8));
  // (s + 1)/(s + 5) = 1 - 4/(s + 5): gain rises to 1 at infinite frequency.
  h = hinf_norm(siso(-5.0, 1.0, -4.0, 1.0));
  EXPECT_TRUE(RelativeNear(h.value, 1.0, 1e-8));
  EXPECT_TRUE(std::isinf(h.peak_frequency));
  // All-pass (s - 2)/(s + 2) = 1 - 4/(s + 2): |G| = 1 everywhere.
  h = hinf_norm(siso(-2.0, 1.0, -4.0, 1.0));
  EXPECT_TRUE(RelativeNear(h.value, 1.0, 1e-8));
  // A resonance plus a direct term: 0.5 + resonance, checked on a dense grid.
  StateSpace r = resonance(3.0, 0.05);
  r.D(0, 0) = 0.5;
  h = hinf_norm(r);
  FrequencyResponse response(r);
  double grid_max = 0.0;
  for (int i = 0; i <= 200000; ++i) grid_max = std::max(grid_max, response.max_singular_value(2.5 + i * 1e-5));
  EXPECT_GE(h.value * (1 + 1e-12), grid_max);
  EXPECT_TRUE(RelativeNear(h.value, grid_max, 1e-7));
}

TEST(Hinf, UnstableSystemsReportUnstable) {
  HinfSummary h = hinf_norm(siso(1.0, 1.0, 1.0, 0.0));
  EXPECT_EQ(h.status, HinfStatus::kUnstable);
  EXPECT_TRUE(std::isinf(h.value));
  h = hinf_norm(resonance(2.0, 0.0));  // poles on the axis: on the boundary, not proven unstable
  EXPECT_EQ(h.status, HinfStatus::kMarginal);
  EXPECT_TRUE(std::isinf(h.value));
  EXPECT_TRUE(exceeds(siso(0.5, 1.0, 1.0, 0.0), 1e9));
}

TEST(Hinf, PolesWithinTheMarginOfTheAxisAreMarginalNotUnstable) {
  // Every pole at Re = -1e-7 against ||A||_F ~ 1e5 (issue 19's 64 cases): undecidable at the
  // relative margin 1e-10, so "marginal"; Re = +1e-3 is proven unstable; Re = -1e-3 is stable.
  for (const auto& [re, expected] : {std::pair{-1e-7, HinfStatus::kMarginal}, std::pair{1e-3, HinfStatus::kUnstable},
                                     std::pair{-1e-3, HinfStatus::kStable}}) {
    Matrix a = Matrix::Zero(4, 4);
    for (Index i = 0; i < 4; i += 2) {
      const double w = i == 0 ? 3e4 : 5e4;
      a(i, i) = a(i + 1, i + 1) = re;
      a(i, i + 1) = w;
      a(i + 1, i) = -w;
    }
    const HinfSummary h = hinf_norm(StateSpace(a, Matrix::Ones(4, 1), Matrix::Ones(1, 4), Matrix::Zero(1, 1)));
    EXPECT_EQ(h.status, expected) << re;
    EXPECT_EQ(std::isinf(h.value), expected != HinfStatus::kStable) << re;
  }
}

TEST(Hinf, SpectralAbscissaIsTheLargestRealPartOfThePoles) {
  // The norm's poles come from an eigenvalue-only QR on the frequency response's Hessenberg form;
  // the oracle is Eigen's general eigensolver on A itself. Stable and shifted-unstable systems, with
  // and without D, at compiled and dynamic sizes.
  std::mt19937_64 rng(23);
  for (Index n : {1, 3, 8, 10, 13, 24}) {
    for (int trial = 0; trial < 8; ++trial) {
      StateSpace sys = oracle::random_stable_system(rng, n, 2, 3, trial % 2 == 0);
      if (trial >= 6) sys.A.diagonal().array() += 2.0;  // some poles cross into the right half plane
      const Eigen::EigenSolver<Matrix> general(sys.A, false);
      const double expected = general.eigenvalues().real().maxCoeff();
      const HinfSummary h = hinf_norm(sys);
      EXPECT_NEAR(h.spectral_abscissa, expected, 1e-11 * sys.A.norm()) << n << ", trial " << trial;
      EXPECT_EQ(h.status == HinfStatus::kStable, expected < 0.0) << n << ", trial " << trial;
    }
  }
}

TEST(Hinf, AgreesWithSlicotAb13ddOnAThousandRandomSystems) {
  DYRA_SKIP_WITHOUT_SLICOT();
  std::mt19937_64 rng(2024);
  std::uniform_int_distribution<int> states(4, 40), ports(1, 4);
  HinfSolver solver;
  double worst = 0.0;
  int compared = 0;
  for (int k = 0; k < 1000; ++k) {
    const Index n = states(rng), m = ports(rng), p = ports(rng);
    const StateSpace sys = oracle::random_stable_system(rng, n, m, p, k % 3 == 0);
    const HinfSummary h = solver.norm(sys);
    ASSERT_EQ(h.status, HinfStatus::kStable) << "system " << k;
    const oracle::SlicotResult ref = oracle::slicot_hinf_norm(sys, 1e-10);
    ASSERT_EQ(ref.info, 0) << "SLICOT failed on system " << k;
    const double rel = std::abs(h.value - ref.value) / ref.value;
    worst = std::max(worst, rel);
    EXPECT_LE(rel, 1e-7) << "system " << k << " (n = " << n << "): dyra " << h.value << " vs SLICOT " << ref.value;
    ++compared;
  }
  RecordProperty("max_relative_difference", std::to_string(worst));
  std::printf("max relative difference to AB13DD over %d systems: %.3g\n", compared, worst);
}

TEST(Hinf, LightlyDampedNonNormalSystemsReachTheOraclesPeak) {
  DYRA_SKIP_WITHOUT_SLICOT();
  // The hard regime (damping to 1e-6, non-normal, near-unobservable outputs; bench/hinf_hard runs
  // 2 000): within 1e-6 of the best gain the long-double oracle attains, never less accurate than
  // AB13DD at tolerance 1e-10, and the reported value is the oracle's gain at the reported frequency.
  std::mt19937_64 rng(19);
  HinfSolver solver;
  int compared = 0;
  const int systems = sanitizer_scaled(120, 3);  // 40 under the sanitizers (22 s there for 120)
  for (int k = 0; k < systems; ++k) {
    const StateSpace sys = oracle::lightly_damped_system(rng, k);
    const HinfSummary ours = solver.norm(sys);
    if (ours.status == HinfStatus::kUnstable || ours.status == HinfStatus::kMarginal) continue;
    ASSERT_EQ(ours.status, HinfStatus::kStable) << k;
    const auto theirs = oracle::slicot_hinf_norm(sys, 1e-10);
    ASSERT_EQ(theirs.info, 0) << k;
    const double best = oracle::best_attained_gain(sys, {ours.peak_frequency, theirs.frequency});
    const double ours_error = std::abs(best - ours.value) / best, theirs_error = std::abs(best - theirs.value) / best;
    EXPECT_LE(ours_error, 1e-6) << "system " << k;
    EXPECT_LE(ours_error, std::max(theirs_error, 1e-7)) << "system " << k;
    EXPECT_LE(std::abs(ours.value - oracle::accurate_gain(sys, ours.peak_frequency)), 1e-6 * best) << k;
    ++compared;
  }
  EXPECT_GE(compared, systems * 5 / 6);
}

// u -> first -> second.
StateSpace series(const StateSpace& first, const StateSpace& second) {
  const Index n1 = first.states(), n2 = second.states();
  Matrix a = Matrix::Zero(n1 + n2, n1 + n2), b(n1 + n2, first.inputs()), c(second.outputs(), n1 + n2);
  a.topLeftCorner(n1, n1) = first.A;
  a.bottomLeftCorner(n2, n1) = second.B * first.C;
  a.bottomRightCorner(n2, n2) = second.A;
  b << first.B, second.B * first.D;
  c << second.D * first.C, second.C;
  return StateSpace(a, b, c, second.D * first.D);
}

// (s^2 + b1 s + b0) / (s^2 + a1 s + a0) with `proper`, else 1 / (s^2 + a1 s + a0).
StateSpace second_order_section(std::complex<double> pole, std::optional<std::complex<double>> zero) {
  const double a1 = -2.0 * pole.real(), a0 = std::norm(pole);
  Matrix a(2, 2), b(2, 1), c(1, 2);
  a << 0.0, 1.0, -a0, -a1;
  b << 0.0, 1.0;
  if (!zero) {
    c << 1.0, 0.0;
    return StateSpace(a, b, c, Matrix::Zero(1, 1));
  }
  const double b1 = -2.0 * zero->real(), b0 = std::norm(*zero);
  c << b0 - a0, b1 - a1;
  return StateSpace(a, b, c, Matrix::Ones(1, 1));
}

// (s - zero) / (s - pole), or 1 / (s - pole).
StateSpace first_order_section(double pole, std::optional<double> zero) {
  return zero ? siso(pole, 1.0, pole - *zero, 1.0) : siso(pole, 1.0, 1.0, 0.0);
}

TEST(Hinf, ControlSystemsJlIssue1014SensitivityAgreesWithAb13ddAndTheOracle) {
  DYRA_SKIP_WITHOUT_SLICOT();
  // ControlSystems.jl issue #1014: S = 1 / (1 + P C), P a 12-pole zpk plant, C = 0.6 (s + 0.5) / s,
  // where ControlSystems' hinfnorm did not converge. P as a cascade of real sections.
  using C = std::complex<double>;
  StateSpace p =
      second_order_section(C(-5.297845964509693, 6.146324852257861), C(-7.282563985219324, 7.114985406231401));
  p = series(
      p, second_order_section(C(-1.4795349979133343, 1.2376578249023653), C(-1.5268748507837735, 1.2594070637611725)));
  const double zeros[] = {-101.47795511977208, -48.91219110762173, -7.96322290641594, -0.7114937019357614};
  const double poles[] = {-101.32273797977184, -49.510558929948274, -20.0, -11.82446898287247, -10.604444850836952,
                          -0.6235091399063754, -0.2743617810110765};
  for (int k = 0; k < 7; ++k)
    p = series(p, first_order_section(poles[k], k < 4 ? std::optional(zeros[k]) : std::nullopt));
  ASSERT_EQ(p.states(), 11);
  p.C *= 704.6392766532747;
  p.D *= 704.6392766532747;
  const StateSpace loop = series(siso(0.0, 1.0, 0.3, 0.6), p);  // 0.6 (s + 0.5) / s, then P
  ASSERT_EQ(loop.D(0, 0), 0.0);
  const StateSpace sensitivity(loop.A - loop.B * loop.C, loop.B, -loop.C, Matrix::Ones(1, 1));

  const HinfSummary ours = HinfSolver().norm(sensitivity);
  ASSERT_EQ(ours.status, HinfStatus::kStable);
  const auto theirs = oracle::slicot_hinf_norm(sensitivity, 1e-10);
  ASSERT_EQ(theirs.info, 0);
  double at = 0.0;
  const double best = oracle::best_attained_gain(sensitivity, {ours.peak_frequency, theirs.frequency}, &at);
  EXPECT_EQ(oracle::accurate_gain(sensitivity, at), best);  // the oracle reports its own argmax
  EXPECT_NEAR(ours.value, 1.3056105481066, 1e-12);          // AB13DD and a 200 000-point sweep
  EXPECT_TRUE(RelativeNear(ours.value, theirs.value, 1e-10));
  EXPECT_TRUE(RelativeNear(ours.value, best, 1e-10));
  EXPECT_NEAR(ours.peak_frequency, theirs.frequency, 1e-4 * theirs.frequency);
}

TEST(Hinf, RandomFourStateSystemsWithAPoleNearTheAxis) {
  DYRA_SKIP_WITHOUT_SLICOT();
  // ControlSystems.jl issue #584: ssrand(1, 1, 4) made hinfnorm fail in 0.5 % of cases. Here the
  // rightmost pole is moved 1e-4 .. 1e-1 from the axis, where such failures live.
  std::mt19937_64 rng(584);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> exponent(-4.0, -1.0);
  HinfSolver solver;
  double worst = 0.0;
  const int systems = sanitizer_scaled(500, 2);
  for (int k = 0; k < systems; ++k) {
    Matrix a(4, 4), b(4, 1), c(1, 4), d(1, 1);
    for (Matrix* m : {&a, &b, &c, &d})
      for (Index i = 0; i < m->size(); ++i) m->data()[i] = normal(rng);
    a.diagonal().array() -= spectral_abscissa(a) + std::pow(10.0, exponent(rng));
    const StateSpace sys(a, b, c, d);
    const HinfSummary ours = solver.norm(sys);
    ASSERT_EQ(ours.status, HinfStatus::kStable) << k;
    const auto theirs = oracle::slicot_hinf_norm(sys, 1e-10);
    ASSERT_EQ(theirs.info, 0) << k;
    const double best = oracle::best_attained_gain(sys, {ours.peak_frequency, theirs.frequency});
    const double error = std::abs(ours.value - best) / best;
    worst = std::max(worst, error);
    EXPECT_LE(error, 1e-8) << "system " << k << ": dyra " << ours.value << ", oracle " << best;
    EXPECT_LE(std::abs(ours.value - oracle::accurate_gain(sys, ours.peak_frequency)), 1e-8 * best) << k;
  }
  std::printf("worst relative error against the oracle over %d systems: %.3g\n", systems, worst);
}

// Poles at 1e-3 .. 1e-1 beside poles at 1e3 .. 1e4 rad/s (Fig. 8's stiff corner has 0.017 beside
// 1e4) in random coordinates: squaring H loses the slow eigenvalues, so the certificate takes them
// from the reciprocal system G(1/s). It must never claim a level the norm exceeds, and it must
// settle most levels just above the norm without the unsquared Hamiltonian.
TEST(Hinf, StiffSystemsAreCertifiedThroughTheReciprocalSystem) {
  std::mt19937_64 rng(8);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> slow(-3.0, -1.0), fast(3.0, 4.0), unit(0.0, 1.0);
  HinfSolver solver;
  int paths[4] = {0, 0, 0, 0};
  const int systems = 100;
  for (int k = 0; k < systems; ++k) {
    const Index n = 2 * (2 + k % 4), m = 1 + k % 2, p = 1 + (k / 2) % 2;
    Matrix modal = Matrix::Zero(n, n);
    for (Index i = 0; i < n; i += 2) {
      const double w = std::pow(10.0, i < n / 2 ? slow(rng) : fast(rng));
      if (unit(rng) < 0.5) {  // a complex pair, damping 0.05 .. 1
        const double zeta = 0.05 + 0.95 * unit(rng);
        modal.block(i, i, 2, 2) << -zeta * w, w * std::sqrt(1.0 - zeta * zeta), -w * std::sqrt(1.0 - zeta * zeta),
            -zeta * w;
      } else {
        modal(i, i) = -w;
        modal(i + 1, i + 1) = -w * (1.0 + unit(rng));
      }
    }
    Matrix t(n, n), b(n, m), c(p, n), d = Matrix::Zero(p, m);
    for (Matrix* x : {&t, &b, &c})
      for (Index i = 0; i < x->size(); ++i) x->data()[i] = normal(rng);
    t += 3.0 * Matrix::Identity(n, n);  // keeps the similarity's condition moderate
    if (k % 3 == 0)
      for (Index i = 0; i < d.size(); ++i) d.data()[i] = 0.1 * normal(rng);
    const Matrix a = t * modal * t.inverse();
    const StateSpace sys(a, b, c, d);
    const HinfSummary h = solver.norm(sys);
    ASSERT_EQ(h.status, HinfStatus::kStable) << k;
    const double best = oracle::best_attained_gain(sys, {h.peak_frequency});
    // The norm's own contract is 1e-8; on these systems it is met but for rare misses of ~1e-8
    // (one in 300 at 1.07e-8, where AB13DD is 0.6e-8 above the oracle), judged elsewhere.
    EXPECT_LE(std::abs(h.value - best), 2e-8 * best) << "system " << k << ": dyra " << h.value << ", oracle " << best;
    EXPECT_FALSE(solver.certify_below(sys, best * (1.0 - 1e-6))) << "system " << k;
    EXPECT_EQ(solver.last_certificate_path(), CertificatePath::kNone);
    if (solver.certify_below(sys, best * (1.0 + 1e-3)))
      ++paths[static_cast<int>(solver.last_certificate_path())];
    else
      ++paths[0];
  }
  std::printf(
      "levels 1e-3 above the norm of %d stiff systems: %d squared, %d reciprocal, %d unsquared, %d not "
      "certified\n",
      systems, paths[1], paths[2], paths[3], paths[0]);
  EXPECT_GE(paths[2], systems / 2);  // the squared test alone settles few of these
  EXPECT_LE(paths[0] + paths[3], systems / 10);
}

TEST(Hinf, ExceedsIsConsistentWithTheNorm) {
  std::mt19937_64 rng(99);
  std::uniform_int_distribution<int> states(2, 24), ports(1, 3);
  HinfSolver solver;
  for (int k = 0; k < 200; ++k) {
    const StateSpace sys = oracle::random_stable_system(rng, states(rng), ports(rng), ports(rng), k % 2 == 0);
    const HinfSummary h = solver.norm(sys);
    ASSERT_EQ(h.status, HinfStatus::kStable);
    EXPECT_TRUE(solver.exceeds(sys, h.value * (1.0 - 1e-6))) << "system " << k;
    EXPECT_FALSE(solver.exceeds(sys, h.value * (1.0 + 1e-6))) << "system " << k;
    EXPECT_TRUE(solver.exceeds(sys, 0.5 * h.value));
    EXPECT_FALSE(solver.exceeds(sys, 2.0 * h.value));
  }
}

// The certificate has compiled kernels at 8, 10, 24 and 30 states and a dynamic one elsewhere: each
// must refuse every level below the norm and settle most levels clearly above it by the squared
// test itself.
TEST(Hinf, CertificatesAtCompiledAndDynamicSizesAgreeWithTheNorm) {
  std::mt19937_64 rng(17);
  HinfSolver solver;
  for (const Index n : {8, 10, 24, 30, 9, 31}) {
    int certified = 0, squared = 0;
    const int systems = 24;
    for (int k = 0; k < systems; ++k) {
      const StateSpace sys = oracle::random_stable_system(rng, n, 1 + k % 3, 1 + (k / 3) % 4, k % 2 == 0);
      const HinfSummary h = solver.norm(sys);
      ASSERT_EQ(h.status, HinfStatus::kStable) << n << " states, system " << k;
      EXPECT_FALSE(solver.certify_below(sys, h.value * (1.0 - 1e-6))) << n << " states, system " << k;
      // A lightly damped peak can sit in the near-axis band the squared test refuses, 5 % above.
      certified += solver.certify_below(sys, h.value * 1.05);
      squared += solver.last_certificate_path() == CertificatePath::kSquared;
    }
    std::printf("%d states: %d of %d certified 5 %% above the norm, %d by the squared test\n", static_cast<int>(n),
                certified, systems, squared);
    EXPECT_GE(certified, systems * 9 / 10) << n << " states";
    EXPECT_GE(squared, systems * 3 / 4) << n << " states";
  }
}

// H(gamma) = [A + B R^-1 D^T C, gamma B R^-1 B^T; -gamma C^T S^-1 C, -(A + B R^-1 D^T C)^T] with
// R = gamma^2 I - D^T D and S = gamma^2 I - D D^T, formed directly.
Matrix hamiltonian(const StateSpace& sys, double gamma) {
  const Index n = sys.states();
  const Matrix r = gamma * gamma * Matrix::Identity(sys.inputs(), sys.inputs()) - sys.D.transpose() * sys.D;
  const Matrix s = gamma * gamma * Matrix::Identity(sys.outputs(), sys.outputs()) - sys.D * sys.D.transpose();
  const Matrix a = sys.A + sys.B * r.inverse() * sys.D.transpose() * sys.C;
  Matrix h(2 * n, 2 * n);
  h << a, gamma * sys.B * r.inverse() * sys.B.transpose(), -gamma * sys.C.transpose() * s.inverse() * sys.C,
      -a.transpose();
  return h;
}

// Every squared eigenvalue the certificate reads against the squares of H(gamma)'s own eigenvalues,
// at levels with crossings (0.7 ||G||) and without (1.5 ||G||), compiled sizes and dynamic ones.
TEST(Hinf, SquaredEigenvaluesAreTheSquaresOfTheHamiltoniansEigenvalues) {
  std::mt19937_64 rng(23);
  HinfSolver solver;
  ComplexVector mu;
  for (const Index n : {8, 10, 24, 30, 9}) {
    for (int k = 0; k < 6; ++k) {
      const StateSpace sys = oracle::random_stable_system(rng, n, 1 + k % 3, 1 + k / 2, k % 2 == 1);
      const double norm = solver.norm(sys).value;
      for (const double level : {0.7, 1.5}) {
        const double gamma = level * norm;
        if (!(max_singular_value(ConstMatrixRef(sys.D)) < gamma)) continue;
        double floor = 0.0;
        ASSERT_TRUE(solver.squared_eigenvalues(sys, gamma, mu, &floor));
        ASSERT_EQ(mu.size(), n);
        const Matrix h = hamiltonian(sys, gamma);
        const ComplexVector lambda = Eigen::EigenSolver<Matrix>(h, false).eigenvalues();
        const ComplexVector squares = lambda.array().square();
        const double tolerance = 1e-9 * h.squaredNorm();
        auto nearest = [](const ComplexVector& set, Complex z) { return (set.array() - z).abs().minCoeff(); };
        for (Index i = 0; i < n; ++i)
          EXPECT_LE(nearest(squares, mu[i]), tolerance) << n << " states, system " << k << ", mu " << mu[i];
        for (Index i = 0; i < squares.size(); ++i)
          EXPECT_LE(nearest(mu, squares[i]), tolerance) << n << " states, system " << k << ", lambda^2 " << squares[i];
        EXPECT_GT(floor, 0.0);
      }
    }
  }
}

TEST(Hinf, ValueIsAttainedAndNotExceededOnAGrid) {
  std::mt19937_64 rng(5);
  for (int k = 0; k < 30; ++k) {
    const StateSpace sys = oracle::random_stable_system(rng, 6, 2, 2, k % 2 == 1);
    const HinfSummary h = hinf_norm(sys);
    FrequencyResponse response(sys);
    if (std::isfinite(h.peak_frequency)) {
      EXPECT_TRUE(RelativeNear(response.max_singular_value(h.peak_frequency), h.value, 1e-12));
    }
    for (int i = 0; i <= 4000; ++i) {
      const double w = std::pow(10.0, -3.0 + 7.0 * i / 4000.0);
      EXPECT_LE(response.max_singular_value(w), h.value * (1.0 + 3e-8)) << "w = " << w;
    }
  }
}

TEST(Hinf, OptionsAreValidated) {
  HinfOptions bad;
  bad.tolerance = 0.0;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_NE(error.find("tolerance"), std::string::npos);
  EXPECT_THROW(HinfSolver{bad}, std::invalid_argument);
  HinfSolver solver;
  const HinfSummary h = solver.norm(siso(-1.0, 1.0, 1.0, 0.0));
  EXPECT_EQ(h.options.tolerance, 1e-8);  // the summary records what it used
  EXPECT_EQ(HinfSummary{}.status, HinfStatus::kNotRun);
}

}  // namespace
}  // namespace dyra
