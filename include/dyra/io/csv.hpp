#pragma once
// Output files: atomic writes and number formatting shared by CSV and JSON outputs.

#include <string>
#include <vector>

namespace dyra {

// Writes `content` to a temporary file beside `path`, flushes it to disk and renames it over
// `path`, so readers see the old file or the new one, never half of one.
// Throws std::runtime_error naming the path when the directory is missing or unwritable.
void write_file_atomically(const std::string& path, const std::string& content);

// Shortest text that reads back to the same double; "inf", "-inf" and "nan" for the others.
std::string format_number(double value);

// The pieces of `text` between separators ("a,,b" gives "a", "", "b"; "" gives none).
std::vector<std::string> split_text(const std::string& text, char separator);

// ISO 8601 UTC time of now, for output headers.
std::string utc_timestamp();

}  // namespace dyra
