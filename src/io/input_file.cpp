#include "dyra/io/input_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <system_error>

#include "dyra/io/input_error.hpp"

namespace dyra {

namespace fs = std::filesystem;

namespace {

// The files read so far in this process, for the output checks (a command's inputs, however reached).
struct FilesRead {
  std::mutex mutex;
  std::vector<std::string> paths;
};

FilesRead& files_read_record() {
  static FilesRead record;
  return record;
}

void record_read(const std::string& path) {
  FilesRead& r = files_read_record();
  const std::lock_guard<std::mutex> lock(r.mutex);
  if (std::find(r.paths.begin(), r.paths.end(), path) == r.paths.end()) r.paths.push_back(path);
}

}  // namespace

std::vector<std::string> files_read() {
  FilesRead& r = files_read_record();
  const std::lock_guard<std::mutex> lock(r.mutex);
  return r.paths;
}

std::string read_input_file(const std::string& path, const std::string& what) {
  record_read(path);
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) throw ConfigError(fmt::format("{}: cannot open the {}: no such file", path, what));
  if (!fs::is_regular_file(status))
    throw ConfigError(
        fmt::format("{}: the {} is not a regular file (a directory, FIFO or device); expected a file", path, what));
  // Non-blocking, and the type checked again on the open descriptor: a /proc file that waits for
  // data (/proc/kmsg) or a path swapped for a FIFO after the check must not hang the read.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw ConfigError(fmt::format("{}: cannot open the {}: {}", path, what, std::strerror(errno)));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))
    throw ConfigError(
        fmt::format("{}: the {} is not a regular file (a directory, FIFO or device); expected a file", path, what));
  if (static_cast<std::uintmax_t>(st.st_size) > kMaxInputBytes)
    throw ConfigError(
        fmt::format("{}: the {} has {} bytes; expected at most {}", path, what, st.st_size, kMaxInputBytes));
  // Read to the end, never past the limit (a /proc file reports size 0 whatever it holds).
  std::string text;
  char buffer[1 << 16];
  while (true) {
    const ssize_t got = ::read(fd, buffer, sizeof buffer);
    if (got == 0) break;
    if (got < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK)
        throw ConfigError(fmt::format(
            "{}: the {} has no end to read (it waits for more data, as /proc/kmsg does); expected a file", path, what));
      throw ConfigError(fmt::format("{}: cannot read the {}: {}", path, what, std::strerror(errno)));
    }
    if (text.size() + static_cast<std::size_t>(got) > kMaxInputBytes)
      throw ConfigError(
          fmt::format("{}: the {} has more than {} bytes; expected at most that", path, what, kMaxInputBytes));
    text.append(buffer, static_cast<std::size_t>(got));
  }
  return text;
}

std::string read_text_file(const std::string& path, const std::string& what) {
  std::string text = read_input_file(path, what);
  if (const std::size_t nul = text.find('\0'); nul != std::string::npos) {
    const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(nul), '\n');
    throw ConfigError(fmt::format("{}:{}: a NUL byte at offset {}; expected the {} as text", path, line, nul, what));
  }
  return text;
}

void check_lf_line_endings(const std::string& text, const std::string& path) {
  const std::size_t cr = text.find("\r\n");
  if (cr == std::string::npos) return;
  const std::size_t line = 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + cr, '\n'));
  throw ConfigError(
      fmt::format("{}: line {} ends in CR LF (Windows line endings); dyra writes and reads this file "
                  "with LF line endings: convert it back (e.g. dos2unix) and run again",
                  path, line));
}

std::string printable(std::string_view text) {
  std::string out;
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (ch == '\n')
      out += "\\n";
    else if (ch == '\t')
      out += "\\t";
    else if (c < 0x20 || c == 0x7f)
      out += fmt::format("\\x{:02x}", c);
    else
      out += ch;
  }
  return out;
}

int first_control_character(std::string_view text) {
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) return c;
  }
  return -1;
}

std::string fnv1a_hex(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

namespace {

// Whether two paths name one file: the same inode when the output exists, else the same canonical path.
bool same_file(const fs::path& a, const std::string& b) {
  std::error_code ec;
  return (fs::exists(a, ec) && fs::equivalent(a, b, ec)) || fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

}  // namespace

void check_output_path(const std::string& option, const std::string& path, bool force,
                       const std::vector<std::string>& inputs) {
  if (path.empty()) return;
  const fs::path p(path);
  const fs::path parent = p.parent_path();
  if (!parent.empty() && !fs::is_directory(parent))
    throw ConfigError(fmt::format("{} {}: directory '{}' does not exist", option, path, parent.string()));
  std::error_code ec;
  if (fs::is_directory(p, ec))
    throw ConfigError(
        fmt::format("{} {}: that is a directory; expected a file path (e.g. {}/NAME)", option, path, path));
  // Writes are atomic (a temporary beside the file, then a rename): the directory must be writable.
  const std::string dir = parent.empty() ? std::string(".") : parent.string();
  if (::access(dir.c_str(), W_OK) != 0)
    throw ConfigError(fmt::format("{} {}: directory '{}' is not writable", option, path, dir));
  for (const std::string& input : inputs) {
    if (!input.empty() && same_file(p, input))
      throw ConfigError(
          fmt::format("{} {}: that is an input of this command ({}); choose another output", option, path, input));
  }
  if (fs::exists(p, ec) && !force)
    throw ConfigError(
        fmt::format("{} {}: the file exists; pass --force to replace it, or choose another path", option, path));
}

void check_output_paths(const std::vector<OutputPath>& outputs, bool force, const std::vector<std::string>& inputs) {
  std::vector<std::string> all = inputs;
  for (const std::string& f : files_read()) all.push_back(f);
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    check_output_path(outputs[i].option, outputs[i].path, force, all);
    if (outputs[i].path.empty()) continue;
    for (std::size_t j = 0; j < i; ++j)
      if (!outputs[j].path.empty() && same_file(outputs[i].path, outputs[j].path))
        throw ConfigError(fmt::format("{} {}: the same file as {}; give each output its own path", outputs[i].option,
                                      outputs[i].path, outputs[j].option));
  }
}

void check_outputs_not_read(const std::vector<OutputPath>& outputs) {
  for (const OutputPath& o : outputs) {
    if (o.path.empty()) continue;
    for (const std::string& input : files_read()) {
      if (same_file(o.path, input))
        throw ConfigError(
            fmt::format("{} {}: that is an input of this command ({}, read through another file); "
                        "choose another output",
                        o.option, o.path, input));
    }
  }
}

}  // namespace dyra
