#include "dyra/io/table_csv.hpp"

#include <fmt/format.h>

#include "dyra/core/version.hpp"
#include "dyra/io/csv.hpp"

namespace dyra {

std::string table_csv(const std::vector<TableEntry>& entries, const std::string& timestamp) {
  const bool bracket = !entries.empty() && entries.front().bracketed;
  std::string csv = fmt::format("# dyra {} table, written {}\n", version(), timestamp);
  std::string rows;
  for (const TableEntry& e : entries) {
    const MonteCarloSummary& s = e.monte_carlo;
    csv += fmt::format("# config {} hash {} seed {} samples {} p {} delta {}\n", e.config.path, e.config.hash,
                       s.options.seed, s.samples, s.options.p, s.options.delta);
    std::string flat = e.config.canonical;
    for (char& ch : flat)
      if (ch == '\n') ch = ' ';
    csv += fmt::format("#   {}\n", flat);
    rows +=
        fmt::format("{},{},{},{},{},{},{},{},{},{},{}", csv_field(config_label(e.config)),
                    format_number(s.bounds.alpha_M()), format_number(s.bounds.alpha_Psi()), format_number(s.gamma_hat),
                    s.samples, s.unstable, format_number(s.q_bound), format_number(s.peak_frequency), s.worst_index,
                    s.options.seed, fmt::format("{:.3f}", e.seconds));
    if (bracket)
      rows += fmt::format(",{},{},{}", format_number(e.bracket.gamma_lower), format_number(e.bracket.gamma_upper),
                          format_number(e.bracket.q_bound_certified));
    rows += "\n";
  }
  csv += "controller,alpha_M,alpha_Psi,gamma_hat,samples,unstable,q_bound,peak_frequency,worst_index,seed,seconds";
  csv += bracket ? ",gamma_lower,gamma_upper,q_bound_certified\n" : "\n";
  return csv + rows;
}

}  // namespace dyra
