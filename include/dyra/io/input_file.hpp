#pragma once
// Reading and writing users' files safely: inputs must be regular files of bounded size; outputs never
// replace an existing file unless asked, and never one of the command's own inputs.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace dyra {

inline constexpr std::uintmax_t kMaxInputBytes = 64u << 20;  // 64 MiB

// The whole content of `path`. Throws ConfigError naming `what` and the path when it is missing, not
// a regular file (a directory, a FIFO, a device) or larger than kMaxInputBytes.
std::string read_input_file(const std::string& path, const std::string& what);

// read_input_file for a text format (configs, models, Delta, Q and study files): a NUL byte is an
// error naming its line, since the C-string parsers underneath would stop there without a word.
std::string read_text_file(const std::string& path, const std::string& what);

// A ConfigError naming `path` and the line when a line of `text` ends in CR LF: dyra's CSV files and
// checkpoints are written with LF, and a file converted to Windows line endings would otherwise
// fail a comparison with an invisible character in its message.
void check_lf_line_endings(const std::string& text, const std::string& path);

// `text` with control characters escaped (\n, \t, \xHH), for quoting user input in a message.
std::string printable(std::string_view text);

// The first control character (newline, tab, ...) in `text`, or -1. Names and paths go into CSV and
// config header lines, where a newline could forge a line: they must be one line of text.
int first_control_character(std::string_view text);

// FNV-1a 64 of `text`, as 16 hex digits (recorded in outputs).
std::string fnv1a_hex(const std::string& text);

// Checks, before anything is computed, that `path` may be written by option `option`: its directory
// exists and is writable; it is not a directory, nor one of `inputs` (the same file, even with
// --force); and it does not exist unless `force`. Throws ConfigError saying which.
void check_output_path(const std::string& option, const std::string& path, bool force,
                       const std::vector<std::string>& inputs);

// The files read through read_input_file so far in this process: every file a command reads,
// however it is reached (the URDF an overlay names, the AID estimate inside a design file).
std::vector<std::string> files_read();

// One output of a command: the option that names it and its path (empty: not asked for).
struct OutputPath {
  std::string option, path;
};

// check_output_path for every output against `inputs` and every file read so far, and no two
// outputs on one file (the second would silently replace the first). Before anything is computed.
void check_output_paths(const std::vector<OutputPath>& outputs, bool force, const std::vector<std::string>& inputs);

// Once the command's inputs are loaded (and before anything is computed or written): no output is
// a file read on the way, however it was reached.
void check_outputs_not_read(const std::vector<OutputPath>& outputs);

}  // namespace dyra
