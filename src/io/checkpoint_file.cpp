#include "dyra/io/checkpoint_file.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "dyra/io/csv.hpp"
#include "dyra/io/input_error.hpp"
#include "dyra/io/input_file.hpp"

namespace dyra {

CheckpointRows read_checkpoint_rows(const std::string& path, const std::string& kind, const std::string& run,
                                    const std::string& signature, const std::string& columns) {
  return parse_checkpoint_rows(read_input_file(path, fmt::format("partial {} file", kind)), path, kind, run, signature,
                               columns);
}

CheckpointRows parse_checkpoint_rows(const std::string& text, const std::string& path, const std::string& kind,
                                     const std::string& run, const std::string& signature, const std::string& columns) {
  check_lf_line_endings(text, path);
  CheckpointRows c;
  std::size_t at = 0;
  auto next_line = [&](std::string* line) {
    const std::size_t end = text.find('\n', at);
    if (end == std::string::npos) return false;  // a torn last line (no newline) is not a line
    *line = text.substr(at, end - at);
    at = end + 1;
    return true;
  };
  std::string line;
  if (!next_line(&line) || line.rfind(fmt::format("# dyra {} partial", kind), 0) != 0)
    throw ConfigError(fmt::format("{}: not a dyra {} partial file; expected its signature line", path, kind));
  if (line != signature)
    throw ConfigError(fmt::format("{}: written for another {} run ({}), not this one ({}); delete it to start over",
                                  path, run, printable(line.substr(2)), signature.substr(2)));
  if (!next_line(&line) || line + "\n" != columns)
    throw ConfigError(fmt::format("{}: its column line is not {}'s; delete it to start over", path, kind));
  c.header_bytes = at;
  while (next_line(&line)) {
    c.rows.push_back(line);
    c.ends.push_back(at);
  }
  return c;
}

std::unique_ptr<SweepCsvAppender> open_checkpoint(const std::string& path, const std::string& run,
                                                  const std::string& signature, const std::string& columns, bool resume,
                                                  const std::function<std::size_t()>& read) {
  std::unique_ptr<SweepCsvAppender> appender;
  if (std::filesystem::exists(path)) {
    if (!resume)
      throw ConfigError(
          fmt::format("{}: an interrupted {}'s checkpoint; pass --resume to continue it, or delete the file to "
                      "start over",
                      path, run));
    appender = std::make_unique<SweepCsvAppender>(path);  // the lock first: never read or cut a file another run writes
    appender->truncate(read());                           // drop a row torn by a kill
  } else {
    if (!write_new_file_atomically(path, signature + "\n" + columns))
      throw ConfigError(fmt::format("{}: another run created it a moment ago; wait for it or use --resume", path));
    appender = std::make_unique<SweepCsvAppender>(path);
  }
  return appender;
}

}  // namespace dyra
