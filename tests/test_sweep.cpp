#include <gtest/gtest.h>

#include "dyra/io/config.hpp"
#include "dyra/sweep.hpp"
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
  g.axes = {{SweepKey::kAlphaM, {1, 2}, false}, {SweepKey::kKd, {10, 20, 30}, false}};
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
  EXPECT_EQ(p.bounds.alpha_M, 0.3);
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

std::vector<MonteCarloSummary> sweep_all(const Config& c, bool warm, int threads) {
  SweepOptions o;
  o.monte_carlo = c.monte_carlo;
  o.monte_carlo.threads = threads;
  o.warm_start = warm;
  std::vector<MonteCarloSummary> out;
  run_sweep(
      c.sweep,
      [&](const std::vector<double>& x) {
        const Config p = c.at(x);
        return SweepPoint{p.make_model(), p.bounds};
      },
      o, {}, [&](const SweepPointResult& r) { out.push_back(r.summary); });
  return out;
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
  SweepOptions o;
  o.monte_carlo = c.monte_carlo;
  o.cancel = &cancel;
  int reported = 0;
  const bool complete = run_sweep(
      c.sweep,
      [&](const std::vector<double>& x) {
        const Config p = c.at(x);
        return SweepPoint{p.make_model(), p.bounds};
      },
      o, {}, [&](const SweepPointResult&) { ++reported; });
  EXPECT_FALSE(complete);
  EXPECT_EQ(reported, 0);
}

}  // namespace
}  // namespace dyra
