#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "dyra/io/config.hpp"
#include "dyra/search/bracket.hpp"
#include "dyra/search/certify.hpp"
#include "dyra/search/refine.hpp"

namespace dyra {
namespace {

Config elbow(const std::string& name, std::vector<std::string> overrides = {}) {
  overrides.push_back("sampling.samples=3000");
  return load_config(std::string(DYRA_SOURCE_DIR) + "/configs/" + name + ".toml", overrides);
}

BracketOptions options_for(const Config& config, int threads) {
  BracketOptions options;
  options.monte_carlo = config.monte_carlo;
  options.monte_carlo.threads = threads;
  options.refine.threads = threads;
  return options;
}

TEST(Bracket, EqualsRefinementAndCertificateRunAlone) {
  const Config config = elbow("elbow_aid");
  const DualYoulaModel model = config.make_model();
  const BracketSummary b = bracket_gamma(model, config.bounds, options_for(config, 2));
  RefineOptions refine;
  refine.threads = 2;
  MonteCarloOptions monte_carlo = config.monte_carlo;
  monte_carlo.threads = 2;
  const RefineSummary r = refine_worst_case(model, config.bounds, monte_carlo, refine);
  const CertifySummary c = certify_upper_bound(model, config.bounds);
  EXPECT_EQ(b.gamma_lower, r.gamma_lower);
  EXPECT_EQ(b.gamma_hat, r.monte_carlo.gamma_hat);
  EXPECT_EQ(b.gamma_upper, c.gamma_upper);
  EXPECT_EQ(b.q_bound_certified, c.q_bound);
  EXPECT_EQ(b.q_bound_probabilistic, r.monte_carlo.q_bound);
  EXPECT_EQ(b.q_bound_limit, 1.0 / r.gamma_lower);
  EXPECT_EQ(first_difference(b.refine.monte_carlo, r.monte_carlo), "");
  // Algorithm 1 inside the bracket is Algorithm 1 run alone.
  const MonteCarloSummary alone = run_monte_carlo(model, config.bounds, monte_carlo);
  EXPECT_EQ(b.gamma_hat, alone.gamma_hat);
  EXPECT_EQ(b.refine.monte_carlo.worst_index, alone.worst_index);
}

TEST(Bracket, OrdersTheBoundsAndFlagsAnUnderestimatingSample) {
  // Table C1's AID loop: the 3 000-sample maximum is below the refined witness, which the
  // certificate meets (README, "Main job").
  const Config config = elbow("elbow_aid");
  const BracketSummary b = bracket_gamma(config.make_model(), config.bounds, options_for(config, 2));
  EXPECT_FALSE(b.destabilizing);
  EXPECT_LE(b.gamma_hat, b.gamma_lower);
  EXPECT_LE(b.gamma_lower, b.gamma_upper);
  EXPECT_LT((b.gamma_upper - b.gamma_lower) / b.gamma_lower, 1e-6);
  EXPECT_EQ(b.sampling_underestimates, b.gamma_hat < b.gamma_lower);
  EXPECT_TRUE(b.sampling_underestimates);
  EXPECT_EQ(b.unstable, 0u);
  EXPECT_EQ(b.samples_checked, 3000u);
  EXPECT_EQ(b.unstable_fraction, 0.0);
  EXPECT_EQ(b.unstable_fraction_ci95[0], 0.0);
  // Clopper-Pearson upper end for 0 of n: 1 - (alpha/2)^(1/n).
  EXPECT_NEAR(b.unstable_fraction_ci95[1], 1.0 - std::pow(0.025, 1.0 / 3000.0), 1e-12);
}

TEST(Bracket, ADestabilizingDeltaClosesTheBracketAtInfinity) {
  const Config config = elbow("elbow_sid");
  const BracketSummary b = bracket_gamma(config.make_model(), config.bounds, options_for(config, 2));
  EXPECT_TRUE(b.destabilizing);
  EXPECT_TRUE(std::isinf(b.gamma_lower));
  EXPECT_TRUE(std::isinf(b.gamma_hat));
  EXPECT_TRUE(std::isinf(b.gamma_upper));
  EXPECT_EQ(b.q_bound_limit, 0.0);
  EXPECT_EQ(b.q_bound_certified, 0.0);
  EXPECT_GT(b.unstable, 0u);
  EXPECT_GT(b.unstable_fraction_ci95[0], 0.0);
  EXPECT_LT(b.unstable_fraction_ci95[0], b.unstable_fraction);
  EXPECT_GT(b.unstable_fraction_ci95[1], b.unstable_fraction);
  EXPECT_FALSE(b.sampling_underestimates);
}

TEST(Bracket, DoesNotDependOnTheThreadCount) {
  const Config config = elbow("elbow_aid");
  const DualYoulaModel model = config.make_model();
  const BracketSummary one = bracket_gamma(model, config.bounds, options_for(config, 1));
  const BracketSummary two = bracket_gamma(model, config.bounds, options_for(config, 2));
  EXPECT_EQ(first_difference(one, two), "");
  EXPECT_EQ(first_difference(one.refine.monte_carlo, two.refine.monte_carlo), "");
}

TEST(Bracket, RefusesInvalidOptions) {
  const Config config = elbow("elbow_aid");
  BracketOptions options = options_for(config, 1);
  options.certify.relative_tolerance = -1.0;
  EXPECT_THROW(bracket_gamma(config.make_model(), config.bounds, options), std::invalid_argument);
}

}  // namespace
}  // namespace dyra
