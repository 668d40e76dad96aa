// Generalized plants (Remark 3) read from a config: the manipulator written out as one gives the same
// numbers, a textbook LFT gives its closed-form robust stability margin, and bad plants are refused.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "dyra/core/montecarlo.hpp"
#include "dyra/io/config.hpp"
#include "dyra/search/certify.hpp"
#include "dyra/search/margin.hpp"
#include "dyra/search/refine.hpp"
#include "oracles.hpp"
#include "plant_toml.hpp"
#include "sanitizers.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

using testing::MatrixNear;

std::string config_path(const char* name) { return std::string(DYRA_SOURCE_DIR) + "/configs/" + name + ".toml"; }

// The spring of configs/lft_spring.toml with a third block on the damping, |d3| <= 0.25 at scale 1.
// The characteristic polynomial stays multilinear in (d1, d2, d3), so the corners decide, and the
// margin is still the scale 2 at which a0 = k (1 + d1) + kp (1 + d2) reaches 0.
const char* kThreeBlockSpring = R"(
[model]
name = "spring3"
type = "generalized_plant"
[plant]
A11 = [[0.0, 1.0], [-1.0, -0.2]]
B11 = [[0.0, 0.0, 0.0], [-1.0, 1.0, -0.2]]
B13 = [[0.0], [1.0]]
C11 = [[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]]
D13 = [[0.0], [1.0], [0.0]]
C31 = [[1.0, 0.0], [0.0, 1.0]]
[[uncertainty.block]]
name = "stiffness"
rows = 1
cols = 1
radius = 0.5
[[uncertainty.block]]
name = "actuator"
rows = 1
cols = 1
radius = 0.5
[[uncertainty.block]]
name = "damping"
rows = 1
cols = 1
radius = 0.25
[controller]
A = [[-20.0]]
B = [[0.0, 20.0]]
C = [[-1.0]]
D = [[-2.0, 0.0]]
)";

void expect_same_summary(const MonteCarloSummary& a, const MonteCarloSummary& b) {
  EXPECT_EQ(a.status, b.status);
  auto same = [](double x, double y) { return std::isnan(x) ? std::isnan(y) : x == y; };
  EXPECT_TRUE(same(a.gamma_hat, b.gamma_hat)) << a.gamma_hat << " vs " << b.gamma_hat;
  EXPECT_TRUE(same(a.peak_frequency, b.peak_frequency)) << a.peak_frequency << " vs " << b.peak_frequency;
  EXPECT_EQ(a.worst_index, b.worst_index);
  EXPECT_EQ(a.unstable, b.unstable);
  EXPECT_EQ(a.worst_delta, b.worst_delta);
}

class ManipulatorAsPlant : public ::testing::TestWithParam<const char*> {};

TEST_P(ManipulatorAsPlant, GivesIdenticalNumbers) {
  const std::string samples = std::to_string(sanitizer_scaled(4000));
  Config manipulator = load_config(config_path(GetParam()), {"sampling.samples=" + samples});
  const DualYoulaModel m = manipulator.make_model();
  const Config general =
      parse_config(testing::generalized_plant_toml(m, manipulator.bounds, "as-plant",
                                                   "[sampling]\nsamples = " + samples + "\nseed = 1\n"),
                   "as-plant.toml");
  ASSERT_EQ(general.model_type, ModelType::kGeneralizedPlant);
  const DualYoulaModel g = general.make_model();
  EXPECT_EQ(g.plant().A11, m.plant().A11);
  EXPECT_EQ(g.plant().B11, m.plant().B11);
  EXPECT_EQ(g.plant().D31, m.plant().D31);
  EXPECT_EQ(g.controller().D, m.controller().D);
  EXPECT_EQ(g.gains().FG, m.gains().FG);
  ASSERT_EQ(g.uncertainty().size(), 2u);
  EXPECT_EQ(g.uncertainty().blocks[1].cols, m.uncertainty().blocks[1].cols);
  EXPECT_EQ(general.bounds, manipulator.bounds);

  expect_same_summary(run_monte_carlo(g, general.bounds, general.monte_carlo),
                      run_monte_carlo(m, manipulator.bounds, manipulator.monte_carlo));
  const CertifySummary cg = certify_upper_bound(g, general.bounds);
  const CertifySummary cm = certify_upper_bound(m, manipulator.bounds);
  EXPECT_EQ(cg.gamma_upper, cm.gamma_upper);
  EXPECT_EQ(cg.scalings, cm.scalings);
}

INSTANTIATE_TEST_SUITE_P(Configs, ManipulatorAsPlant,
                         ::testing::Values("elbow_aid", "elbow_aid_filtered", "elbow_sid"));

// The margin along uncertainty.scale from the closed form in configs/lft_spring.toml: s* = 2.
MarginSummary spring_margin(const Config& base) {
  MarginOptions o;
  o.relative_tolerance = 1e-5;
  o.initial = 1.0;
  o.seed = 3;
  return find_stability_margin(
      [&](double value) {
        const Config c = base.with(ParameterKey::kScale, value);
        return AnalysisPoint{c.make_model(), c.bounds};
      },
      o);
}

TEST(GeneralizedPlant, SpringMarginIsTheRouthHurwitzCorner) {
  for (const Config& base : {load_config(config_path("lft_spring")), parse_config(kThreeBlockSpring, "spring3")}) {
    const MarginSummary m = spring_margin(base);
    ASSERT_EQ(m.status, MarginStatus::kBracketed) << base.name;
    EXPECT_LE(m.lower, 2.0) << base.name;
    EXPECT_GE(m.upper, 2.0) << base.name;
    EXPECT_LE(m.upper - m.lower, 1e-4) << base.name;
    // The witness lies in the balls and in the closed-form unstable set a0 < 0: d1 + 2 d2 < -3.
    ASSERT_EQ(m.witness.rows(), static_cast<Index>(base.uncertainty().size()));
    EXPECT_LE(std::abs(m.witness(0, 0)), 0.5 * m.upper * (1 + 1e-12)) << base.name;
    EXPECT_LE(std::abs(m.witness(1, 1)), 0.5 * m.upper * (1 + 1e-12)) << base.name;
    EXPECT_LT(m.witness(0, 0) + 2.0 * m.witness(1, 1), -3.0) << base.name;
  }
}

TEST(GeneralizedPlant, UnstableFractionIsTheCornerArea) {
  // At scale 2.2 each d_k is uniform on [-1.1, 1.1] (a 1x1 spectral ball), and the loop is unstable
  // exactly on the triangle d1 + 2 d2 < -3: area 0.3 * 0.15 / 2 of 2.2^2.
  const Config c = load_config(config_path("lft_spring"), {"uncertainty.scale=2.2", "sampling.samples=400000"});
  MonteCarloOptions o = c.monte_carlo;
  const MonteCarloSummary s = run_monte_carlo(c.make_model(), c.bounds, o);
  const double p = 0.0225 / (2.2 * 2.2);
  const double n = static_cast<double>(s.samples);
  EXPECT_EQ(s.status, MonteCarloStatus::kUnstable);
  EXPECT_NEAR(static_cast<double>(s.unstable) / n, p, 5.0 * std::sqrt(p * (1 - p) / n));
}

TEST(GeneralizedPlant, BelowTheMarginEverySampleIsStable) {
  const Config c = load_config(config_path("lft_spring"), {"uncertainty.scale=1.9", "sampling.samples=20000"});
  const MonteCarloSummary s = run_monte_carlo(c.make_model(), c.bounds, c.monte_carlo);
  EXPECT_EQ(s.status, MonteCarloStatus::kFinite);
  EXPECT_EQ(s.unstable, 0u);
}

TEST(GeneralizedPlant, SpringSMatchesBothOracles) {
  const Config c = parse_config(kThreeBlockSpring, "spring3");
  const DualYoulaModel model = c.make_model();
  DualYoulaWorkspace ws(model);
  Matrix delta = Matrix::Zero(3, 3);
  delta.diagonal() << -0.4, 0.3, 0.2;
  ASSERT_EQ(assemble_dual_youla(model, delta, ws), AssemblyStatus::kOk);
  FrequencyResponse response(ws.system);
  ComplexMatrix s;
  for (double w : {0.01, 0.3, 1.0, 1.5, 4.0, 30.0, 500.0}) {
    ASSERT_TRUE(response.evaluate(w, s));
    EXPECT_TRUE(MatrixNear(s, oracle::dual_youla_from_lft(model, delta, w), 1e-10)) << w;
    EXPECT_TRUE(MatrixNear(s, oracle::dual_youla_from_plant(model, delta, w), 1e-10)) << w;
  }
}

std::string config_error(const std::string& text) {
  try {
    (void)parse_config(text, "bad.toml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

// The spring with one line replaced.
std::string spring_with(const std::string& from, const std::string& to) {
  std::string text = kThreeBlockSpring;
  const auto at = text.find(from);
  if (at == std::string::npos) throw std::logic_error("no '" + from + "' in the spring");
  return text.replace(at, from.size(), to);
}

TEST(GeneralizedPlant, BadPlantsGetClearErrors) {
  auto expect_error = [](const std::string& text, const std::string& fragment) {
    const std::string e = config_error(text);
    EXPECT_NE(e.find(fragment), std::string::npos) << e;
    EXPECT_NE(e.find("bad.toml"), std::string::npos) << e;
  };
  expect_error(spring_with("B11 = [[0.0, 0.0, 0.0], [-1.0, 1.0, -0.2]]", "B11 = [[0.0, 0.0], [-1.0, 1.0]]"),
               "expected a 2x3 matrix as a list of 2 rows of 3 numbers, row 1 differs");
  expect_error(spring_with("C31 = [[1.0, 0.0], [0.0, 1.0]]", ""),
               "key 'plant.C31': expected a (number of measurements)x2");
  expect_error(spring_with("name = \"damping\"", "name = \"actuator\""), "a name no other block has");
  expect_error(spring_with("name = \"damping\"", "name = \"damp ing\""), "a name of letters, digits and _");
  expect_error(spring_with("radius = 0.25", "radius = -0.25"), "uncertainty.block[3].radius");
  expect_error(spring_with("rows = 1\ncols = 1\nradius = 0.25", "rows = 2\ncols = 1\nradius = 0.25"),
               "key 'plant.B11'");  // w now has 4 rows
  expect_error(spring_with("type = \"generalized_plant\"", "type = \"generalized_plant\"\ndof = 2"),
               "key 'model.dof' = 2: expected no manipulator keys");
  expect_error(spring_with("[controller]", "[controller]\ntype = \"pd\"\nKp = 1.0\nKd = 1.0"),
               "\"state_space\" for a generalized plant");
  // kp = -2 destabilizes the nominal loop: x2' = -(1 - 2) x1 - ...
  expect_error(spring_with("D = [[-2.0, 0.0]]", "D = [[2.0, 0.0]]"), "does not stabilize");
  // A direct feedthrough on the actuator block: M_actuator = 1.5, radius 0.5 is fine, 0.7 is not.
  const std::string feedthrough = spring_with("C31 = [[1.0, 0.0], [0.0, 1.0]]",
                                              "C31 = [[1.0, 0.0], [0.0, 1.0]]\nD11 = [[0.0, 0.0, 0.0], [0.0, "
                                              "1.5, 0.0], [0.0, 0.0, 0.0]]");
  EXPECT_EQ(config_error(feedthrough), "no error");
  std::string ill = feedthrough;
  ill.replace(ill.find("radius = 0.5\n[[uncertainty.block]]\nname = \"damping\""), 12, "radius = 0.7");
  expect_error(ill, "uncertainty.block 'actuator': the loop is not well posed: with radius 0.7");
  expect_error(ill, "expected a radius below 0.666667");
  // A manipulator config has no [plant], and a generalized plant no alpha_M axis.
  EXPECT_NE(config_error(std::string("[model]\ndof = 1\n[uncertainty]\nalpha_M = 0.1\nalpha_Psi = 1\n"
                                     "[controller]\nKp = 1\nKd = 1\n[plant]\nA11 = [[0.0]]\n"))
                .find("model.type = \"generalized_plant\" for a [plant]"),
            std::string::npos);
  expect_error(std::string(kThreeBlockSpring) + "[[sweep.axis]]\nkey = \"uncertainty.alpha_M\"\nvalues = [0.1]\n",
               "a generalized plant's blocks have no alpha_M, alpha_Psi");
  const Config spring = parse_config(kThreeBlockSpring, "spring3");
  EXPECT_THROW((void)spring.with(ParameterKey::kAlphaM, 0.1), ConfigError);
  EXPECT_THROW(spring.require_manipulator("dyra simulate"), ConfigError);
}

TEST(GeneralizedPlant, ScaleMultipliesEveryRadius) {
  const Config c = parse_config(kThreeBlockSpring, "spring3", {"uncertainty.scale=3"});
  EXPECT_EQ(c.bounds, (UncertaintyBounds{1.5, 1.5, 0.75}));
  EXPECT_EQ(c.bound_scale, 3.0);
  const Config d = c.with(ParameterKey::kScale, 0.5);
  EXPECT_EQ(d.bounds, (UncertaintyBounds{0.75, 0.75, 0.375}));
  EXPECT_EQ(d.bound_scale, 1.5);
}

}  // namespace
}  // namespace dyra
