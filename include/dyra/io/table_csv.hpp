#pragma once
// dyra table's tidy CSV: one row per config (Algorithm 1, and with the bracket gamma_lower,
// gamma_upper and the certified ||Q|| bound), each config's path, hash, sampling and resolved text
// in the header.

#include <string>
#include <vector>

#include "dyra/core/montecarlo.hpp"
#include "dyra/io/config.hpp"
#include "dyra/search/bracket.hpp"

namespace dyra {

struct TableEntry {
  Config config;
  MonteCarloSummary monte_carlo;  // the bracket's own with `bracketed`
  bool bracketed = false;
  BracketSummary bracket;
  double seconds = 0.0;
};

// The whole file; every entry bracketed or none. `timestamp` goes into the first header line.
std::string table_csv(const std::vector<TableEntry>& entries, const std::string& timestamp);

}  // namespace dyra
