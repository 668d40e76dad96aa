#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>

#include "dyra/io/config.hpp"
#include "dyra/io/sweep_csv.hpp"
#include "dyra/io/sweep_file.hpp"
#include "dyra/search/sweep.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

const char* kBase = R"(
[model]
name = "AID"
dof = 2
[uncertainty]
alpha_M = 0.2523
alpha_Psi = 9.092
[controller]
Kp = 1000.0
Kd = 63.3
[sampling]
samples = 1500
)";

std::string error_of(const std::string& text) {
  try {
    parse_config(text, "sweep.toml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(SpacedValues, LinearAndLogarithmicWithExactEnds) {
  const auto lin = spaced_values(0.1, 1.1, 11, false);
  ASSERT_EQ(lin.size(), 11u);
  EXPECT_EQ(lin.front(), 0.1);
  EXPECT_EQ(lin.back(), 1.1);
  EXPECT_NEAR(lin[5], 0.6, 1e-15);
  const auto lg = spaced_values(10.0, 1e4, 4, true);
  EXPECT_EQ(lg.front(), 10.0);
  EXPECT_EQ(lg.back(), 1e4);
  EXPECT_NEAR(lg[1], 100.0, 1e-12);
  EXPECT_EQ(spaced_values(3.0, 5.0, 1, false), std::vector<double>{3.0});
  EXPECT_THROW(spaced_values(0.0, 1.0, 0, false), std::invalid_argument);
  EXPECT_THROW(spaced_values(2.0, 1.0, 3, false), std::invalid_argument);
  EXPECT_THROW(spaced_values(0.0, 1.0, 3, true), std::invalid_argument);
  EXPECT_THROW(spaced_values(5.0, 1.0, 3, true), std::invalid_argument);
}

TEST(SweepGrid, LastAxisRunsFastest) {
  SweepGrid g;
  g.axes = {{ParameterKey::kAlphaM, {1, 2}, false}, {ParameterKey::kKd, {10, 20, 30}, false}};
  ASSERT_EQ(g.size(), 6u);
  EXPECT_EQ(g.coordinates(0), (std::vector<double>{1, 10}));
  EXPECT_EQ(g.coordinates(2), (std::vector<double>{1, 30}));
  EXPECT_EQ(g.coordinates(4), (std::vector<double>{2, 20}));
}

TEST(SweepConfig, AxesParseAndBadAxesAreErrors) {
  const Config c = parse_config(std::string(kBase) + R"(
[[sweep.axis]]
key = "uncertainty.alpha_M"
from = 0.1
to = 0.5
steps = 5
[[sweep.axis]]
key = "controller.Kd"
values = [20, 63.3]
)",
                                "ok.toml");
  ASSERT_EQ(c.sweep.axes.size(), 2u);
  EXPECT_EQ(c.sweep.size(), 10u);
  const Config p = c.at({0.3, 20.0});
  EXPECT_EQ(p.bounds.alpha_M(), 0.3);
  EXPECT_EQ(p.gains.Kd(0), 20.0);
  EXPECT_EQ(p.controller.D(0, 2), -20.0);  // the controller follows the gains

  struct Case {
    std::string axis;
    std::vector<const char*> fragments;
  };
  const Case cases[] = {
      {"[sweep]\naxis = []\n", {"sweep.axis", "non-empty"}},
      {"[[sweep.axis]]\nkey = \"uncertainty.alpha_M\"\nfrom = 0.1\nto = 0.5\nsteps = 0\n",
       {"sweep.axis[1].steps", "1..100000"}},
      {"[[sweep.axis]]\nkey = \"uncertainty.alpha_M\"\nfrom = 0.5\nto = 0.1\nsteps = 3\nscale = \"log\"\n",
       {"sweep.axis[1]", "0 < from <= to"}},
      {"[[sweep.axis]]\nkey = \"uncertainty.alpha_M\"\nfrom = 0.5\nto = 0.1\nsteps = 3\n", {"from = 0.5 > to = 0.1"}},
      {"[[sweep.axis]]\nkey = \"model.dof\"\nvalues = [1]\n", {"sweep.axis[1].key", "uncertainty.alpha_M"}},
      {"[[sweep.axis]]\nkey = \"controller.Kp\"\nvalues = []\n", {"sweep.axis[1].values", "non-empty"}},
      {"[[sweep.axis]]\nkey = \"controller.Kp\"\nvalues = [1]\nfrom = 1\n", {"either values or from/to/steps"}},
      {"[[sweep.axis]]\nkey = \"controller.Kp\"\nvalues = [-1]\n", {"gains > 0"}},
      {"[[sweep.axis]]\nkey = \"uncertainty.alpha_M\"\nvalues = [0.1]\nstep = 3\n",
       {"unknown key 'sweep.axis[1].step'"}},
      {"[[sweep.axis]]\nkey = \"uncertainty.alpha_M\"\nvalues = [0.1]\n[[sweep.axis]]\nkey = "
       "\"uncertainty.alpha_M\"\nvalues = [0.2]\n",
       {"each key on one axis only"}},
  };
  for (const Case& k : cases) {
    const std::string message = error_of(std::string(kBase) + k.axis);
    ASSERT_FALSE(message.empty()) << k.axis;
    EXPECT_NE(message.find("sweep.toml"), std::string::npos) << message;
    for (const char* f : k.fragments)
      EXPECT_NE(message.find(f), std::string::npos) << "'" << f << "' not in: " << message;
  }
}

// The sweep through the library's one call, into a fresh CSV; the points as the writer saw them.
std::vector<MonteCarloSummary> sweep_all(Config c, bool warm, int threads) {
  c.monte_carlo.threads = threads;
  c.sweep_warm_start = warm;
  static int run = 0;
  const auto out = std::filesystem::temp_directory_path() / fmt::format("dyra_test_sweep_{}_{}.csv", ::getpid(), run++);
  std::filesystem::remove(out);
  SweepFileOptions options;
  options.out = out.string();
  std::vector<MonteCarloSummary> points;
  options.on_point = [&](const SweepPointResult& r, const SweepProgress& p) {
    EXPECT_EQ(p.finished, points.size() + 1);
    EXPECT_EQ(r.index, points.size());
    points.push_back(r.summary);
  };
  const SweepFileSummary s = run_sweep_file(c, options);
  EXPECT_TRUE(s.complete);
  EXPECT_EQ(s.new_points, points.size());
  std::filesystem::remove(out);
  return points;
}

TEST(Sweep, WarmStartAndThreadCountChangeNothing) {
  const Config c = parse_config(std::string(kBase) + R"(
[[sweep.axis]]
key = "uncertainty.alpha_M"
values = [0.2, 0.5, 0.8, 0.88, 0.3]
[[sweep.axis]]
key = "uncertainty.alpha_Psi"
values = [0.0, 30.0, 65.0]
)",
                                "grid.toml");
  const auto cold = sweep_all(c, false, 1);
  const auto warm = sweep_all(c, true, 2);
  ASSERT_EQ(cold.size(), 15u);
  ASSERT_EQ(warm.size(), 15u);
  for (std::size_t i = 0; i < cold.size(); ++i) {
    EXPECT_EQ(warm[i].gamma_hat, cold[i].gamma_hat) << "point " << i;
    EXPECT_EQ(warm[i].worst_index, cold[i].worst_index) << "point " << i;
    EXPECT_EQ(warm[i].unstable, cold[i].unstable) << "point " << i;
    // Common random numbers: each point is the plain Algorithm 1 run of its config.
    const Config p = c.at(c.sweep.coordinates(i));
    MonteCarloOptions o = p.monte_carlo;
    o.method = MonteCarloMethod::kReference;
    const MonteCarloSummary ref = run_monte_carlo(p.make_model(), p.bounds, o);
    EXPECT_EQ(ref.gamma_hat, cold[i].gamma_hat) << "point " << i;
    EXPECT_EQ(ref.worst_index, cold[i].worst_index) << "point " << i;
  }
}

TEST(Sweep, CancelStopsWithoutReportingThePoint) {
  const Config c = parse_config(
      std::string(kBase) + "[[sweep.axis]]\nkey = \"uncertainty.alpha_M\"\nvalues = [0.1, 0.2]\n", "cancel.toml");
  std::atomic<bool> cancel{true};
  const auto out = std::filesystem::temp_directory_path() / fmt::format("dyra_test_cancel_{}.csv", ::getpid());
  std::filesystem::remove(out);
  SweepFileOptions options;
  options.out = out.string();
  options.cancel = &cancel;
  int reported = 0;
  options.on_point = [&](const SweepPointResult&, const SweepProgress&) { ++reported; };
  const SweepFileSummary s = run_sweep_file(c, options);
  EXPECT_FALSE(s.complete);
  EXPECT_EQ(reported, 0);
  EXPECT_EQ(s.new_points, 0u);
  // The file holds the header and no row; a resume finishes it.
  cancel = false;
  options.resume = true;
  const SweepFileSummary resumed = run_sweep_file(c, options);
  EXPECT_TRUE(resumed.complete);
  EXPECT_EQ(resumed.already_done, 0u);
  EXPECT_EQ(resumed.new_points, 2u);
  EXPECT_EQ(reported, 2);
  const SweepFileSummary again = run_sweep_file(c, options);
  EXPECT_EQ(again.already_done, 2u);
  EXPECT_EQ(again.new_points, 0u);
  options.resume = false;
  EXPECT_THROW(run_sweep_file(c, options), ConfigError);  // never overwrites a finished sweep
  std::filesystem::remove(out);
}

TEST(Sweep, PointResultsPackBitExactWithRefinementAndCertificate) {
  const Config c = parse_config(std::string(kBase) + R"(
[sweep]
refine = true
certify = true
[[sweep.axis]]
key = "uncertainty.alpha_M"
values = [0.2, 0.95]
)",
                                "packed.toml");
  SweepOptions o;
  o.monte_carlo = c.monte_carlo;
  o.refine = o.certify = true;
  const SweepPointBuilder build = [&](const std::vector<double>& x) {
    const Config p = c.at(x);
    return SweepPoint{p.make_model(), p.bounds};
  };
  for (std::size_t i = 0; i < c.sweep.size(); ++i) {
    SweepPointResult r;
    ASSERT_TRUE(run_sweep_point(c.sweep, build, o, i, nullptr, r));
    const std::vector<std::uint64_t> words = pack_sweep_point(r);
    const SweepPointResult back = unpack_sweep_point(words);
    EXPECT_EQ(pack_sweep_point(back), words);
    EXPECT_EQ(sweep_csv_row(back), sweep_csv_row(r));
    // Every compared field crosses, recursively, except the samples' worst_delta, which is not sent
    // (a receiver rebuilds it from worst_index when it needs it).
    SweepPointResult expected = r;
    expected.summary.worst_delta = back.summary.worst_delta;
    expected.refinement.monte_carlo.worst_delta = back.refinement.monte_carlo.worst_delta;
    EXPECT_EQ(first_difference(back, expected), "") << "point " << i;
    EXPECT_TRUE(back.refined && back.certified);
    EXPECT_EQ(back.refinement.delta, r.refinement.delta);
    EXPECT_EQ(back.index, i);
    // A message cut anywhere is refused, never read past its end.
    for (std::size_t cut : {std::size_t{0}, std::size_t{1}, words.size() / 2, words.size() - 1}) {
      const std::vector<std::uint64_t> torn(words.begin(), words.begin() + static_cast<std::ptrdiff_t>(cut));
      EXPECT_ANY_THROW(unpack_sweep_point(torn)) << "cut at " << cut;
    }
    std::vector<std::uint64_t> longer = words;
    longer.push_back(0);
    EXPECT_ANY_THROW(unpack_sweep_point(longer));
  }
}

}  // namespace
}  // namespace dyra
