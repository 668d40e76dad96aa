#pragma once
// The tidy sweep CSV: '#' header lines that record the config (and its hash), seed, version and
// date, one column line, then one row per grid point, appended and flushed as points finish.

#include <string>
#include <vector>

#include "dyra/io/config.hpp"
#include "dyra/search/sweep.hpp"

namespace dyra {

// Header lines and the column line: point, the axis columns, samples, gamma_hat, unstable, q_bound,
// peak_frequency, worst_index, [gamma_lower, destabilizing with sweep.refine], [gamma_upper with
// sweep.certify], seconds.
std::string sweep_csv_header(const Config& config);
std::string sweep_csv_columns(const Config& config);
std::string sweep_csv_row(const SweepPointResult& result);

struct SweepCsvState {
  std::vector<bool> done;       // per grid point
  std::size_t valid_bytes = 0;  // the file up to the last complete, well-formed row
  std::size_t rows = 0;
};

// Reads an existing sweep CSV for --resume. Throws ConfigError when it was written for another
// config (hash), another grid (columns or point coordinates) or is not a dyra sweep file. A trailing
// partial row (a run killed mid-write) is reported through valid_bytes, not as an error.
SweepCsvState read_sweep_csv(const std::string& path, const Config& config);
// The same from text in memory; `origin` names it in messages.
SweepCsvState parse_sweep_csv(const std::string& text, const std::string& origin, const Config& config);

// Appends rows durably: each row is one write() of a whole line, followed by fsync. Holds an
// exclusive flock on the file from construction on: open it before reading the file to resume it.
class SweepCsvAppender {
 public:
  explicit SweepCsvAppender(const std::string& path);
  ~SweepCsvAppender();
  SweepCsvAppender(const SweepCsvAppender&) = delete;
  SweepCsvAppender& operator=(const SweepCsvAppender&) = delete;
  void append(const std::string& line);
  // Cuts the file to `bytes` (a torn last row), under the lock this appender holds.
  void truncate(std::size_t bytes);

 private:
  std::string path_;
  int fd_ = -1;
};

// One sweep CSV, parsed for plotting.
struct SweepTable {
  std::string title;  // from the header: config name and path
  std::vector<std::string> axis_names;
  std::vector<bool> axis_log;
  std::vector<std::vector<double>> coordinates;  // per row
  std::vector<double> gamma_hat;                 // +inf when unstable
  // With refinement only (else empty): the refined lower bound, and whether a destabilizing Delta
  // was found.
  std::vector<double> gamma_lower;
  std::vector<bool> destabilizing;
  std::vector<double> gamma_upper;  // with certification only (+inf: no certificate)
};
// Throws ConfigError naming the line when a row other than a torn final one is damaged.
SweepTable read_sweep_table(const std::string& path);
SweepTable parse_sweep_table(const std::string& text, const std::string& origin);

}  // namespace dyra
