#pragma once
// Paths into the source tree, and scratch files: each test process writes into a directory of its
// own under the system's temporary directory, so tests running in parallel never share a file.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace dyra::testing {

inline std::string source_path(const std::string& relative) { return std::string(DYRA_SOURCE_DIR) + "/" + relative; }
inline std::string model_path(const std::string& name) { return source_path("models/" + name); }

inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("dyra_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

// Writes `text` byte for byte into the scratch file `name`; returns its path.
inline std::string write_scratch(const std::string& name, const std::string& text) {
  const auto path = scratch_dir() / name;
  std::ofstream(path, std::ios::binary) << text;
  return path.string();
}

}  // namespace dyra::testing
