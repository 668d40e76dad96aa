// End-to-end checks of the dyra binary: gamma, eval and table, exit codes, messages and the JSON
// contract. The other commands have their own test_cli_<command>.cpp.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_fixture.hpp"

namespace {

TEST(Cli, GammaJsonIsIdenticalForOneAndTwoThreads) {
  const CliRun one = run("gamma --config " + config("elbow_aid") + " --samples 3000 --threads 1 --json");
  const CliRun two = run("gamma --config " + config("elbow_aid") + " --samples 3000 --threads 2 --json");
  ASSERT_EQ(one.status, 0) << one.err;
  ASSERT_EQ(two.status, 0) << two.err;
  auto a = nlohmann::json::parse(one.out), b = nlohmann::json::parse(two.out);
  EXPECT_EQ(a["threads"], 1);
  EXPECT_EQ(b["threads"], 2);
  // Wall time, thread count and the engine's work counters depend on scheduling; nothing else may.
  for (auto* j : {&a, &b})
    for (const char* key : {"seconds", "threads", "certified", "norms_computed"}) j->erase(key);
  EXPECT_EQ(a, b);
  for (const char* key :
       {"gamma_hat", "samples", "unstable", "peak_frequency", "q_bound", "worst_index", "seed", "version"})
    EXPECT_TRUE(a.contains(key)) << key;
  EXPECT_TRUE(a["gamma_hat"].is_number());
  EXPECT_EQ(a["samples"], 3000);
}

TEST(Cli, UnstableGammaIsTheStringInf) {
  const CliRun r = run("gamma --config " + config("elbow_gc") + " --samples 200 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["gamma_hat"], "inf");
  EXPECT_EQ(j["q_bound"], 0.0);
  EXPECT_GT(j["unstable"].get<int>(), 0);
}

TEST(Cli, SetOverridesAndSeedAreHonoured) {
  const CliRun r = run("gamma --config " + config("elbow_aid") +
                       " --set uncertainty.alpha_M=0.1 --set controller.Kd=40 --samples 100 --seed 9 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["alpha_M"], 0.1);
  EXPECT_EQ(j["seed"], 9);
}

TEST(Cli, EvalReproducesTheWorstSampleExactly) {
  static const auto dir = scratch_dir();
  const std::string delta = (dir / "worst.txt").string();
  const CliRun g = run("gamma --config " + config("elbow_aid") + " --samples 2000 --json --worst-delta " + delta);
  ASSERT_EQ(g.status, 0) << g.err;
  const CliRun e = run("eval --config " + config("elbow_aid") + " --delta " + delta + " --json");
  ASSERT_EQ(e.status, 0) << e.err;
  const auto gj = nlohmann::json::parse(g.out), ej = nlohmann::json::parse(e.out);
  EXPECT_EQ(ej["hinf"], gj["gamma_hat"]);
  EXPECT_EQ(ej["peak_frequency"], gj["peak_frequency"]);
  EXPECT_EQ(ej["stable"], true);
  EXPECT_EQ(ej["within_bounds"], true);
  EXPECT_EQ(ej["block_norms"].size(), 2u);
}

TEST(Cli, EvalReportsInstability) {
  const std::string delta = write("unstable.txt", "-2.7, 0, 0, 0, 0\n0, -2.7, 0, 0, 0\n0 0 0 0 0\n0 0 0 0 0\n");
  const CliRun e = run("eval --config " + config("elbow_gc") + " --delta " + delta + " --json");
  ASSERT_EQ(e.status, 0) << e.err;
  const auto j = nlohmann::json::parse(e.out);
  EXPECT_EQ(j["hinf"], "inf");
  EXPECT_EQ(j["stable"], false);
}

TEST(Cli, BadDeltaFilesAreClearErrors) {
  struct Case {
    const char* text;
    const char* fragment;
  };
  const Case cases[] = {
      {"0 0 0 0\n0 0 0 0\n0 0 0 0\n0 0 0 0\n", "expected 5 numbers per row"},
      {"0 0 0 0 0\n0 0 0 0 0\n0 0 0 0 0\n", "expected 4 rows"},
      {"0 0 0.5 0 0\n0 0 0 0 0\n0 0 0 0 0\n0 0 0 0 0\n", "outside the blocks"},
      {"nan 0 0 0 0\n0 0 0 0 0\n0 0 0 0 0\n0 0 0 0 0\n", "not a finite number"},
      {"0 0 x 0 0\n0 0 0 0 0\n0 0 0 0 0\n0 0 0 0 0\n", "'x' is not a finite number"},
  };
  int k = 0;
  for (const Case& c : cases) {
    const std::string path = write("bad" + std::to_string(k++) + ".txt", c.text);
    const CliRun r = run("eval --config " + config("elbow_aid") + " --delta " + path);
    EXPECT_EQ(r.status, 2) << c.fragment;
    EXPECT_NE(r.err.find(c.fragment), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(path), std::string::npos) << r.err;
  }
  const CliRun missing = run("eval --config " + config("elbow_aid") + " --delta /nonexistent/delta.txt");
  EXPECT_EQ(missing.status, 2);
}

TEST(Cli, BadConfigsExitWithStatus2AndNameTheKey) {
  const CliRun unknown = run("gamma --config " + config("elbow_aid") + " --set uncertainty.alpha=1");
  EXPECT_EQ(unknown.status, 2);
  EXPECT_NE(unknown.err.find("uncertainty.alpha"), std::string::npos) << unknown.err;
  const std::string bad = write("bad.toml", "[model]\ndof = 2\n[uncertainty]\nalpha_M = 0.1\nalpha_Psi = -4\n");
  const CliRun negative = run("gamma --config " + bad);
  EXPECT_EQ(negative.status, 2);
  EXPECT_NE(negative.err.find("uncertainty.alpha_Psi"), std::string::npos) << negative.err;
  EXPECT_NE(negative.err.find(bad), std::string::npos) << negative.err;
  const CliRun missing = run("gamma --config /nonexistent.toml");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("cannot open"), std::string::npos) << missing.err;
  const CliRun unstable_k0 = run("gamma --config " + config("elbow_aid") + " --set controller.Kp=-5");
  EXPECT_EQ(unstable_k0.status, 2);
  EXPECT_NE(unstable_k0.err.find("does not stabilize"), std::string::npos) << unstable_k0.err;
  const CliRun usage = run("gamma");
  EXPECT_EQ(usage.status, 2);
}

TEST(Cli, TableWritesAnAtomicCsvWithItsProvenance) {
  static const auto dir = scratch_dir();
  const std::string out = (dir / "table.csv").string();
  const CliRun r = run("table " + config("elbow_pfl") + " " + config("elbow_aid") + " --samples 200 --out " + out);
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(out);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string csv = ss.str();
  EXPECT_NE(csv.find("# dyra "), std::string::npos);
  EXPECT_NE(csv.find("seed 1"), std::string::npos);
  EXPECT_NE(csv.find("controller,alpha_M,alpha_Psi,gamma_hat"), std::string::npos);
  EXPECT_NE(csv.find("\nPFL,0,0,0,200,0,inf"), std::string::npos) << csv;
  const CliRun bad_dir = run("table " + config("elbow_aid") + " --samples 10 --out /nonexistent/dir/t.csv");
  EXPECT_NE(bad_dir.status, 0);
  EXPECT_NE(bad_dir.err.find("/nonexistent/dir/t.csv"), std::string::npos) << bad_dir.err;
}

}  // namespace
