#pragma once
// Shared by the CLI tests: run the dyra binary and capture stdout, stderr and the exit status;
// scratch files as every test writes them (scratch_files.hpp).

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "scratch_files.hpp"

namespace {

using dyra::testing::scratch_dir;
using dyra::testing::source_path;

struct CliRun {
  int status = -1;
  std::string out, err;
};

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

std::string write(const std::string& name, const std::string& text) { return dyra::testing::write_scratch(name, text); }

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace
