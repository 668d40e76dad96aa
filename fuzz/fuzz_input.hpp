#pragma once
// Shared by the fuzz targets: the documented failure of every reader is a ConfigError or
// std::invalid_argument with a message (exit 2 in the CLI). Anything else escaping a reader (another
// exception type, a crash, a leak, undefined behaviour, a hang) is a finding.

#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "dyra/io/config.hpp"

namespace dyra::fuzz {

inline std::string text_of(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// Runs `read`; a clear error is an expected outcome, and its message must not be empty.
template <typename Read>
void expect_clear_outcome(Read&& read) {
  try {
    read();
  } catch (const ConfigError& e) {
    if (std::string(e.what()).empty()) std::terminate();
  } catch (const std::invalid_argument& e) {
    if (std::string(e.what()).empty()) std::terminate();
  }
}

}  // namespace dyra::fuzz
