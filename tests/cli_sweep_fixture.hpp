#pragma once
// Shared by the CLI tests that run sweeps: a small 4 x 2 sweep config, and readers of its CSV.

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "cli_fixture.hpp"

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

}  // namespace
