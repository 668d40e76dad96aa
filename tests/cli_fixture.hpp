#pragma once
// Shared by the CLI tests: run the dyra binary, capture stdout, stderr and the exit status, and
// write scratch files.

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

struct CliRun {
  int status = -1;
  std::string out, err;
};

std::filesystem::path scratch_dir() {
  auto dir = std::filesystem::temp_directory_path() / ("dyra_cli_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

CliRun run(const std::string& args) {
  static const auto dir = scratch_dir();
  const auto err_path = dir / "stderr.txt";
  const std::string command = std::string(DYRA_CLI) + " " + args + " 2>" + err_path.string();
  CliRun r;
  FILE* pipe = ::popen(command.c_str(), "r");
  char buffer[4096];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) r.out.append(buffer, n);
  const int status = ::pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream err(err_path);
  std::stringstream ss;
  ss << err.rdbuf();
  r.err = ss.str();
  return r;
}

std::string config(const char* name) { return std::string(DYRA_SOURCE_DIR) + "/configs/" + name + ".toml"; }

std::string write(const std::string& name, const std::string& text) {
  static const auto dir = scratch_dir();
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

std::string source_path(const std::string& relative) { return std::string(DYRA_SOURCE_DIR) + "/" + relative; }

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace
