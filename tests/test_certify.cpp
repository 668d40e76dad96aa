#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dyra/core/montecarlo.hpp"
#include "dyra/io/config.hpp"
#include "dyra/search/certify.hpp"
#include "dyra/search/refine.hpp"
#include "oracles.hpp"
#include "sanitizers.hpp"
#include "slicot_oracle.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

using testing::RelativeNear;

Config elbow(std::vector<std::string> overrides = {}) {
  return load_config(std::string(DYRA_SOURCE_DIR) + "/configs/elbow_aid.toml", overrides);
}

DualYoulaModel single_joint(double kp, double kd) {
  PlantOptions options;
  options.dof = 1;
  return DualYoulaModel(make_manipulator_plant(options),
                        make_pd({Vector::Constant(1, kp), Vector::Constant(1, kd), Vector::Zero(1)}));
}

TEST(Certify, SingleBlockStabilityRadiusIsExact) {
  // One joint, Delta_Psi = 0: one scalar delta on u -> w_M, so the loop is s^2 + (1 + delta)(Kd s + Kp).
  // For complex or time-varying delta the small-gain test is exact: a certificate exists iff alpha is
  // below the radius min_w |w^2 / (Kp + j w Kd) - 1| (the crossing curve; a real delta needs 1).
  const double kp = 100.0, kd = 20.0;
  auto distance = [&](double w) { return std::abs(w * w / std::complex<double>(kp, w * kd) - 1.0); };
  double radius = 1e300, at = 0;
  for (int i = 1; i <= 100000; ++i)
    if (distance(1e-3 * i) < radius) radius = distance(1e-3 * i), at = 1e-3 * i;
  double a = at - 1e-3, b = at + 1e-3;
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int i = 0; i < 200; ++i) {
    const double c = b - r * (b - a), d = a + r * (b - a);
    if (distance(c) < distance(d)) {
      b = d;
    } else {
      a = c;
    }
  }
  radius = distance(0.5 * (a + b));
  ASSERT_LT(radius, 1.0);
  const DualYoulaModel model = single_joint(kp, kd);
  const CertifySummary inside = certify_upper_bound(model, {radius * (1 - 1e-6), 0.0});
  EXPECT_EQ(inside.status, CertifyStatus::kCertified);
  EXPECT_TRUE(std::isfinite(inside.gamma_upper));
  const CertifySummary outside = certify_upper_bound(model, {radius * (1 + 1e-6), 0.0});
  EXPECT_EQ(outside.status, CertifyStatus::kNoCertificate);
  // robust_stability_value = alpha ||t11||_inf, and ||t11||_inf = 1 / radius.
  EXPECT_TRUE(RelativeNear(inside.robust_stability_value, 1 - 1e-6, 1e-8));
}

TEST(Certify, SingleBlockBoundIsTheBestConstantScalingAndDominatesTheComplexWorstCase) {
  const DualYoulaModel model = single_joint(100.0, 20.0);
  for (double alpha : {0.2, 0.5, 0.8}) {
    const CertifySummary s = certify_upper_bound(model, {alpha, 0.0});
    ASSERT_EQ(s.status, CertifyStatus::kCertified) << alpha;
    // No scaling on a fine grid certifies 1e-5 below gamma_upper: the optimizer found the best d.
    const StateSpace t = model.uncertainty_channel();
    double best = 1e300;
    for (int i = 0; i <= 4000; ++i) {
      const double d = s.scalings[0] * std::exp(-4.0 + 8.0 * i / 4000.0);
      best = std::min(best, hinf_norm(scaled_channel(model, {alpha, 0.0}, s.gamma_upper * (1 - 1e-5), {d, 0.0})).value);
    }
    EXPECT_GT(best, 1.0) << "alpha_M = " << alpha;
    // The worst constant complex delta, frequency by frequency: alpha ||T21|| |T12| / (1 - alpha |t11|).
    const Index nz = model.plant().uncertainty_outputs(), nw = model.plant().uncertainty_inputs();
    FrequencyResponse response(t);
    ComplexMatrix tw;
    double complex_worst = 0;
    for (int i = 0; i <= 20000; ++i) {
      response.evaluate(std::pow(10.0, -2.0 + 6.0 * i / 20000.0), tw);
      const double t11 = std::abs(tw(0, 0)), t12 = std::abs(tw(0, nw));
      const double t21 = tw.block(nz, 0, tw.rows() - nz, 1).norm();
      complex_worst = std::max(complex_worst, alpha * t21 * t12 / (1.0 - alpha * t11));
    }
    EXPECT_GE(s.gamma_upper, complex_worst) << alpha;
    // And the real scalar's worst case (refinement) is below both.
    MonteCarloOptions mc;
    mc.samples = 200;
    const RefineSummary real = refine_worst_case(model, {alpha, 0.0}, mc, {});
    EXPECT_LE(real.gamma_lower, complex_worst * (1 + 1e-9));
  }
}

TEST(Certify, ElbowAidBoundMeetsTheRefinedLowerBound) {
  // For the AID bounds the constant-scaling bound is tight: it meets refinement's witness.
  const Config c = elbow();
  const DualYoulaModel model = c.make_model();
  const CertifySummary s = certify_upper_bound(model, c.bounds);
  MonteCarloOptions mc = c.monte_carlo;
  mc.samples = 2000;
  const RefineSummary r = refine_worst_case(model, c.bounds, mc, {});
  ASSERT_EQ(s.status, CertifyStatus::kCertified);
  EXPECT_GE(s.gamma_upper, r.gamma_lower);
  EXPECT_LE(s.gamma_upper, r.gamma_lower * (1 + 1e-6));
}

TEST(Certify, UpperBoundDominatesEverySampleOnRandomPoints) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> am(0.02, 0.45), ap(0.5, 30.0);
  int certified = 0;
  // Each point is a full certificate search (its Monte Carlo check is cheap): three under the
  // sanitizers, where the ten took 77 s and five 52 s.
  const int points = sanitizer_scaled(10, 4);
  for (int point = 0; point < points; ++point) {
    const double alpha_m = am(rng), alpha_psi = ap(rng);
    const Config c =
        elbow({fmt::format("uncertainty.alpha_M={}", alpha_m), fmt::format("uncertainty.alpha_Psi={}", alpha_psi)});
    const DualYoulaModel model = c.make_model();
    const CertifySummary s = certify_upper_bound(model, c.bounds);
    MonteCarloOptions mc = c.monte_carlo;
    mc.samples = sanitizer_scaled(10000, 10);
    mc.seed = 1000 + point;
    const MonteCarloSummary sampled = run_monte_carlo(model, c.bounds, mc);
    if (s.status != CertifyStatus::kCertified) continue;
    ++certified;
    ASSERT_EQ(sampled.status, MonteCarloStatus::kFinite) << "a certified point cannot have an unstable sample";
    EXPECT_GE(s.gamma_upper, sampled.gamma_hat) << alpha_m << ", " << alpha_psi;
    EXPECT_LT(s.hinf_scaled, 1.0);
  }
  EXPECT_GE(certified, points - 2) << "the AID region should be certified at most of these points";
}

TEST(Certify, CertificateIsReverifiedBySlicot) {
  DYRA_SKIP_WITHOUT_SLICOT();
  for (const auto& overrides : std::vector<std::vector<std::string>>{
           {}, {"uncertainty.alpha_M=0", "uncertainty.alpha_Psi=30"}, {"uncertainty.alpha_Psi=0"}}) {
    const Config c = elbow(overrides);
    const DualYoulaModel model = c.make_model();
    const CertifySummary s = certify_upper_bound(model, c.bounds);
    ASSERT_EQ(s.status, CertifyStatus::kCertified);
    const StateSpace scaled = scaled_channel(model, c.bounds, s.gamma_upper, s.scalings);
    // AB13DD at its usual tolerance. (At 1e-10 and above it returns sigma_max(D) = 0.93 for the AID
    // certificate although sigma_max(G(36.84 j)) = 1 - 7e-9 by a dense solve: it misses the peak.)
    const oracle::SlicotResult ab13dd = oracle::slicot_hinf_norm(scaled, 1e-7);
    ASSERT_EQ(ab13dd.info, 0);
    EXPECT_LT(ab13dd.value, 1.0);
    EXPECT_TRUE(RelativeNear(ab13dd.value, s.hinf_scaled, 2e-7));
    // A dense-LU frequency sweep of the scaled system stays below 1 too.
    double sweep = 0.0;
    for (int i = 0; i <= 4000; ++i) {
      const double w = std::pow(10.0, -2.0 + 7.0 * i / 4000.0);
      sweep = std::max(sweep, max_singular_value(oracle::transfer(scaled, Complex(0.0, w))));
    }
    EXPECT_LT(sweep, 1.0);
    EXPECT_GT(sweep, 1.0 - 1e-3) << "the certificate is tight: the scaled norm is just below 1";
  }
}

TEST(Certify, NoCertificateWhenRobustStabilityFailsAndInfiniteBoundsReportIt) {
  // alpha_Psi = 70 > Kd: a diagonal Delta_Psi destabilizes, so no certificate can exist.
  const Config c = elbow({"uncertainty.alpha_M=0", "uncertainty.alpha_Psi=70"});
  const CertifySummary s = certify_upper_bound(c.make_model(), c.bounds);
  EXPECT_EQ(s.status, CertifyStatus::kNoCertificate);
  EXPECT_TRUE(std::isinf(s.gamma_upper));
  EXPECT_EQ(s.q_bound, 0.0);
  EXPECT_GE(s.robust_stability_value, 1.0);
}

TEST(Certify, NoUncertaintyGivesZero) {
  const Config c = elbow({"uncertainty.alpha_M=0", "uncertainty.alpha_Psi=0"});
  const CertifySummary s = certify_upper_bound(c.make_model(), c.bounds);
  EXPECT_EQ(s.status, CertifyStatus::kCertified);
  EXPECT_EQ(s.gamma_upper, 0.0);
}

TEST(ClopperPearson, MatchesClosedFormsAndATabulatedInterval) {
  EXPECT_NEAR(regularized_incomplete_beta(0.3, 1.0, 1.0), 0.3, 1e-15);
  EXPECT_NEAR(regularized_incomplete_beta(0.3, 4.0, 1.0), std::pow(0.3, 4), 1e-15);
  EXPECT_NEAR(regularized_incomplete_beta(0.3, 1.0, 7.0), 1.0 - std::pow(0.7, 7), 1e-14);
  EXPECT_NEAR(regularized_incomplete_beta(0.5, 30.0, 30.0), 0.5, 1e-13);
  const ProportionInterval mid = clopper_pearson(5, 10);
  EXPECT_NEAR(mid.lower, 0.187086, 1e-6);
  EXPECT_NEAR(mid.upper, 0.812914, 1e-6);
  const std::uint64_t n = 92099;
  const ProportionInterval none = clopper_pearson(0, n);
  EXPECT_EQ(none.lower, 0.0);
  EXPECT_TRUE(RelativeNear(none.upper, 1.0 - std::pow(0.025, 1.0 / n), 1e-9));
  const ProportionInterval all = clopper_pearson(n, n);
  EXPECT_TRUE(RelativeNear(all.lower, std::pow(0.025, 1.0 / n), 1e-12));
  EXPECT_EQ(all.upper, 1.0);
  const ProportionInterval some = clopper_pearson(5274, n);
  EXPECT_LT(some.lower, 5274.0 / n);
  EXPECT_GT(some.upper, 5274.0 / n);
  EXPECT_THROW(clopper_pearson(3, 2), std::invalid_argument);
}

}  // namespace
}  // namespace dyra
