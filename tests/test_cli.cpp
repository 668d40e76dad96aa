// End-to-end checks of the dyra binary: exit codes, messages and the JSON contract.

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
    for (const char* key : {"seconds", "threads", "certified", "norms_computed", "peak_records"}) j->erase(key);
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

namespace {

const char* kSweepConfig = R"(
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
samples = SAMPLES
[[sweep.axis]]
key = "uncertainty.alpha_M"
values = [0.1, 0.4, 0.7, 0.95]
[[sweep.axis]]
key = "uncertainty.alpha_Psi"
values = [0.0, 40.0]
)";

std::string sweep_config(const std::string& name, int samples) {
  std::string text = kSweepConfig;
  text.replace(text.find("SAMPLES"), 7, std::to_string(samples));
  return write(name, text);
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The data rows without the timing column, keyed by point.
std::map<int, std::string> rows_of(const std::string& csv) {
  std::map<int, std::string> rows;
  std::istringstream in(csv);
  std::string line;
  bool columns = false;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (!columns) {
      columns = true;
      continue;
    }
    const int point = std::stoi(line.substr(0, line.find(',')));
    EXPECT_EQ(rows.count(point), 0u) << "duplicate row for point " << point;
    rows[point] = line.substr(0, line.rfind(','));  // drop "seconds"
  }
  return rows;
}

// Starts `dyra sweep` (one thread, quiet) in a child process and returns its pid.
pid_t start_sweep(const std::string& cfg, const std::string& out) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl(DYRA_CLI, DYRA_CLI, "sweep", "--config", cfg.c_str(), "--out", out.c_str(), "--quiet", "--threads", "1",
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

// Polls `out` for up to 12 s until it holds at least `rows` data rows.
void wait_for_rows(const std::string& out, std::size_t rows) {
  for (int i = 0; i < 6000 && rows_of(slurp(out)).size() < rows; ++i)
    ::usleep(20000);  // the event; 120 s bounds a hang
}

TEST(CliSweep, WritesTheTidySchemaAndIsIdenticalForAnyThreadCount) {
  static const auto dir = scratch_dir();
  const std::string cfg = sweep_config("sweep_a.toml", 800);
  const std::string one = (dir / "one.csv").string(), two = (dir / "two.csv").string();
  std::filesystem::remove(one);
  std::filesystem::remove(two);
  ASSERT_EQ(run("sweep --config " + cfg + " --out " + one + " --threads 1 --quiet").status, 0);
  ASSERT_EQ(run("sweep --config " + cfg + " --out " + two + " --threads 2 --quiet").status, 0);
  const std::string csv = slurp(one);
  EXPECT_NE(csv.find("# dyra "), std::string::npos);
  EXPECT_NE(csv.find(" hash "), std::string::npos);
  EXPECT_NE(csv.find(" seed 1 "), std::string::npos);
  EXPECT_NE(csv.find("# axes alpha_M:linear alpha_Psi:linear"), std::string::npos);
  EXPECT_NE(
      csv.find("\npoint,alpha_M,alpha_Psi,samples,gamma_hat,unstable,q_bound,peak_frequency,worst_index,seconds\n"),
      std::string::npos);
  const auto a = rows_of(csv), b = rows_of(slurp(two));
  EXPECT_EQ(a.size(), 8u);
  EXPECT_EQ(a, b);
  // An unstable cell reads "inf" with q_bound 0.
  EXPECT_NE(a.at(7).find(",inf,"), std::string::npos) << a.at(7);
}

TEST(CliSweep, ResumeAfterSigkillEqualsAnUninterruptedRun) {
  static const auto dir = scratch_dir();
  const std::string cfg = sweep_config("sweep_kill.toml", 40000);
  const std::string full = (dir / "full.csv").string(), cut = (dir / "cut.csv").string();
  std::filesystem::remove(full);
  std::filesystem::remove(cut);
  ASSERT_EQ(run("sweep --config " + cfg + " --out " + full + " --quiet").status, 0);
  // Start, wait for some rows, kill -9 mid-run, append a torn line as a kill mid-write would.
  const pid_t pid = start_sweep(cfg, cut);
  wait_for_rows(cut, 2);
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  const std::size_t before = rows_of(slurp(cut)).size();
  ASSERT_GE(before, 1u);
  ASSERT_LT(before, 8u) << "the run finished before the kill; make it slower";
  std::ofstream(cut, std::ios::app) << "5,0.7,40.0,4000";  // torn row, no newline
  const CliRun resumed = run("sweep --config " + cfg + " --out " + cut + " --resume --quiet");
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_EQ(rows_of(slurp(cut)), rows_of(slurp(full)));
}

// Two sweeps never write one file: the second waits for nobody and stops with the lock's message.
TEST(CliSweep, ASecondWriterOnTheSameOutputIsRefused) {
  static const auto dir = scratch_dir();
  const std::string cfg = sweep_config("sweep_lock.toml", 40000);
  const std::string out = (dir / "locked.csv").string();
  std::filesystem::remove(out);
  const pid_t pid = start_sweep(cfg, out);
  wait_for_rows(out, 1);
  const CliRun second = run("sweep --config " + cfg + " --out " + out + " --resume --quiet");
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_EQ(second.status, 2) << second.err;
  EXPECT_NE(second.err.find("another process is writing this file"), std::string::npos) << second.err;
}

TEST(CliSweep, AResumeThatCannotLockTheFileLeavesItUntouched) {
  // A torn last row is cut only under the lock: a run refused the lock must not cut the row of the
  // run that holds it (which would be mid-write).
  static const auto dir = scratch_dir();
  const std::string cfg = sweep_config("sweep_torn_locked.toml", 200);
  const std::string out = (dir / "torn_locked.csv").string();
  std::filesystem::remove(out);
  ASSERT_EQ(run("sweep --config " + cfg + " --out " + out + " --quiet").status, 0);
  std::string torn = slurp(out);
  torn.resize(torn.size() - 5);
  { std::ofstream(out, std::ios::binary | std::ios::trunc) << torn; }
  const int fd = ::open(out.c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const CliRun refused = run("sweep --config " + cfg + " --out " + out + " --resume --quiet");
  ::close(fd);
  EXPECT_EQ(refused.status, 2) << refused.err;
  EXPECT_NE(refused.err.find("another process is writing this file"), std::string::npos) << refused.err;
  EXPECT_EQ(slurp(out), torn);
  const CliRun resumed = run("sweep --config " + cfg + " --out " + out + " --resume --quiet");
  EXPECT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_EQ(slurp(out).substr(0, torn.rfind('\n') + 1), torn.substr(0, torn.rfind('\n') + 1));
}

TEST(CliSweep, SigintLeavesAResumableFile) {
  static const auto dir = scratch_dir();
  const std::string cfg = sweep_config("sweep_int.toml", 40000);
  const std::string out = (dir / "int.csv").string();
  std::filesystem::remove(out);
  const pid_t pid = start_sweep(cfg, out);
  wait_for_rows(out, 1);
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const std::string csv = slurp(out);
  EXPECT_EQ(csv.back(), '\n');  // no torn row after a clean stop
  const CliRun resumed = run("sweep --config " + cfg + " --out " + out + " --resume --quiet");
  EXPECT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_EQ(rows_of(slurp(out)).size(), 8u);
}

TEST(CliSweep, BadInputIsAnErrorAndWritesNothing) {
  static const auto dir = scratch_dir();
  const std::string cfg = sweep_config("sweep_bad.toml", 100);
  const CliRun no_dir = run("sweep --config " + cfg + " --out /nonexistent/dir/s.csv");
  EXPECT_EQ(no_dir.status, 2);
  EXPECT_NE(no_dir.err.find("does not exist"), std::string::npos) << no_dir.err;
  const CliRun no_axes = run("sweep --config " + config("elbow_aid") + " --out " + (dir / "none.csv").string());
  EXPECT_EQ(no_axes.status, 2);
  EXPECT_NE(no_axes.err.find("sweep.axis"), std::string::npos) << no_axes.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "none.csv"));
  const std::string out = (dir / "twice.csv").string();
  std::filesystem::remove(out);
  ASSERT_EQ(run("sweep --config " + cfg + " --out " + out + " --quiet").status, 0);
  const CliRun again = run("sweep --config " + cfg + " --out " + out + " --quiet");
  EXPECT_EQ(again.status, 2);
  EXPECT_NE(again.err.find("--resume"), std::string::npos) << again.err;
  const CliRun other = run("sweep --config " + cfg + " --out " + out + " --resume --set controller.Kd=50");
  EXPECT_EQ(other.status, 2);
  EXPECT_NE(other.err.find("hash"), std::string::npos) << other.err;
  const CliRun bad_axis =
      run("sweep --config " + cfg + " --out " + (dir / "x.csv").string() + " --set uncertainty.alpha_M=-1");
  EXPECT_EQ(bad_axis.status, 2);
}

TEST(CliPlot, DrawsLineAndHeatmapPngs) {
  static const auto dir = scratch_dir();
  const std::string cfg = sweep_config("sweep_plot.toml", 300);
  const std::string csv2 = (dir / "plot2.csv").string(), csv1 = (dir / "plot1.csv").string();
  std::filesystem::remove(csv2);
  std::filesystem::remove(csv1);
  ASSERT_EQ(run("sweep --config " + cfg + " --out " + csv2 + " --quiet").status, 0);
  std::string one_text = kSweepConfig;
  one_text.replace(one_text.find("SAMPLES"), 7, "300");
  one_text.resize(one_text.find("[[sweep.axis]]\nkey = \"uncertainty.alpha_Psi\""));
  const std::string one_axis = write("plot1.toml", one_text);
  ASSERT_EQ(run("sweep --config " + one_axis + " --out " + csv1 + " --quiet").status, 0);
  for (const auto& csv : {csv1, csv2}) {
    const std::string png = csv + ".png";
    std::filesystem::remove(png);
    const CliRun r = run("plot " + csv + " --out " + png);
    ASSERT_EQ(r.status, 0) << r.err;
    const std::string bytes = slurp(png);
    ASSERT_GE(bytes.size(), 1000u);
    EXPECT_EQ(bytes.substr(1, 3), "PNG");
    // An existing PNG stays unless --force; the plot never replaces its own CSV.
    const CliRun again = run("plot " + csv + " --out " + png);
    EXPECT_EQ(again.status, 2);
    EXPECT_NE(again.err.find("pass --force"), std::string::npos) << again.err;
    EXPECT_EQ(run("plot " + csv + " --out " + png + " --force").status, 0);
    const std::string before = slurp(csv);
    const CliRun onto_input = run("plot " + csv + " --out " + csv + " --force");
    EXPECT_EQ(onto_input.status, 2);
    EXPECT_NE(onto_input.err.find("input of this command"), std::string::npos) << onto_input.err;
    EXPECT_EQ(slurp(csv), before);
  }
  EXPECT_EQ(run("plot /nonexistent.csv --out " + (dir / "x.png").string()).status, 2);
}

}  // namespace

namespace {

TEST(CliRefine, JsonContractAndTheWitnessReproducesUnderEval) {
  const std::string delta = (scratch_dir() / "refine_delta.txt").string();
  const CliRun r = run("refine --config " + config("elbow_aid") + " --samples 2000 --json --out-delta " + delta);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"gamma_mc", "gamma_lower", "destabilizing", "max_real_part", "peak_frequency", "delta_file",
                          "evaluations", "seconds", "seed", "version"})
    EXPECT_TRUE(j.contains(key)) << key;
  ASSERT_FALSE(j["destabilizing"].get<bool>());
  EXPECT_GE(j["gamma_lower"].get<double>(), j["gamma_mc"].get<double>());
  EXPECT_LT(j["max_real_part"].get<double>(), 0.0);
  EXPECT_EQ(j["delta_file"], delta);
  const CliRun e = run("eval --config " + config("elbow_aid") + " --delta " + delta + " --json");
  ASSERT_EQ(e.status, 0) << e.err;
  const auto ej = nlohmann::json::parse(e.out);
  EXPECT_EQ(ej["hinf"], j["gamma_lower"]);  // the same computation on the same bits
  EXPECT_TRUE(ej["within_bounds"].get<bool>());
}

TEST(CliRefine, DestabilizingWitnessIsReportedAsInfAndEvalAgrees) {
  const std::string delta = (scratch_dir() / "refine_unstable.txt").string();
  const std::string args =
      " --config " + config("elbow_aid") + " --set uncertainty.alpha_M=0.9 --set uncertainty.alpha_Psi=0";
  const CliRun r = run("refine" + args + " --samples 300 --json --out-delta " + delta);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["destabilizing"].get<bool>());
  EXPECT_EQ(j["gamma_lower"], "inf");
  EXPECT_EQ(j["gamma_mc"].is_number(), true) << "300 samples miss the instability";
  EXPECT_GT(j["max_real_part"].get<double>(), 0.0);
  const CliRun e = run("eval" + args + " --delta " + delta + " --json");
  ASSERT_EQ(e.status, 0) << e.err;
  const auto ej = nlohmann::json::parse(e.out);
  EXPECT_FALSE(ej["stable"].get<bool>());
  EXPECT_TRUE(ej["within_bounds"].get<bool>());
}

TEST(CliMargin, PlanarElbowMarginsAndTheirWitness) {
  const std::string delta = (scratch_dir() / "margin_delta.txt").string();
  const CliRun r = run("margin --config " + config("elbow_aid") +
                       " --set uncertainty.alpha_Psi=0 --axis uncertainty.alpha_M --json --out-delta " + delta);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "bracketed");
  const double lower = j["lower"].get<double>(), upper = j["upper"].get<double>();
  EXPECT_LE(upper - lower, 1e-4 * upper);
  EXPECT_LE(lower, 0.866192);  // the eigenvalue-disk bound 0.8661909 (tests/test_refine.cpp)
  EXPECT_GE(upper, 0.866190);
  EXPECT_TRUE(j["lower_certified"].get<bool>()) << "the lower end is proven robustly stable";
  const CliRun e = run("eval --config " + config("elbow_aid") + " --set uncertainty.alpha_Psi=0" +
                       j["eval_overrides"].get<std::string>() + " --delta " + delta + " --json");
  ASSERT_EQ(e.status, 0) << e.err;
  const auto ej = nlohmann::json::parse(e.out);
  EXPECT_FALSE(ej["stable"].get<bool>());
  EXPECT_TRUE(ej["within_bounds"].get<bool>());

  const CliRun psi = run("margin --config " + config("elbow_aid") +
                         " --set uncertainty.alpha_M=0 --axis uncertainty.alpha_Psi --json");
  ASSERT_EQ(psi.status, 0) << psi.err;
  const auto pj = nlohmann::json::parse(psi.out);
  EXPECT_LE(pj["lower"].get<double>(), 63.3);  // Kd: the Lyapunov bound and a diagonal witness meet
  EXPECT_GE(pj["upper"].get<double>(), 63.3);
}

TEST(CliMargin, NothingFoundUpToTheEndIsSaidPlainly) {
  // Below the elbow's margin 0.866 the scaled small-gain test proves robust stability...
  const CliRun proven = run("margin --config " + config("elbow_aid") +
                            " --set uncertainty.alpha_Psi=0 --axis uncertainty.alpha_M --to 0.5");
  ASSERT_EQ(proven.status, 0) << proven.err;
  EXPECT_NE(proven.out.find("none found up to 0.5"), std::string::npos) << proven.out;
  EXPECT_NE(proven.out.find("proven"), std::string::npos) << proven.out;
  // ... at 2.5 times the AID bounds (margin 2.53) it cannot: then it is only a search result.
  const CliRun searched = run("margin --config " + config("elbow_aid") + " --axis uncertainty.scale --to 2.5 --json");
  ASSERT_EQ(searched.status, 0) << searched.err;
  const auto j = nlohmann::json::parse(searched.out);
  EXPECT_EQ(j["status"], "not_found");
  EXPECT_FALSE(j["lower_certified"].get<bool>());
  EXPECT_GE(j["lower_certificate_value"].get<double>(), 1.0);
  const CliRun human = run("margin --config " + config("elbow_aid") + " --axis uncertainty.scale --to 2.5");
  EXPECT_NE(human.out.find("not a proof"), std::string::npos) << human.out;
}

TEST(CliMargin, BadAxesAndRangesAreErrors) {
  const CliRun text_key = run("margin --config " + config("elbow_aid") + " --axis model.structure");
  EXPECT_EQ(text_key.status, 2);
  EXPECT_NE(text_key.err.find("model.structure"), std::string::npos) << text_key.err;
  EXPECT_NE(text_key.err.find("numeric config key"), std::string::npos) << text_key.err;
  const CliRun unknown = run("margin --config " + config("elbow_aid") + " --axis uncertainty.alpha");
  EXPECT_EQ(unknown.status, 2);
  const CliRun reversed =
      run("margin --config " + config("elbow_aid") + " --axis uncertainty.alpha_M --from 1 --to 0.5");
  EXPECT_EQ(reversed.status, 2);
  EXPECT_NE(reversed.err.find("to"), std::string::npos) << reversed.err;
  const CliRun negative = run("margin --config " + config("elbow_aid") + " --axis uncertainty.alpha_M --from -1");
  EXPECT_EQ(negative.status, 2);
  EXPECT_NE(negative.err.find("uncertainty.alpha_M"), std::string::npos) << negative.err;
  const CliRun gain = run("margin --config " + config("elbow_aid") + " --axis controller.Kp --from -5 --to 10");
  EXPECT_EQ(gain.status, 2);
}

TEST(CliSweep, RefineAddsLowerBoundColumnsAndMarksMissedInstability) {
  const std::string cfg = write("refine_sweep.toml", R"(
[model]
name = "refined"
dof = 2
[uncertainty]
alpha_M = 0.0
alpha_Psi = 0.0
[controller]
Kp = 1000.0
Kd = 63.3
[sampling]
samples = 300
[sweep]
refine = true
[[sweep.axis]]
key = "uncertainty.alpha_M"
values = [0.3, 0.9]
)");
  const std::string out = (scratch_dir() / "refine_sweep.csv").string();
  std::filesystem::remove(out);
  const CliRun r = run("sweep --config " + cfg + " --out " + out + " --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string csv = slurp(out);
  EXPECT_NE(csv.find(",worst_index,gamma_lower,destabilizing,seconds\n"), std::string::npos) << csv;
  const auto rows = rows_of(csv);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows.at(0).substr(rows.at(0).size() - 2), ",0") << rows.at(0);
  EXPECT_EQ(rows.at(1).substr(rows.at(1).size() - 6), ",inf,1") << rows.at(1);
  const std::string png = (scratch_dir() / "refine_sweep.png").string();
  const CliRun p = run("plot " + out + " --out " + png);
  ASSERT_EQ(p.status, 0) << p.err;
  EXPECT_TRUE(std::filesystem::exists(png));
}

}  // namespace

namespace {

TEST(CliCertify, JsonContractAndNoCertificateCase) {
  const CliRun r = run("certify --config " + config("elbow_aid") + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"gamma_upper", "q_bound_certified", "scalings", "hinf_scaled", "evaluations", "seconds",
                          "status", "version", "config_hash"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["status"], "certified");
  EXPECT_LT(j["hinf_scaled"].get<double>(), 1.0);
  EXPECT_NEAR(j["q_bound_certified"].get<double>() * j["gamma_upper"].get<double>(), 1.0, 1e-12);
  EXPECT_GT(j["scalings"]["d_M"].get<double>(), 0.0);
  const CliRun sid = run("certify --config " + config("elbow_sid") + " --json");
  ASSERT_EQ(sid.status, 0) << sid.err;
  const auto sj = nlohmann::json::parse(sid.out);
  EXPECT_EQ(sj["gamma_upper"], "inf");
  EXPECT_EQ(sj["q_bound_certified"], 0.0);
  const CliRun human = run("certify --config " + config("elbow_sid"));
  EXPECT_NE(human.out.find("no scaled small-gain certificate"), std::string::npos) << human.out;
}

TEST(CliBracket, OrdersTheThreeBoundsAndExplainsThem) {
  const CliRun r = run("gamma --bracket --config " + config("elbow_aid") + " --samples 3000 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const double lower = j["gamma_lower"].get<double>(), hat = j["gamma_hat"].get<double>(),
               upper = j["gamma_upper"].get<double>();
  EXPECT_LE(hat, lower);
  EXPECT_LE(lower, upper);
  EXPECT_EQ(j["unstable"], 0);
  EXPECT_EQ(j["unstable_fraction_ci95"][0], 0.0);
  EXPECT_GT(j["unstable_fraction_ci95"][1].get<double>(), 0.0);
  const CliRun human = run("gamma --bracket --config " + config("elbow_sid") + " --samples 3000");
  ASSERT_EQ(human.status, 0) << human.err;
  for (const char* phrase :
       {"gamma_lower", "gamma_hat", "gamma_upper", "Clopper-Pearson", "certified", "probabilistic"})
    EXPECT_NE(human.out.find(phrase), std::string::npos) << phrase << "\n" << human.out;
}

std::vector<std::vector<std::string>> csv_rows(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

TEST(CliBracket, TableAddsTheBracketAndKeepsAlgorithm1sColumns) {
  static const auto dir = scratch_dir();
  const std::string plain = (dir / "table_plain.csv").string(), bracketed = (dir / "table_bracket.csv").string();
  const std::string configs = config("elbow_pfl") + " " + config("elbow_aid") + " " + config("elbow_sid");
  ASSERT_EQ(run("table " + configs + " --samples 3000 --out " + plain).status, 0);
  const CliRun r = run("table " + configs + " --samples 3000 --bracket --out " + bracketed);
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* column : {"gamma_lower", "gamma_hat", "gamma_upper", "||Q||< cert"})
    EXPECT_NE(r.out.find(column), std::string::npos) << column << "\n" << r.out;
  const auto a = csv_rows(plain), b = csv_rows(bracketed);
  ASSERT_EQ(a.size(), 4u);
  ASSERT_EQ(b.size(), 4u);
  ASSERT_EQ(b[0].size(), a[0].size() + 3);
  EXPECT_EQ(b[0][a[0].size()], "gamma_lower");
  EXPECT_EQ(b[0][a[0].size() + 1], "gamma_upper");
  EXPECT_EQ(b[0][a[0].size() + 2], "q_bound_certified");
  const std::size_t seconds = a[0].size() - 1;
  for (std::size_t row = 0; row < a.size(); ++row)
    for (std::size_t k = 0; k < seconds; ++k) EXPECT_EQ(a[row][k], b[row][k]) << a[0][k] << " row " << row;
  // The AID row's bounds are gamma --bracket's, to the last bit.
  const auto j =
      nlohmann::json::parse(run("gamma --bracket --config " + config("elbow_aid") + " --samples 3000 --json").out);
  EXPECT_EQ(std::stod(b[2][a[0].size()]), j["gamma_lower"].get<double>());
  EXPECT_EQ(std::stod(b[2][a[0].size() + 1]), j["gamma_upper"].get<double>());
  EXPECT_EQ(std::stod(b[2][a[0].size() + 2]), j["q_bound_certified"].get<double>());
  EXPECT_EQ(b[3][a[0].size()], "inf");  // SID: a destabilizing Delta
  EXPECT_EQ(b[3][a[0].size() + 2], "0");
}

TEST(CliSweep, CertifyAddsTheUpperBoundColumnAndOutlinesTheCertifiedRegion) {
  const std::string cfg = write("certify_sweep.toml", R"(
[model]
dof = 2
[uncertainty]
alpha_M = 0.0
alpha_Psi = 0.0
[controller]
Kp = 1000.0
Kd = 63.3
[sampling]
samples = 200
[sweep]
certify = true
[[sweep.axis]]
key = "uncertainty.alpha_M"
values = [0.2, 0.95]
[[sweep.axis]]
key = "uncertainty.alpha_Psi"
values = [5.0, 70.0]
)");
  const std::string out = (scratch_dir() / "certify_sweep.csv").string();
  std::filesystem::remove(out);
  const CliRun r = run("sweep --config " + cfg + " --out " + out + " --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string csv = slurp(out);
  EXPECT_NE(csv.find(",worst_index,gamma_upper,seconds\n"), std::string::npos) << csv;
  const auto rows = rows_of(csv);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_NE(rows.at(0).substr(rows.at(0).rfind(',') + 1), "inf") << "(0.2, 5) is certified";
  for (int point : {1, 2, 3}) EXPECT_EQ(rows.at(point).substr(rows.at(point).rfind(',') + 1), "inf") << point;
  const std::string png = (scratch_dir() / "certify_sweep.png").string();
  ASSERT_EQ(run("plot " + out + " --out " + png).status, 0);
  EXPECT_TRUE(std::filesystem::exists(png));
  // Resume accepts its own file.
  EXPECT_EQ(run("sweep --config " + cfg + " --out " + out + " --quiet --resume").status, 0);
}

}  // namespace

#ifdef DYRA_WITH_MPI
namespace {

// mpirun on this machine: two ranks on two cores, as root when the tests run as root. The leak
// checker is off inside it: Open MPI's own allocations outlive MPI_Finalize by design.
std::string mpirun(int ranks) {
  return "mpirun --allow-run-as-root --oversubscribe -x ASAN_OPTIONS=detect_leaks=0 -np " + std::to_string(ranks) +
         " " + std::string(DYRA_CLI) + " ";
}

CliRun run_mpi(int ranks, const std::string& args) {
  static const auto dir = scratch_dir();
  const auto err_path = dir / "mpi_stderr.txt";
  CliRun r;
  FILE* pipe = ::popen((mpirun(ranks) + args + " 2>" + err_path.string()).c_str(), "r");
  char buffer[4096];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) r.out.append(buffer, n);
  const int status = ::pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = slurp(err_path.string());
  return r;
}

TEST(CliMpi, GammaOnTwoRanksEqualsOneProcess) {
  for (const char* name : {"elbow_aid", "elbow_sid"}) {
    const std::string args = "gamma --config " + config(name) + " --samples 6000 --json";
    const CliRun one = run(args + " --threads 1");
    ASSERT_EQ(one.status, 0) << one.err;
    for (const char* threads : {" --threads 1", " --threads 2"}) {
      const CliRun two = run_mpi(2, args + threads);
      ASSERT_EQ(two.status, 0) << two.err;
      auto a = nlohmann::json::parse(one.out), b = nlohmann::json::parse(two.out);
      EXPECT_EQ(b["ranks"], 2);
      for (auto* j : {&a, &b})
        for (const char* key : {"seconds", "threads", "ranks", "certified", "norms_computed", "peak_records"})
          j->erase(key);
      EXPECT_EQ(a, b) << name << threads;
    }
  }
}

TEST(CliMpi, SweepOnTwoRanksWritesTheSameRowsAndResumes) {
  static const auto dir = scratch_dir();
  const std::string cfg = sweep_config("mpi_sweep.toml", 2000);
  const std::string serial = (dir / "mpi_serial.csv").string(), parallel = (dir / "mpi_parallel.csv").string();
  std::filesystem::remove(serial);
  std::filesystem::remove(parallel);
  ASSERT_EQ(run("sweep --config " + cfg + " --out " + serial + " --quiet").status, 0);
  const CliRun r = run_mpi(2, "sweep --config " + cfg + " --out " + parallel + " --quiet --threads 1");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(rows_of(slurp(parallel)), rows_of(slurp(serial)));
  // Resume under MPI: cut the file to its header and two rows, finish it on two ranks.
  std::string text = slurp(parallel);
  std::size_t cut = 0;
  for (int lines = 0, data = 0; cut < text.size(); ++cut) {
    if (text[cut] != '\n') continue;
    ++lines;
    if (text[cut + 1 < text.size() ? cut + 1 : cut] != '#' && lines > 5 && ++data == 3) break;
  }
  std::ofstream(parallel, std::ios::trunc) << text.substr(0, cut + 1);
  ASSERT_LT(rows_of(slurp(parallel)).size(), rows_of(slurp(serial)).size());
  const CliRun resumed = run_mpi(2, "sweep --config " + cfg + " --out " + parallel + " --quiet --resume");
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_EQ(rows_of(slurp(parallel)), rows_of(slurp(serial)));
}

TEST(CliMpi, BadInputEndsEveryRankWithStatus2) {
  const CliRun r = run_mpi(2, "gamma --config " + config("elbow_aid") + " --set uncertainty.alpha_M=-1");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("uncertainty.alpha_M"), std::string::npos) << r.err;
  const CliRun sweep =
      run_mpi(2, "sweep --config " + sweep_config("mpi_bad.toml", 100) + " --out /nonexistent/dir/x.csv");
  EXPECT_EQ(sweep.status, 2) << sweep.err;
  EXPECT_NE(sweep.err.find("does not exist"), std::string::npos) << sweep.err;
}

// The pid of the dyra process that is `rank` of the run writing `marker` (found through /proc).
pid_t find_rank(int rank, const std::string& marker) {
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmdline = slurp(entry.path().string() + "/cmdline"),
                environ = slurp(entry.path().string() + "/environ");
    for (char& c : cmdline)
      if (c == '\0') c = ' ';
    const std::string want = "OMPI_COMM_WORLD_RANK=" + std::to_string(rank);
    if (cmdline.find(marker) == std::string::npos || cmdline.find("mpirun") != std::string::npos) continue;
    for (std::size_t at = environ.find(want); at != std::string::npos; at = environ.find(want, at + 1))
      if ((at == 0 || environ[at - 1] == '\0') &&
          (at + want.size() == environ.size() || environ[at + want.size()] == '\0'))
        return static_cast<pid_t>(std::stol(name));
  }
  return -1;
}

TEST(CliMpi, KillingARankEndsTheRunAndResumeCompletesIt) {
  static const auto dir = scratch_dir();
  const std::string cfg = write("mpi_kill.toml", R"(
[model]
dof = 2
[uncertainty]
alpha_M = 0.2
alpha_Psi = 9.0
[controller]
Kp = 1000.0
Kd = 63.3
[sampling]
samples = 20000
[[sweep.axis]]
key = "uncertainty.alpha_M"
from = 0.05
to = 0.6
steps = 16
)");
  const std::string reference = (dir / "mpi_kill_reference.csv").string(), out = (dir / "mpi_kill.csv").string();
  std::filesystem::remove(reference);
  std::filesystem::remove(out);
  ASSERT_EQ(run("sweep --config " + cfg + " --out " + reference + " --quiet").status, 0);
  const std::string command = mpirun(2) + "sweep --config " + cfg + " --out " + out + " --quiet --threads 1";
  FILE* job = ::popen((command + " >/dev/null 2>" + (dir / "mpi_kill_err.txt").string()).c_str(), "r");
  wait_for_rows(out, 3);
  const pid_t victim = find_rank(1, out);
  ASSERT_GT(victim, 0) << "rank 1 not found";
  ::kill(victim, SIGKILL);
  const int status = ::pclose(job);
  EXPECT_NE(WEXITSTATUS(status), 0) << "a dead rank must fail the run";
  const std::string err = slurp((dir / "mpi_kill_err.txt").string());
  EXPECT_FALSE(err.empty()) << "the run must say why it ended";
  const std::size_t before = rows_of(slurp(out)).size();
  EXPECT_LT(before, 16u);
  const CliRun resumed = run_mpi(2, "sweep --config " + cfg + " --out " + out + " --quiet --resume");
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_EQ(rows_of(slurp(out)), rows_of(slurp(reference)));
}

}  // namespace
#endif

namespace {

std::string model(const char* name) { return std::string(DYRA_SOURCE_DIR) + "/models/" + name; }

TEST(CliBounds, EmittedConfigRunsAndCarriesTheBounds) {
  const std::string emitted = (scratch_dir() / "elbow_aid_bounds.toml").string();
  std::filesystem::remove(emitted);
  const CliRun b = run("bounds --model " + model("elbow.toml") + " --estimate AID:" + model("elbow_aid_estimate.toml") +
                       " --points 4096 --json --emit-config " + emitted);
  ASSERT_EQ(b.status, 0) << b.err;
  const auto j = nlohmann::json::parse(b.out);
  const double alpha_M = j["alpha_M"]["value"], alpha_Psi = j["alpha_Psi"];
  EXPECT_NEAR(alpha_M, 0.2523, 0.005 * 0.2523);
  EXPECT_EQ(j["alpha_M"]["q"].size(), 2u);
  EXPECT_EQ(j["psi_method"], "tightest");
  EXPECT_GT(alpha_Psi, 0.0);
  EXPECT_LT(alpha_Psi, j["A1"]["alpha_Psi"].get<double>() * (1 + 1e-12));
  const CliRun g = run("gamma --config " + emitted + " --samples 300 --json");
  ASSERT_EQ(g.status, 0) << g.err;
  const auto gj = nlohmann::json::parse(g.out);
  EXPECT_EQ(gj["alpha_M"].get<double>(), alpha_M);  // written with round-trip precision
  EXPECT_EQ(gj["alpha_Psi"].get<double>(), alpha_Psi);
  std::ifstream in(emitted);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("# Rerun: dyra bounds"), std::string::npos);
  EXPECT_NE(text.str().find("--points 4096 --starts 8"), std::string::npos) << text.str();
  EXPECT_EQ(j["command"].get<std::string>().find("dyra bounds --model"), 0u);
  EXPECT_NE(text.str().find("Kd = 63.2455532"), std::string::npos) << text.str();  // 2 sqrt(1000)
}

TEST(CliBounds, PlotWritesAPngAndItsDataWithProvenance) {
  const std::string png = write("sid_bound.png", "");
  std::filesystem::remove(png);
  const CliRun r = run("bounds --model " + model("elbow.toml") + " --estimate SID --points 1024 --plot " + png);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_GT(std::filesystem::file_size(png), 1000u);
  std::ifstream in(std::filesystem::path(png).replace_extension(".csv"));
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("# dyra bounds "), std::string::npos);
  EXPECT_NE(text.str().find("estimate 'SID'"), std::string::npos);
  EXPECT_NE(text.str().find("quantity,x_norm,largest_value\nn_tilde,0,0\n"), std::string::npos) << text.str();
}

TEST(CliBounds, BadInputExitsWithTwoAndSaysWhat) {
  struct Case {
    std::string args, expected;
  };
  const std::string elbow = "--model " + model("elbow.toml");
  const std::string broken = write("broken_robot.urdf", "<robot name='x'><link name='a'>");
  const std::string helical = write("helical.urdf", R"(<robot name="h"><link name="base"/>
    <joint name="screw" type="helical"><parent link="base"/><child link="nut"/></joint>
    <link name="nut"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial></link></robot>)");
  const std::string not_psd = write("not_psd.toml", R"([robot]
name = "bad"
[[link]]
name = "arm"
type = "revolute"
a = 0.5
mass = 1.0
com = [0.0, 0.0, 0.0]
inertia = [0.1, 0.1, -0.1, 0.0, 0.0, 0.0]
)");
  const Case cases[] = {
      {elbow + " --estimate AID", "AID is an explicit estimate"},
      {elbow + " --estimate XYZ", "expected PFL, SID, DS, GC, NID"},
      {elbow + " --estimate SID:diag=1,x", "'x': expected a number"},
      {elbow + " --estimate payload:min=2,max=1", "payload range"},
      {elbow + " --estimate payload:mass=2", "unknown key 'mass'"},
      {elbow + " --estimate SID --psi-joints 3", "joint 3 outside 1..2"},
      {elbow + " --estimate SID --vmax -1", "v_max = -1"},
      {elbow + " --estimate SID --psi-method best", "--psi-method 'best'"},
      {elbow + " --estimate AID:" + model("p560.toml"), "the estimate model has 6 joints, the robot 2"},
      {"--model " + broken + " --estimate SID", "does not parse"},
      {"--model /nonexistent.toml --estimate SID", "cannot open"},
      {"--model " + helical + " --estimate SID", "joint 'screw' (link 'nut') has unknown type \"helical\""},
      {"--model " + not_psd + " --estimate SID",
       "link 'arm': the rotational inertia about the centre of mass is not positive semi-definite"},
      {elbow + " --estimate SID --emit-config /nonexistent/dir/x.toml", "does not exist"},
      {elbow + " --estimate SID --vmax 5 --trajectory " + model("p560_trajectory.toml"), "give one"},
      {elbow + " --estimate SID --trajectory " + model("p560_trajectory.toml"), "expected an array of 2 numbers"},
  };
  for (const Case& c : cases) {
    const CliRun r = run("bounds " + c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << c.args << "\n" << r.err;
  }
}

}  // namespace
