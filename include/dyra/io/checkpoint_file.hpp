#pragma once
// The checkpoint of a run in progress (a qstudy's or a design's OUT.partial): a signature line that
// says what the rows were computed for, a column line, then rows appended one whole line per write,
// each fsync'ed. Opening one to resume takes its lock before reading it; a torn last row is cut.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "dyra/io/sweep_csv.hpp"

namespace dyra {

struct CheckpointRows {
  std::vector<std::string> rows;  // complete lines after the column line, without their newline
  std::vector<std::size_t> ends;  // the byte offset after each row
  std::size_t header_bytes = 0;   // the signature and column lines
};
// The file's line number (1-based) of row i.
inline std::size_t checkpoint_line(const CheckpointRows&, std::size_t i) { return i + 3; }

// Reads `path`, a checkpoint of `kind` ("qstudy", "design") whose runs are called `run` ("study",
// "design"). Throws ConfigError when it is not such a file, its signature is not `signature` or its
// column line is not `columns` (with its newline).
CheckpointRows read_checkpoint_rows(const std::string& path, const std::string& kind, const std::string& run,
                                    const std::string& signature, const std::string& columns);
// The same from text in memory; `origin` names it in messages.
CheckpointRows parse_checkpoint_rows(const std::string& text, const std::string& origin, const std::string& kind,
                                     const std::string& run, const std::string& signature, const std::string& columns);

// The appender of checkpoint `path` of a `run` ("study", "design"). Absent: creates it, complete with `signature` and
// `columns`, at once. Present: an error unless `resume`; then takes the lock, calls `read` (which returns the bytes to
// keep: all its complete rows; it throws for any it cannot accept, and the file stays as it is) and cuts
// what is left after them, a row torn by a kill.
std::unique_ptr<SweepCsvAppender> open_checkpoint(const std::string& path, const std::string& run,
                                                  const std::string& signature, const std::string& columns, bool resume,
                                                  const std::function<std::size_t()>& read);

}  // namespace dyra
