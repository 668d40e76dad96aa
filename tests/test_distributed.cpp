#include <gtest/gtest.h>

#include "dyra/distributed.hpp"
#include "dyra/io/config.hpp"

namespace dyra {
namespace {

Config elbow(const std::string& name, std::vector<std::string> overrides = {}) {
  return load_config(std::string(DYRA_SOURCE_DIR) + "/configs/elbow_" + name + ".toml", overrides);
}

void expect_same_results(const MonteCarloSummary& a, const MonteCarloSummary& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.gamma_hat, b.gamma_hat);
  EXPECT_EQ(a.worst_index, b.worst_index);
  EXPECT_EQ(a.unstable, b.unstable);
  EXPECT_EQ(a.ill_posed, b.ill_posed);
  EXPECT_EQ(a.marginal, b.marginal);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.samples_checked, b.samples_checked);
  EXPECT_EQ(a.stopped_early, b.stopped_early);
  EXPECT_EQ(a.q_bound, b.q_bound);
  if (std::isfinite(a.peak_frequency) || std::isfinite(b.peak_frequency)) EXPECT_EQ(a.peak_frequency, b.peak_frequency);
  EXPECT_TRUE(a.worst_delta == b.worst_delta);
  ASSERT_EQ(a.best_norms.size(), b.best_norms.size());
  for (std::size_t k = 0; k < a.best_norms.size(); ++k) {
    EXPECT_EQ(a.best_norms[k].index, b.best_norms[k].index);
    EXPECT_EQ(a.best_norms[k].value, b.best_norms[k].value);
  }
  ASSERT_EQ(a.best_abscissae.size(), b.best_abscissae.size());
  for (std::size_t k = 0; k < a.best_abscissae.size(); ++k) {
    EXPECT_EQ(a.best_abscissae[k].index, b.best_abscissae[k].index);
    EXPECT_EQ(a.best_abscissae[k].value, b.best_abscissae[k].value);
  }
}

// The reduction the MPI layer performs, without MPI: parts of a run over disjoint ranges, packed
// to words and back, merged in any order, equal the whole run exactly.
TEST(Distributed, MergedRangesEqualTheWholeRun) {
  struct Case {
    const char* name;
    bool stop_at_first;
  };
  for (const Case& c : {Case{"aid", false}, Case{"sid", false}, Case{"sid", true}}) {
    const Config config = elbow(c.name);
    const DualYoulaModel model = config.make_model();
    MonteCarloOptions o = config.monte_carlo;
    o.samples = 4000;
    o.keep_best = 4;
    o.stop_at_first_unstable = c.stop_at_first;
    const MonteCarloSummary whole = run_monte_carlo(model, config.bounds, o);
    for (int parts : {2, 3, 7}) {
      std::vector<MonteCarloSummary> pieces;
      for (int p = parts - 1; p >= 0; --p) {  // reversed: the merge may not depend on the order
        MonteCarloOptions part = o;
        part.range_begin = o.samples * p / parts;
        part.range_end = o.samples * (p + 1) / parts;
        const MonteCarloSummary s = run_monte_carlo(model, config.bounds, part);
        pieces.push_back(unpack_summary(pack_summary(s), s));
      }
      SCOPED_TRACE(std::string(c.name) + (c.stop_at_first ? " stop-at-first" : "") + ", " + std::to_string(parts) +
                   " parts");
      expect_same_results(merge_monte_carlo(model, pieces), whole);
    }
  }
}

TEST(Distributed, PackRoundTripsEveryField) {
  const Config config = elbow("aid");
  MonteCarloOptions o = config.monte_carlo;
  o.samples = 500;
  o.keep_best = 3;
  const MonteCarloSummary s = run_monte_carlo(config.make_model(), config.bounds, o);
  const MonteCarloSummary back = unpack_summary(pack_summary(s), s);
  EXPECT_EQ(pack_summary(back), pack_summary(s));
  EXPECT_EQ(back.seconds, s.seconds);
  EXPECT_EQ(back.norms_computed, s.norms_computed);
}

TEST(Distributed, OneProcessIsOneRankAndRunsItemsInOrder) {
  EXPECT_EQ(Cluster::size(), 1);
  EXPECT_EQ(Cluster::rank(), 0);
  std::vector<std::size_t> seen;
  const bool complete = run_items_distributed(
      {1, 4, 9}, [](std::size_t i) { return std::to_string(i * i); },
      [&](std::size_t i, const std::string& text) {
        seen.push_back(i);
        EXPECT_EQ(text, std::to_string(i * i));
      },
      nullptr);
  EXPECT_TRUE(complete);
  EXPECT_EQ(seen, (std::vector<std::size_t>{1, 4, 9}));
  // An empty result is a cancellation: nothing after it is delivered.
  seen.clear();
  EXPECT_FALSE(run_items_distributed(
      {1, 2, 3}, [](std::size_t i) { return i == 2 ? std::string() : std::string("x"); },
      [&](std::size_t i, const std::string&) { seen.push_back(i); }, nullptr));
  EXPECT_EQ(seen, (std::vector<std::size_t>{1}));
}

}  // namespace
}  // namespace dyra
