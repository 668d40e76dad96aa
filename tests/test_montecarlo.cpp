#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "dyra/core/montecarlo.hpp"
#include "dyra/io/config.hpp"
#include "random_systems.hpp"
#include "sanitizers.hpp"
#include "slicot_oracle.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

Config elbow(const std::string& name, std::vector<std::string> overrides = {}) {
  return load_config(std::string(DYRA_SOURCE_DIR) + "/configs/elbow_" + name + ".toml", overrides);
}

TEST(RequiredSamples, MatchesProposition5) {
  EXPECT_EQ(required_samples(0.9999, 1e-4), 92099u);
  EXPECT_EQ(required_samples(0.999, 1e-4), 9206u);
  EXPECT_EQ(required_samples(0.99, 1e-4), 917u);
  EXPECT_EQ(required_samples(0.5, 0.25), 2u);  // ln 4 / ln 2 = 2 exactly: no spurious ceiling
  EXPECT_THROW(required_samples(1.0, 1e-4), std::invalid_argument);
  EXPECT_THROW(required_samples(0.9, 0.0), std::invalid_argument);
}

TEST(MonteCarlo, PerfectFeedbackLinearizationGivesExactlyZero) {
  const Config c = elbow("pfl");
  MonteCarloOptions o = c.monte_carlo;
  o.samples = 500;
  const MonteCarloSummary s = run_monte_carlo(c.make_model(), c.bounds, o);
  EXPECT_EQ(s.status, MonteCarloStatus::kFinite);
  EXPECT_EQ(s.gamma_hat, 0.0);
  EXPECT_EQ(s.unstable, 0u);
  EXPECT_TRUE(std::isinf(s.q_bound));
}

TEST(MonteCarlo, GravityCompensationAndNoInverseDynamicsAreUnstable) {
  for (const char* name : {"gc", "nid"}) {
    const Config c = elbow(name);
    MonteCarloOptions o = c.monte_carlo;
    o.samples = 1000;
    const MonteCarloSummary s = run_monte_carlo(c.make_model(), c.bounds, o);
    EXPECT_EQ(s.status, MonteCarloStatus::kUnstable) << name;
    EXPECT_TRUE(std::isinf(s.gamma_hat)) << name;
    EXPECT_GT(s.unstable, 0u) << name;
    EXPECT_EQ(s.q_bound, 0.0) << name;
  }
}

// Serial reference: every sample's norm with a fresh workspace, no thread pool.
MonteCarloSummary serial_reference(const DualYoulaModel& model, const UncertaintyBounds& bounds,
                                   const MonteCarloOptions& o) {
  MonteCarloSummary r;
  r.samples = o.sample_count();
  r.gamma_hat = -1;
  const DeltaSampler sampler(model.uncertainty(), o.seed);
  SampleWorkspace ws(model, o.hinf);
  bool first_unstable_set = false;
  for (std::uint64_t i = 0; i < r.samples; ++i) {
    sampler.sample(i, bounds, ws.sampler, ws.delta);
    const SampleEvaluation e = evaluate_sample(model, ws.delta, ws);
    if (!e.stable) {
      ++r.unstable;
      if (!first_unstable_set) r.worst_index = i, first_unstable_set = true;
      continue;
    }
    if (e.hinf.value > r.gamma_hat && !first_unstable_set) r.gamma_hat = e.hinf.value, r.worst_index = i;
  }
  if (r.unstable) r.gamma_hat = std::numeric_limits<double>::infinity();
  return r;
}

TEST(MonteCarlo, ResultsAreIdenticalForAnyThreadCountAndEqualTheSerialReference) {
  for (const char* name : {"aid", "sid", "ds"}) {
    const Config c = elbow(name);
    const DualYoulaModel model = c.make_model();
    MonteCarloOptions o = c.monte_carlo;
    o.samples = 3000;
    o.seed = 77;
    const MonteCarloSummary ref = serial_reference(model, c.bounds, o);
    for (int threads : {1, 2, 3}) {
      o.threads = threads;
      const MonteCarloSummary s = run_monte_carlo(model, c.bounds, o);
      EXPECT_EQ(s.gamma_hat, ref.gamma_hat) << name << ", " << threads << " threads";
      EXPECT_EQ(s.worst_index, ref.worst_index) << name << ", " << threads << " threads";
      EXPECT_EQ(s.unstable, ref.unstable) << name << ", " << threads << " threads";
      EXPECT_EQ(s.threads, threads);
    }
  }
}

TEST(MonteCarlo, KeepBestListsEqualTheSerialRankingForAnyThreadCount) {
  const Config c = elbow("aid", {"uncertainty.alpha_M=0.6", "uncertainty.alpha_Psi=30"});
  const DualYoulaModel model = c.make_model();
  MonteCarloOptions o = c.monte_carlo;
  o.samples = 1500;
  o.seed = 5;
  o.keep_best = 6;
  // Serial ranking of every norm and abscissa.
  const DeltaSampler sampler(model.uncertainty(), o.seed);
  SampleWorkspace ws(model, o.hinf);
  std::vector<std::pair<double, std::uint64_t>> norms, abscissae;
  for (std::uint64_t i = 0; i < o.samples; ++i) {
    sampler.sample(i, c.bounds, ws.sampler, ws.delta);
    const SampleEvaluation e = evaluate_sample(model, ws.delta, ws);
    ASSERT_TRUE(e.stable);
    norms.push_back({-e.hinf.value, i});
    abscissae.push_back({-e.hinf.spectral_abscissa, i});
  }
  std::sort(norms.begin(), norms.end());
  std::sort(abscissae.begin(), abscissae.end());
  for (int threads : {1, 2, 3}) {
    o.threads = threads;
    const MonteCarloSummary s = run_monte_carlo(model, c.bounds, o);
    ASSERT_EQ(s.best_norms.size(), 6u);
    ASSERT_EQ(s.best_abscissae.size(), 6u);
    for (std::size_t k = 0; k < 6; ++k) {
      EXPECT_EQ(s.best_norms[k].index, norms[k].second) << threads << " threads, rank " << k;
      EXPECT_EQ(s.best_norms[k].value, -norms[k].first) << threads << " threads, rank " << k;
      EXPECT_EQ(s.best_abscissae[k].index, abscissae[k].second) << threads << " threads, rank " << k;
      EXPECT_EQ(s.best_abscissae[k].value, -abscissae[k].first) << threads << " threads, rank " << k;
    }
    EXPECT_EQ(s.worst_index, norms[0].second);
    EXPECT_LT(s.norms_computed, o.samples / 4) << "the certificates still settle most samples";
  }
}

TEST(MonteCarlo, WorstDeltaReproducesGammaHat) {
  const Config c = elbow("aid");
  const DualYoulaModel model = c.make_model();
  MonteCarloOptions o = c.monte_carlo;
  o.samples = 2000;
  const MonteCarloSummary s = run_monte_carlo(model, c.bounds, o);
  ASSERT_EQ(s.status, MonteCarloStatus::kFinite);
  SampleWorkspace ws(model, o.hinf);
  const SampleEvaluation e = evaluate_sample(model, s.worst_delta, ws);
  EXPECT_EQ(e.hinf.value, s.gamma_hat);
  EXPECT_EQ(e.hinf.peak_frequency, s.peak_frequency);
  const std::vector<double> norms = block_norms(model.uncertainty(), s.worst_delta);
  EXPECT_LE(norms[0], c.bounds.alpha_M() * (1 + 1e-14));
  EXPECT_LE(norms[1], c.bounds.alpha_Psi() * (1 + 1e-14));
}

TEST(MonteCarlo, AnOverflowingLoopIsAFailureNotAnInstability) {
  const Config c = elbow("aid");
  const DualYoulaModel model = c.make_model();
  MonteCarloOptions o = c.monte_carlo;
  o.samples = 200;
  const MonteCarloSummary s = run_monte_carlo(model, c.bounds, o);
  SampleWorkspace ws(model, o.hinf);
  for (double scale : {1e300, 1e307}) {
    const Matrix huge = s.worst_delta * scale;
    const SampleEvaluation e = evaluate_sample(model, huge, ws);
    EXPECT_FALSE(e.stable);
    EXPECT_TRUE(e.settled);
    if (ws.dual_youla.loop_block.allFinite()) {
      // A finite A_bar with Re(lambda) ~ 1e301: within the relative margin of ||A_bar|| ~ 1e311, so
      // marginal by the rule; either way not stable and not a failure.
      EXPECT_TRUE(e.hinf.status == HinfStatus::kUnstable || e.hinf.status == HinfStatus::kMarginal) << scale;
      EXPECT_GT(e.hinf.spectral_abscissa, 0.0);
    } else {
      EXPECT_EQ(e.hinf.status, HinfStatus::kFailed) << scale;
      EXPECT_TRUE(std::isnan(e.hinf.spectral_abscissa));
    }
  }
  EXPECT_FALSE(ws.dual_youla.loop_block.allFinite());  // 1e307 overflows: the case under test happened
}

TEST(MonteCarlo, PolesWithinTheMarginAreCountedMarginalAndAgainstStability) {
  // Gravity compensation destabilizes many samples; with a 5e-3 relative margin, those with a pole
  // within 5e-3 ||A_bar||_F of the axis (either side) are marginal. The engine's counts equal an
  // independent count on A_bar's eigenvalues, for any thread count and both engines.
  const Config c = elbow("gc", {"hinf.stability_margin=5e-3"});
  const DualYoulaModel model = c.make_model();
  MonteCarloOptions o = c.monte_carlo;
  o.samples = 2000;
  const DeltaSampler sampler(model.uncertainty(), o.seed);
  SampleWorkspace ws(model, o.hinf);
  std::uint64_t unstable = 0, marginal = 0;
  for (std::uint64_t i = 0; i < o.samples; ++i) {
    sampler.sample(i, c.bounds, ws.sampler, ws.delta);
    check_sample(model, ws.delta, ws);
    const Matrix& a = ws.dual_youla.loop_block;
    const double abscissa = Eigen::EigenSolver<Matrix>(a, false).eigenvalues().real().maxCoeff();
    const double margin = 5e-3 * a.norm();
    if (!(abscissa < -margin)) ++unstable;
    if (std::abs(abscissa) < margin) ++marginal;
  }
  ASSERT_GT(marginal, 0u);
  ASSERT_LT(marginal, unstable);  // both kinds occur
  for (MonteCarloMethod method : {MonteCarloMethod::kCertified, MonteCarloMethod::kReference})
    for (int threads : {1, 2}) {
      o.method = method;
      o.threads = threads;
      const MonteCarloSummary s = run_monte_carlo(model, c.bounds, o);
      EXPECT_EQ(s.status, MonteCarloStatus::kUnstable);
      EXPECT_EQ(s.unstable, unstable) << threads;
      EXPECT_EQ(s.marginal, marginal) << threads;
    }
}

TEST(MonteCarlo, GammaGrowsWithTheBoundsUnderCommonRandomNumbers) {
  // Same unit samples scaled up: the AID estimate at doubled bounds cannot be smaller on this grid.
  const Config small = elbow("aid");
  const Config big = elbow("aid", {"uncertainty.alpha_M=0.4", "uncertainty.alpha_Psi=20"});
  MonteCarloOptions o = small.monte_carlo;
  o.samples = 1000;
  const double g_small = run_monte_carlo(small.make_model(), small.bounds, o).gamma_hat;
  const double g_big = run_monte_carlo(big.make_model(), big.bounds, o).gamma_hat;
  EXPECT_GT(g_big, g_small);
}

TEST(MonteCarlo, OptionsAreValidated) {
  MonteCarloOptions o;
  o.p = 1.5;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("sampling.p"), std::string::npos);
  const Config c = elbow("aid");
  EXPECT_THROW(run_monte_carlo(c.make_model(), {-1.0, 0.0}, c.monte_carlo), std::invalid_argument);
  EXPECT_EQ(MonteCarloSummary{}.status, MonteCarloStatus::kNotRun);
}

}  // namespace
}  // namespace dyra

namespace dyra {
namespace {

struct ExactnessPoint {
  const char* config;
  double alpha_m, alpha_psi, kp, kd;
};

// The certified engine against the reference (every norm) on the same seed: gamma_hat, worst index
// and unstable count must agree to 1e-9 relative (they agree exactly by construction).
TEST(CertifiedEngine, EqualsTheReferenceOverManyPoints) {
  const ExactnessPoint points[] = {
      {"aid", 0.2523, 9.092, 1000, 63.3},    {"aid", 0.05, 0.0, 1000, 63.3},    {"aid", 0.5, 0.0, 1000, 63.3},
      {"aid", 0.8, 0.0, 1000, 63.3},         {"aid", 0.84, 0.0, 1000, 63.3},    {"aid", 0.86, 0.0, 1000, 63.3},
      {"aid", 0.0, 30.0, 1000, 63.3},        {"aid", 0.0, 60.0, 1000, 63.3},    {"aid", 0.0, 64.0, 1000, 63.3},
      {"aid", 0.3, 40.0, 1000, 63.3},        {"aid", 0.2523, 9.092, 200, 10},   {"aid", 0.2523, 9.092, 20000, 300},
      {"aid", 0.2523, 9.092, 1000, 8},       {"aid", 0.2523, 9.092, 5000, 20},  {"aid", 0.6457, 59.37, 30000, 2000},
      {"aid", 0.2523, 9.092, 24, 6000},  // stiff: a pole near 0 beside a fast one
      {"aid_filtered", 0.2523, 9.092, 0, 0}, {"aid_filtered", 0.6, 20.0, 0, 0},
  };
  for (const ExactnessPoint& pt : points) {
    std::vector<std::string> overrides = {fmt::format("uncertainty.alpha_M={}", pt.alpha_m),
                                          fmt::format("uncertainty.alpha_Psi={}", pt.alpha_psi)};
    if (pt.kp > 0) {
      overrides.push_back(fmt::format("controller.Kp={}", pt.kp));
      overrides.push_back(fmt::format("controller.Kd={}", pt.kd));
    }
    const Config c = elbow(pt.config, overrides);
    const DualYoulaModel model = c.make_model();
    MonteCarloOptions o = c.monte_carlo;
    o.samples = sanitizer_scaled(1500);
    o.seed = 3;
    o.method = MonteCarloMethod::kReference;
    const MonteCarloSummary ref = run_monte_carlo(model, c.bounds, o);
    o.method = MonteCarloMethod::kCertified;
    const MonteCarloSummary fast = run_monte_carlo(model, c.bounds, o);
    const std::string where =
        fmt::format("{} aM={} aPsi={} Kp={} Kd={}", pt.config, pt.alpha_m, pt.alpha_psi, pt.kp, pt.kd);
    EXPECT_EQ(fast.status, ref.status) << where;
    EXPECT_EQ(fast.unstable, ref.unstable) << where;
    EXPECT_EQ(fast.worst_index, ref.worst_index) << where;
    if (std::isfinite(ref.gamma_hat)) {
      EXPECT_TRUE(testing::RelativeNear(fast.gamma_hat, ref.gamma_hat, 1e-9)) << where;
      EXPECT_EQ(fast.gamma_hat, ref.gamma_hat) << where << " (exact equality expected)";
      EXPECT_LT(fast.norms_computed, ref.norms_computed) << where;
    } else {
      EXPECT_TRUE(std::isinf(fast.gamma_hat)) << where;
    }
  }
}

// Runs both engines on `samples` samples of a config; expects the same answer and returns the
// certified engine's summary.
MonteCarloSummary expect_certified_equals_reference(const std::string& config,
                                                    const std::vector<std::string>& overrides, std::uint64_t samples) {
  const Config c = load_config(std::string(DYRA_SOURCE_DIR) + "/configs/" + config, overrides);
  const DualYoulaModel model = c.make_model();
  MonteCarloOptions o = c.monte_carlo;
  o.samples = samples;
  o.method = MonteCarloMethod::kReference;
  const MonteCarloSummary ref = run_monte_carlo(model, c.bounds, o);
  o.method = MonteCarloMethod::kCertified;
  const MonteCarloSummary fast = run_monte_carlo(model, c.bounds, o);
  EXPECT_EQ(fast.gamma_hat, ref.gamma_hat) << config;
  EXPECT_EQ(fast.worst_index, ref.worst_index) << config;
  EXPECT_EQ(fast.unstable, ref.unstable) << config;
  return fast;
}

TEST(CertifiedEngine, EqualsTheReferenceOnTheP560) { expect_certified_equals_reference("p560.toml", {}, 400); }

// Fig. 8 AID's slowest cells (poles at 0.017 beside 1e4 rad/s) are certified through the reciprocal
// system: the answer must be the reference engine's to the last digit.
TEST(CertifiedEngine, EqualsTheReferenceOnStiffFigure8Cells) {
  for (const char* kd : {"controller.Kd=10000", "controller.Kd=4923.882"}) {
    const MonteCarloSummary fast =
        expect_certified_equals_reference("fig8_aid.toml", {"controller.Kp=170.9975", kd}, 3000);
    EXPECT_LT(fast.norms_computed, 50u) << kd;
  }
}

TEST(MonteCarlo, StiffFigure8CornerSamplesReachTheOraclesPeak) {
  DYRA_SKIP_WITHOUT_SLICOT();
  // Fig. 8's corner Kp = 10, Kd = 10 000: S(Delta) has poles at 1e-3 and 1e4 rad/s and peaks near
  // 1e-3, where the unbalanced Hamiltonian (||H|| ~ 1e6..4e8) put the crossings 1e-8..7e-5 off the
  // axis: the norm came out up to 3e-5 low and the certificate claimed levels the norm exceeds. The
  // worst samples of AID (76702) and SID/DS (8221; 75319 was reported before) against AB13DD and
  // the long-double oracle.
  const std::pair<const char*, std::uint64_t> cases[] = {
      {"aid", 76702}, {"sid", 8221}, {"sid", 75319}, {"ds", 8221}, {"ds", 75319}};
  for (const auto& [name, index] : cases) {
    const Config c = load_config(std::string(DYRA_SOURCE_DIR) + "/configs/fig8_" + name + ".toml",
                                 {"controller.Kp=10", "controller.Kd=10000"});
    const DualYoulaModel model = c.make_model();
    SampleWorkspace ws(model, c.monte_carlo.hinf);
    const DeltaSampler sampler(model.uncertainty(), c.monte_carlo.seed);
    sampler.sample(index, c.bounds, ws.sampler, ws.delta);
    const SampleEvaluation e = evaluate_sample(model, ws.delta, ws);
    const std::string where = fmt::format("{} sample {}", name, index);
    ASSERT_TRUE(e.stable) << where;
    const StateSpace& sys = ws.dual_youla.system;
    const auto slicot = oracle::slicot_hinf_norm(sys, 1e-10);
    ASSERT_EQ(slicot.info, 0) << where;
    const double best = oracle::best_attained_gain(sys, {e.hinf.peak_frequency, slicot.frequency});
    EXPECT_LE(std::abs(e.hinf.value - best), 1e-8 * best) << where << ": dyra " << e.hinf.value << ", oracle " << best;
    EXPECT_LE(std::abs(e.hinf.value - best), std::max(std::abs(slicot.value - best), 1e-7 * best))
        << where << ": dyra " << e.hinf.value << ", AB13DD " << slicot.value << ", oracle " << best;
    // The certificate must not claim a level the norm exceeds (it did, at 3e-5 below, on DS 8221).
    HinfSolver certifier(c.monte_carlo.hinf);
    EXPECT_FALSE(certifier.certify_below(sys, best * (1.0 - 1e-6))) << where;
    std::printf("%s: dyra %.12g  AB13DD %.12g  oracle %.12g\n", where.c_str(), e.hinf.value, slicot.value, best);
  }
}

TEST(CertifiedEngine, StopAtFirstUnstableIsDeterministic) {
  const Config c = elbow("sid");
  const DualYoulaModel model = c.make_model();
  MonteCarloOptions o = c.monte_carlo;
  o.samples = 5000;
  const MonteCarloSummary all = run_monte_carlo(model, c.bounds, o);
  o.stop_at_first_unstable = true;
  for (int threads : {1, 2}) {
    o.threads = threads;
    const MonteCarloSummary first = run_monte_carlo(model, c.bounds, o);
    EXPECT_TRUE(std::isinf(first.gamma_hat));
    EXPECT_EQ(first.worst_index, all.worst_index);  // the lowest unstable index
    EXPECT_EQ(first.unstable, 1u);
    EXPECT_EQ(first.samples_checked, all.worst_index + 1);
    EXPECT_TRUE(first.stopped_early);
  }
  EXPECT_GT(all.unstable, 1u);
  EXPECT_FALSE(all.stopped_early);
}

}  // namespace
}  // namespace dyra
