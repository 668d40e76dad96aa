#pragma once
// Network Q files (TOML): a nonlinear Youla parameter with its L2 gain bound recorded
// (network_parameter.hpp). Q maps r (5n entries: r_fb the first 2n, r_ff the last 3n) to s (n):
//
//   [network]
//   inputs = "feedback"   # or "all": the filter's B has 2n (5n) columns
//   gain_bound = 12.5     # gamma_Q as designed; on load the weights' own bound must not exceed it
//   [network.filter]      # x' = A x + B r, z = C x: stable, strictly proper
//   A = [[...], ...]
//   B = [[...], ...]
//   C = [[...], ...]
//   [network.layer1]      # layer1, layer2, ...: y = activation(W x + b); the last has n rows
//   W = [[...], ...]
//   b = [...]             # default 0
//   activation = "tanh"   # tanh, relu or identity
//
// Every error is a ConfigError naming the file, the key and what was expected (exit 2 in the CLI).

#include <string>

#include "dyra/core/dual_youla.hpp"
#include "dyra/core/network_parameter.hpp"

namespace dyra {

struct NetworkFile {
  NetworkParameter q;           // the filter's B with all 5n columns (zeros for "feedback")
  NetworkGainBound bound;       // computed from the weights on load
  double recorded_bound = 0.0;  // gain_bound: >= bound.gain (checked)
  std::string path, hash;
};

// True when `text` has a [network] table (a network Q file rather than a linear [q] one).
bool is_network_file_text(const std::string& text, const std::string& origin);

// Reads and validates a network Q file for `model` (sizes, finite, the filter stable and strictly
// proper) and checks its recorded bound: weights whose bound exceeds gain_bound (relative 1e-12) are
// an error, since everything certified from the file rests on that number.
NetworkFile parse_network_file(const std::string& text, const std::string& origin, const DualYoulaModel& model);
NetworkFile load_network_file(const std::string& path, const DualYoulaModel& model);

// The file text of `q` (17 significant digits) with gain_bound = `recorded`; `comment` lines first.
// Written with inputs = "feedback" when the filter ignores r_ff.
std::string network_file_text(const NetworkParameter& q, double recorded, int dof, const std::string& comment);

}  // namespace dyra
