// dyra sweep and dyra plot end to end: the tidy CSV, resume after a kill, locking, bad input, the
// refine and certify columns, and the PNGs.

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
#include "cli_sweep_fixture.hpp"
#include "sanitizers.hpp"

namespace {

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
  const std::string cfg = sweep_config("sweep_kill.toml", interruptible_samples(40000));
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
  const std::string cfg = sweep_config("sweep_lock.toml", interruptible_samples(40000));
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
  const std::string cfg = sweep_config("sweep_int.toml", interruptible_samples(40000));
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
