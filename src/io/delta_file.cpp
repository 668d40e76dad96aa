#include "dyra/io/delta_file.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include "dyra/io/csv.hpp"
#include "dyra/io/input_error.hpp"
#include "dyra/io/input_file.hpp"

namespace dyra {

Matrix parse_delta_text(const std::string& text, const std::string& origin, const UncertaintyStructure& structure) {
  if (text.find('\0') != std::string::npos) throw ConfigError(fmt::format("{}: a NUL byte; expected text", origin));
  std::istringstream in(text);
  std::vector<std::vector<double>> rows;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    for (char& ch : line)
      if (ch == ',' || ch == ';' || ch == '\t' || ch == '\r') ch = ' ';
    std::istringstream fields(line);
    std::vector<double> row;
    std::string token;
    while (fields >> token) {
      double v = 0.0;
      if (!parse_number(token, &v) || !std::isfinite(v))
        throw ConfigError(fmt::format("{}:{}: '{}' is not a finite number", origin, line_number, printable(token)));
      row.push_back(v);
    }
    if (row.empty()) continue;
    if (static_cast<Index>(row.size()) != structure.cols()) {
      throw ConfigError(fmt::format("{}:{}: expected {} numbers per row (u 1..n, z_f, [q], selected q'), got {}",
                                    origin, line_number, structure.cols(), row.size()));
    }
    rows.push_back(std::move(row));
  }
  if (static_cast<Index>(rows.size()) != structure.rows()) {
    throw ConfigError(fmt::format("{}: expected {} rows (w_M 1..n, then w_Psi per selected joint), got {}", origin,
                                  structure.rows(), rows.size()));
  }
  Matrix delta(structure.rows(), structure.cols());
  for (Index i = 0; i < delta.rows(); ++i)
    for (Index j = 0; j < delta.cols(); ++j) delta(i, j) = rows[i][j];
  try {
    check_block_diagonal(structure, delta);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(fmt::format("{}: {}", origin, e.what()));
  }
  return delta;
}

Matrix read_delta_file(const std::string& path, const UncertaintyStructure& structure) {
  return parse_delta_text(read_text_file(path, "Delta file"), path, structure);
}

void write_delta_file(const std::string& path, ConstMatrixRef delta, const std::string& comment) {
  std::string text;
  std::istringstream lines(comment);
  std::string line;
  while (std::getline(lines, line)) text += "# " + line + "\n";
  for (Index i = 0; i < delta.rows(); ++i) {
    for (Index j = 0; j < delta.cols(); ++j) text += fmt::format("{}{:.17g}", j ? ", " : "", delta(i, j));
    text += "\n";
  }
  write_file_atomically(path, text);
}

}  // namespace dyra
