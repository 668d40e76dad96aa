// dyra under mpirun: two ranks give one process's results, resume, and end together on errors.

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
        for (const char* key : {"seconds", "threads", "ranks", "certified", "norms_computed"}) j->erase(key);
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
  const std::string cfg =
      write("mpi_kill.toml", "[sampling]\nsamples = " + std::to_string(interruptible_samples(20000)) +
                                 R"(
[model]
dof = 2
[uncertainty]
alpha_M = 0.2
alpha_Psi = 9.0
[controller]
Kp = 1000.0
Kd = 63.3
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
