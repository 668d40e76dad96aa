#pragma once
// The one error type of dyra's inputs (configs, robot, Delta, Q, study and estimate files, flags).

#include <stdexcept>

namespace dyra {

// A bad file, key or value. The message names the file, the key, the value and what was expected;
// the CLI prints it and exits with status 2, the Python module raises dyra.ConfigError.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace dyra
