#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "dyra/io/config.hpp"
#include "dyra/io/design_file.hpp"
#include "dyra/io/study_file.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

const char* kElbow = R"(
[model]
name = "AID"
dof = 2
[uncertainty]
alpha_M = 0.2523
alpha_Psi = 9.092
[controller]
type = "pd"
Kp = 1000.0
Kd = 63.3
)";

// The message of the ConfigError thrown by parsing `text` (with overrides), or "" if none.
std::string error_of(const std::string& text, std::vector<std::string> overrides = {}) {
  try {
    parse_config(text, "bad.toml", overrides);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

void expect_error(const std::string& text, std::initializer_list<const char*> fragments,
                  std::vector<std::string> overrides = {}) {
  const std::string message = error_of(text, overrides);
  ASSERT_FALSE(message.empty()) << "expected an error for:\n" << text;
  EXPECT_NE(message.find("bad.toml"), std::string::npos) << message;
  for (const char* f : fragments)
    EXPECT_NE(message.find(f), std::string::npos) << "missing '" << f << "' in: " << message;
}

TEST(Config, ShippedConfigsLoadAndBuild) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(DYRA_SOURCE_DIR) + "/configs")) {
    if (entry.path().extension() != ".toml") continue;
    if (entry.path().filename().string().rfind("design", 0) == 0) {
      // A dyra design config: it parses, and its run config builds.
      const DesignFile design = load_design_file(entry.path().string());
      EXPECT_NO_THROW(load_config(std::string(DYRA_SOURCE_DIR) + "/" + design.config_path).make_model())
          << entry.path();
      continue;
    }
    if (entry.path().filename().string().rfind("fig9", 0) == 0) {
      // A dyra qstudy config: it parses, and its run config builds.
      const StudyFile study = load_study_file(entry.path().string());
      EXPECT_NO_THROW(load_config(std::string(DYRA_SOURCE_DIR) + "/" + study.config_path).make_model()) << entry.path();
      continue;
    }
    const Config c = load_config(entry.path().string());
    EXPECT_NO_THROW(c.make_model()) << entry.path();
    ++count;
  }
  EXPECT_GE(count, 8);
}

TEST(Config, DefaultsAndScalarGains) {
  const Config c = parse_config(kElbow, "elbow");
  EXPECT_EQ(c.plant.dof, 2);
  EXPECT_EQ(c.plant.structure, Structure::kRevolute);
  EXPECT_EQ(c.gains.Kp, Vector::Constant(2, 1000.0));
  EXPECT_EQ(c.gains.Kff, Vector::Zero(2));
  EXPECT_EQ(c.monte_carlo.p, 0.9999);
  EXPECT_EQ(c.monte_carlo.delta, 1e-4);
  EXPECT_EQ(c.monte_carlo.sample_count(), 92099u);
  EXPECT_EQ(c.monte_carlo.seed, 1u);
  EXPECT_EQ(c.hash.size(), 16u);
}

TEST(Config, OverridesApplyAndChangeTheHash) {
  const Config base = parse_config(kElbow, "elbow");
  const Config c = parse_config(kElbow, "elbow",
                                {"uncertainty.alpha_M=0.5", "controller.Kd=[40, 50]", "model.structure=general",
                                 "sampling.samples=10", "model.psi_velocities=[2]"});
  EXPECT_EQ(c.bounds.alpha_M(), 0.5);
  EXPECT_EQ(c.gains.Kd(1), 50.0);
  EXPECT_EQ(c.plant.structure, Structure::kGeneral);
  EXPECT_EQ(c.monte_carlo.samples, 10u);
  EXPECT_EQ(c.plant.psi_velocities, std::vector<int>{1});
  EXPECT_NE(c.hash, base.hash);
  EXPECT_NE(c.canonical.find("alpha_M = 0.5"), std::string::npos) << c.canonical;
}

TEST(Config, BadInputNamesFileKeyValueAndExpectation) {
  std::string forged = kElbow;
  forged.replace(forged.find("name = \"AID\""), 12, "name = \"AID\\n1,0.1,100,0.5\"");
  expect_error(forged, {"model.name", "without control characters"});
  expect_error(std::string(kElbow) + "[extra]\nx = 1\n", {"unknown table or key 'extra'"});
  expect_error(std::string(kElbow) + "[sampling]\nseeds = 3\n", {"unknown key 'sampling.seeds'", "seed"});
  expect_error(R"([model]
dof = 2
[uncertainty]
alpha_M = -0.1
alpha_Psi = 1
[controller]
Kp = 1
Kd = 1
)",
               {"uncertainty.alpha_M", "-0.1", ">= 0"});
  expect_error(R"([model]
dof = 2
[uncertainty]
alpha_M = 0.1
alpha_Psi = 1
[controller]
Kp = "fast"
Kd = 1
)",
               {"controller.Kp", "\"fast\"", "number"});
  expect_error(kElbow, {"controller.Kp", "2 numbers"}, {"controller.Kp=[1, 2, 3]"});
  expect_error(kElbow, {"sampling.p", "1.5", "0 < p < 1"}, {"sampling.p=1.5"});
  expect_error(kElbow, {"sampling.samples", "an integer 1 to 2^40"}, {"sampling.samples=0"});
  expect_error(kElbow, {"sampling.samples", "an integer 1 to 2^40"}, {"sampling.samples=2199023255552"});
  expect_error(kElbow, {"model.dof", "1..64"}, {"model.dof=0"});
  expect_error(kElbow, {"model.psi_joints", "1..2"}, {"model.psi_joints=[3]"});
  expect_error(kElbow, {"model.structure", "revolute"}, {"model.structure=prismatic"});
  expect_error(kElbow, {"controller.type"}, {"controller.type=lqr"});
  expect_error(kElbow, {"controller.tau", "> 0"}, {"controller.type=pd_filtered", "controller.tau=-1"});
  expect_error(kElbow, {"set by --set"}, {"uncertainty.alpha_Psi=-3"});
  expect_error("[model]\ndof = 2\n[uncertainty]\nalpha_M = 0\n", {"uncertainty.alpha_Psi", "required"});
  expect_error("[model\ndof = 2\n", {"bad.toml:1", "syntax"});
}

TEST(Config, BadOverrideSyntaxIsAnError) {
  EXPECT_NE(error_of(kElbow, {"alpha_M=1"}).find("TABLE.KEY"), std::string::npos);
  EXPECT_NE(error_of(kElbow, {"uncertainty.alpha_M"}).find("KEY=VALUE"), std::string::npos);
  EXPECT_NE(error_of(kElbow, {"uncertainty.alpha=1"}).find("unknown key"), std::string::npos);
  // A value is one line: a newline would smuggle in (or silently drop) a second assignment.
  EXPECT_NE(error_of(kElbow, {"uncertainty.alpha_M=0.1\nalpha_Psi=99"}).find("control character"), std::string::npos);
  EXPECT_NE(error_of(kElbow, {"controller.Kp=1\t"}).find("control character"), std::string::npos);
}

TEST(Config, DestabilizingControllerIsAConfigErrorOnBuild) {
  const Config c = parse_config(kElbow, "elbow", {"controller.Kd=-1"});
  try {
    c.make_model();
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("does not stabilize"), std::string::npos) << e.what();
  }
}

TEST(Config, StateSpaceControllerNeedsConsistentMatrices) {
  const std::string head =
      "[model]\ndof = 1\n[uncertainty]\nalpha_M = 0.1\nalpha_Psi = 1\n[controller]\ntype = \"state_space\"\n";
  const Config ok = parse_config(
      head + "A = [[-100.0]]\nB = [[0, 100, 0, -100, 0]]\nC = [[-20.0]]\nD = [[-100, 0, 100, 0, 0]]\n", "ss");
  EXPECT_EQ(ok.controller.states(), 1);
  EXPECT_NO_THROW(ok.make_model());
  const std::string message =
      error_of(head + "A = [[-100.0]]\nB = [[0, 100, 0]]\nC = [[-20.0]]\nD = [[-100, 0, 100, 0, 0]]\n");
  EXPECT_NE(message.find("controller.B"), std::string::npos) << message;
  EXPECT_NE(message.find("1x5"), std::string::npos) << message;
  EXPECT_NE(error_of(head + "Kp = 3\nD = [[-100, 0, 100, 0, 0]]\n").find("controller.Kp"), std::string::npos);
}

// Config::with changes a parameter in memory; the oracle is the file re-read with the same --set.
TEST(Config, WithEqualsReadingTheFileWithTheOverride) {
  const std::string filtered = std::string(kElbow) + "tau = 0.002\n";
  const std::string filtered_text = [&] {
    std::string t = filtered;
    t.replace(t.find("type = \"pd\""), 11, "type = \"pd_filtered\"");
    return t;
  }();
  struct Case {
    const std::string* text;
    ParameterKey key;
    double value;
    std::vector<std::string> overrides;
  };
  const std::string elbow = kElbow;
  const Case cases[] = {
      {&elbow, ParameterKey::kAlphaM, 0.7, {"uncertainty.alpha_M=0.69999999999999996"}},
      {&elbow, ParameterKey::kAlphaPsi, 30.25, {"uncertainty.alpha_Psi=30.25"}},
      {&elbow, ParameterKey::kKp, 2500.0, {"controller.Kp=2500.0"}},
      {&elbow, ParameterKey::kKd, 12.5, {"controller.Kd=12.5"}},
      {&elbow, ParameterKey::kKff, 1.0, {"controller.Kff=1.0"}},
      {&filtered_text, ParameterKey::kTau, 0.01, {"controller.tau=0.01"}},
      {&elbow,
       ParameterKey::kScale,
       2.0,
       {"uncertainty.alpha_M=0.50460000000000005", "uncertainty.alpha_Psi=18.184000000000001"}},
  };
  for (const Case& k : cases) {
    const Config base = parse_config(*k.text, "base.toml");
    const Config in_memory = base.with(k.key, k.value);
    const Config reread = parse_config(*k.text, "base.toml", k.overrides);
    EXPECT_EQ(in_memory.bounds.alpha_M(), reread.bounds.alpha_M()) << to_string(k.key);
    EXPECT_EQ(in_memory.bounds.alpha_Psi(), reread.bounds.alpha_Psi()) << to_string(k.key);
    for (const auto& [a, b] : {std::pair{&in_memory.controller.A, &reread.controller.A},
                               std::pair{&in_memory.controller.B, &reread.controller.B},
                               std::pair{&in_memory.controller.C, &reread.controller.C},
                               std::pair{&in_memory.controller.D, &reread.controller.D}}) {
      ASSERT_EQ(a->rows(), b->rows()) << to_string(k.key);
      ASSERT_EQ(a->cols(), b->cols()) << to_string(k.key);
      EXPECT_TRUE(*a == *b) << to_string(k.key);
    }
    EXPECT_EQ(in_memory.value(k.key == ParameterKey::kScale ? ParameterKey::kAlphaM : k.key),
              reread.value(k.key == ParameterKey::kScale ? ParameterKey::kAlphaM : k.key));
    EXPECT_EQ(in_memory.hash, base.hash) << "the base's provenance is kept";
  }
}

TEST(Config, WithRefusesValuesTheKeyDoesNotTake) {
  const Config base = parse_config(kElbow, "base.toml");
  auto message = [&](ParameterKey key, double value) {
    try {
      (void)base.with(key, value);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(ParameterKey::kAlphaM, -0.1).find("uncertainty.alpha_M = -0.1: expected a bound >= 0"),
            std::string::npos);
  EXPECT_NE(message(ParameterKey::kScale, -1.0).find("expected a bound >= 0"), std::string::npos);
  EXPECT_NE(message(ParameterKey::kKp, 0.0).find("controller.Kp = 0: expected a gain > 0"), std::string::npos);
  EXPECT_NE(message(ParameterKey::kKd, std::nan("")).find("a finite number"), std::string::npos);
  EXPECT_NE(message(ParameterKey::kTau, 0.01).find("pd_filtered"), std::string::npos);
  EXPECT_NE(message(ParameterKey::kKff, 1e300 * 1e300).find("base.toml: controller.Kff"), std::string::npos);
  EXPECT_EQ(message(ParameterKey::kKff, -2.0), "");  // a feed-forward gain may have either sign
}

TEST(Config, ScaleAxesDoNotMixWithBoundAxes) {
  const std::string text =
      std::string(kElbow) +
      "[sampling]\nsamples = 10\n[[sweep.axis]]\nkey = \"uncertainty.scale\"\nvalues = [0.5, 1.0]\n";
  const Config c = parse_config(text, "scale.toml");
  ASSERT_EQ(c.sweep.size(), 2u);
  EXPECT_EQ(c.at({0.5}).bounds.alpha_M(), 0.5 * 0.2523);
  EXPECT_EQ(c.at({0.5}).bounds.alpha_Psi(), 0.5 * 9.092);
  const std::string mixed = text + "[[sweep.axis]]\nkey = \"uncertainty.alpha_M\"\nvalues = [0.1]\n";
  EXPECT_NE(error_of(mixed).find("cannot be combined"), std::string::npos) << error_of(mixed);
  const std::string tau = std::string(kElbow) + "[[sweep.axis]]\nkey = \"controller.tau\"\nvalues = [0.01]\n";
  EXPECT_NE(error_of(tau).find("pd_filtered"), std::string::npos) << error_of(tau);
}

// A grid past kMaxSweepPoints is refused as the file is read, with its shape, before any point is
// built (10^8 points spent minutes checking them, deaf to SIGINT); the limit itself passes.
TEST(Config, SweepGridsPastTheLimitAreRefusedAtOnce) {
  auto grid = [](int a, int b, int c) {
    return std::string(kElbow) +
           "[[sweep.axis]]\nkey = \"uncertainty.alpha_M\"\nfrom = 0.1\nto = 0.2\nsteps = " + std::to_string(a) +
           "\n[[sweep.axis]]\nkey = \"controller.Kp\"\nfrom = 100\nto = 200\nsteps = " + std::to_string(b) +
           "\n[[sweep.axis]]\nkey = \"controller.Kd\"\nfrom = 10\nto = 20\nsteps = " + std::to_string(c) + "\n";
  };
  expect_error(grid(100000, 100000, 100000),
               {"sweep.axis", "1000000000000000 points (100000 x 100000 x 100000)", "at most 1000000", "split it"});
  expect_error(grid(1000, 1000, 2), {"2000000 points (1000 x 1000 x 2)"});
  EXPECT_EQ(parse_config(grid(1000, 1000, 1), "limit.toml").sweep.size(), kMaxSweepPoints);
}

TEST(StudyFile, OrdersAndRunCountsOutsideTheirRangeNameTheKey) {
  const std::string head = "[study]\nname = \"s\"\nconfig = \"c.toml\"\ngamma = 0.01\nthresholds = [1.0]\n";
  const std::string tail =
      "[scenario]\nmodel = \"m.toml\"\nestimate = \"PFL\"\ntrajectory = \"t.toml\"\nduration = 1.0\n";
  auto message = [&](const std::string& line) {
    try {
      parse_study_file(head + line + "\n" + tail, "bad_study.toml");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message("order = [2, 4]"), "");
  // 1e300 is a whole number that no int holds: it must be refused before any conversion.
  for (const char* order :
       {"order = [1, 1e300]", "order = [-3e20, 4]", "order = [0, 4]", "order = [1, 101]", "order = [1.5, 4]"})
    EXPECT_NE(message(order).find("bad_study.toml: key 'study.order'"), std::string::npos)
        << order << ": " << message(order);
  const std::pair<const char*, const char*> counts[] = {
      {"runs_per_threshold = 0", "runs_per_threshold"},
      {"runs_per_threshold = 4294967301", "runs_per_threshold"},
      {"runs_per_threshold = -9223372036854775807", "runs_per_threshold"},
      {"seed = -1", "seed"}};
  for (const auto& [line, key] : counts)
    EXPECT_NE(message(line).find(fmt::format("bad_study.toml: key 'study.{}'", key)), std::string::npos)
        << line << ": " << message(line);
}

}  // namespace
}  // namespace dyra
