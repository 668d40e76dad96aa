#include <gtest/gtest.h>

#include "dyra/io/config.hpp"
#include "dyra/mpi/distributed.hpp"

namespace dyra {
namespace {

Config elbow(const std::string& name, std::vector<std::string> overrides = {}) {
  return load_config(std::string(DYRA_SOURCE_DIR) + "/configs/elbow_" + name + ".toml", overrides);
}

void expect_same_results(const MonteCarloSummary& a, const MonteCarloSummary& b) {
  EXPECT_EQ(first_difference(a, b), "") << "gamma_hat " << a.gamma_hat << " vs " << b.gamma_hat;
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
  ASSERT_GT(s.best_norms.size(), 0u);
  // Into a default summary: every packed field arrives, whatever the receiver held.
  const MonteCarloSummary back = unpack_summary(pack_summary(s), MonteCarloSummary{});
  int packed = 0;
  for_each_field<MonteCarloSummary>([&](const auto& f) {
    if (!(f.roles & kPacked)) return;
    ++packed;
    EXPECT_TRUE(same_value(back.*f.member, s.*f.member)) << f.name;
  });
  EXPECT_GE(packed, 19);
  EXPECT_EQ(pack_summary(back), pack_summary(s));
  std::vector<std::uint64_t> longer = pack_summary(s);
  longer.push_back(0);
  EXPECT_THROW(unpack_summary(longer, s), std::runtime_error);
  longer.resize(longer.size() - 2);
  EXPECT_THROW(unpack_summary(longer, s), std::out_of_range);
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
