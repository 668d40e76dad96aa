// The dyra binary on generalized-plant configs (model.type = "generalized_plant"): the same JSON as
// the manipulator written out as one, the closed-form margin of configs/lft_spring.toml, its
// witness replayed by eval, and commands that need a robot refusing it.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"
#include "dyra/io/config.hpp"
#include "plant_toml.hpp"

namespace {

nlohmann::json json_of(const CliRun& r) {
  EXPECT_EQ(r.status, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

TEST(CliPlant, ManipulatorWrittenAsAPlantGivesTheSameJson) {
  const dyra::Config c = dyra::load_config(config("elbow_aid"));
  const std::string path = write("elbow_as_plant.toml", dyra::testing::generalized_plant_toml(
                                                            c.make_model(), c.bounds, "AID", "[sampling]\nseed = 1\n"));
  for (const char* command : {"gamma --samples 3000", "certify", "refine --samples 3000"}) {
    nlohmann::json a = json_of(run(std::string(command) + " --config " + config("elbow_aid") + " --json"));
    nlohmann::json b = json_of(run(std::string(command) + " --config " + path + " --json"));
    // Work statistics differ: the two realizations take different cheap certificates per sample.
    for (auto* j : {&a, &b})
      for (auto* level : {j, j->contains("monte_carlo") ? &(*j)["monte_carlo"] : j})
        for (const char* key : {"seconds", "config", "config_hash", "model_type", "certified", "norms_computed",
                                "refine_seconds", "monte_carlo_seconds", "local_search_seconds"})
          level->erase(key);
    EXPECT_EQ(a, b) << command;
  }
}

TEST(CliPlant, SpringMarginAndItsWitness) {
  const std::string witness = write("spring_witness.delta", "");
  std::filesystem::remove(witness);
  const nlohmann::json m = json_of(
      run("margin --config " + config("lft_spring") + " --axis uncertainty.scale --out-delta " + witness + " --json"));
  EXPECT_EQ(m["status"], "bracketed");
  EXPECT_LE(m["lower"].get<double>(), 2.0);
  EXPECT_GE(m["upper"].get<double>(), 2.0);
  EXPECT_LT(m["upper"].get<double>() - m["lower"].get<double>(), 1e-3);
  EXPECT_EQ(m["witness_bounds"].size(), 2u);
  // The witness file records the --set that reproduces the upper end; eval there is unstable.
  const std::string text = read_text(witness);
  const auto at = text.find("--set uncertainty.scale=");
  ASSERT_NE(at, std::string::npos) << text;
  const std::string set = text.substr(at, text.find_first_of(" \n", at + 6) - at);
  const nlohmann::json e =
      json_of(run("eval --config " + config("lft_spring") + " " + set + " --delta " + witness + " --json"));
  EXPECT_EQ(e["stable"], false);
  EXPECT_EQ(e["within_bounds"], true);
  EXPECT_EQ(e["block_norms"].size(), 2u);
}

TEST(CliPlant, GammaNamesTheBlocksRadii) {
  const nlohmann::json j = json_of(run("gamma --config " + config("lft_spring") + " --samples 2000 --json"));
  EXPECT_EQ(j["model_type"], "generalized_plant");
  EXPECT_EQ(j["alpha_stiffness"], 0.5);
  EXPECT_EQ(j["alpha_actuator"], 0.5);
  EXPECT_FALSE(j.contains("alpha_M"));
  EXPECT_EQ(j["unstable"], 0);
  const CliRun text = run("certify --config " + config("lft_spring"));
  EXPECT_NE(text.out.find("alpha_stiffness = 0.5, alpha_actuator = 0.5"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("d_stiffness = "), std::string::npos) << text.out;
}

TEST(CliPlant, RobotCommandsRefuseAPlant) {
  const CliRun t = run("table " + config("lft_spring"));
  EXPECT_EQ(t.status, 2);
  EXPECT_NE(t.err.find("needs a manipulator config"), std::string::npos) << t.err;
  const CliRun bad = run("gamma --config " + config("lft_spring") + " --set uncertainty.alpha_M=0.1");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("key 'uncertainty.alpha_M' (set by --set)"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("expected no manipulator keys"), std::string::npos) << bad.err;
}

}  // namespace
