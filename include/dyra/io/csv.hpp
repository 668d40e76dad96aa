#pragma once
// Output files: atomic writes and number formatting shared by CSV and JSON outputs.

#include <string>
#include <string_view>
#include <vector>

namespace dyra {

// Writes `content` to a temporary file beside `path`, flushes it to disk and renames it over
// `path`, so readers see the old file or the new one, never half of one.
// Throws std::runtime_error naming the path when the directory is missing or unwritable.
void write_file_atomically(const std::string& path, const std::string& content);

// Like write_file_atomically, but never replaces a file: the complete temporary file is linked to
// `path` only if nothing is there (link(2) is atomic). Returns false, writing nothing, when `path`
// exists, even if it appeared a moment ago through another process.
bool write_new_file_atomically(const std::string& path, const std::string& content);

// Shortest text that reads back to the same double; "inf", "-inf" and "nan" for the others.
std::string format_number(double value);

// Reads what format_number writes, and any decimal number: the whole of `text` (no blanks, no
// trailing characters, no NUL), "inf", "-inf", "nan"; subnormals such as 1e-310 are numbers, a value
// beyond the double range (1e400) is not. Returns false when `text` is not such a number.
bool parse_number(std::string_view text, double* value);

// The pieces of `text` between separators ("a,,b" gives "a", "", "b"; "" gives none).
std::vector<std::string> split_text(const std::string& text, char separator);

// `text` as one CSV field: as it is, or in double quotes (with "" for a quote) when it holds a comma,
// a quote or a line break (RFC 4180).
std::string csv_field(const std::string& text);

// ISO 8601 UTC time of now, for output headers.
std::string utc_timestamp();

}  // namespace dyra
