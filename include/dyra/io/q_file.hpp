#pragma once
// Youla parameter files (TOML). Q maps r (5n entries: r_fb = the first 2n, r_ff = the last 3n) to s (n):
//
//   [q]
//   ts = 0.005            # optional: a discrete-time Q at this sampling time (s); absent: continuous
//   inputs = "all"        # or "feedback": B and D have 2n columns (r_fb only), Q_ff = 0
//   A = [[...], ...]      # nq x nq; omit (or []) for a static Q
//   B = [[...], ...]      # nq x 5n (2n for "feedback")
//   C = [[...], ...]      # n x nq
//   D = [[...], ...]      # n x 5n (2n); default 0
//
// Every error is a ConfigError naming the file and what was expected (exit 2 in the CLI).

#include <string>

#include "dyra/core/dual_youla.hpp"
#include "dyra/core/youla_controller.hpp"

namespace dyra {

struct QFile {
  YoulaParameter q;
  std::string path, hash;
};

// Reads and validates (sizes for `model`, finite, stable) a Q file.
QFile load_q_file(const std::string& path, const DualYoulaModel& model);
QFile parse_q_file(const std::string& text, const std::string& origin, const DualYoulaModel& model);

// The file text of `q` (17 significant digits: it reads back bit for bit); `comment` lines go first.
// Written with inputs = "feedback" when Q_ff = 0.
std::string q_file_text(const YoulaParameter& q, int dof, const std::string& comment);

// A matrix as a TOML list of rows, 17 significant digits (reads back bit for bit).
std::string toml_matrix_text(const Matrix& m);

}  // namespace dyra
