#include "dyra/io/csv.hpp"

#include <fcntl.h>
#include <fmt/chrono.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace dyra {

namespace {
// Writes and flushes `content` to a temporary file beside `path`; returns its name.
std::string write_temporary(const std::string& path, const std::string& content) {
  const std::string temporary = fmt::format("{}.tmp.{}", path, static_cast<long>(::getpid()));
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw std::runtime_error(fmt::format(
        "{}: cannot write the output file ({}); expected an existing, writable directory", path, std::strerror(errno)));
  }
  std::size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      ::unlink(temporary.c_str());
      throw std::runtime_error(fmt::format("{}: write failed ({})", path, std::strerror(err)));
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    ::unlink(temporary.c_str());
    throw std::runtime_error(fmt::format("{}: flushing the output failed ({})", path, std::strerror(errno)));
  }
  return temporary;
}
}  // namespace

void write_file_atomically(const std::string& path, const std::string& content) {
  const std::string temporary = write_temporary(path, content);
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(temporary.c_str());
    throw std::runtime_error(fmt::format("{}: rename failed ({})", path, std::strerror(err)));
  }
}

bool write_new_file_atomically(const std::string& path, const std::string& content) {
  const std::string temporary = write_temporary(path, content);
  const int linked = ::link(temporary.c_str(), path.c_str());
  const int err = errno;
  ::unlink(temporary.c_str());
  if (linked == 0) return true;
  if (err == EEXIST) return false;
  throw std::runtime_error(fmt::format("{}: creating the output failed ({})", path, std::strerror(err)));
}

std::string format_number(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return fmt::format("{}", value);
}

bool parse_number(std::string_view text, double* value) {
  if (text == "inf") return *value = std::numeric_limits<double>::infinity(), true;
  if (text == "-inf") return *value = -std::numeric_limits<double>::infinity(), true;
  if (text == "nan") return *value = std::numeric_limits<double>::quiet_NaN(), true;
  if (text.empty() || std::isspace(static_cast<unsigned char>(text.front()))) return false;
  const std::string copy(text);  // strtod needs the terminating NUL; an embedded one fails the end check
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(copy.c_str(), &end);
  if (end != copy.c_str() + copy.size()) return false;
  if (std::isnan(v) || std::isinf(v)) return false;  // "nan(...)", "infinity", 1e400: not written by dyra
  if (errno == ERANGE && std::abs(v) > std::numeric_limits<double>::min()) return false;
  *value = v;  // ERANGE below DBL_MIN is an underflow to a subnormal or zero, a number all the same
  return true;
}

std::vector<std::string> split_text(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (start <= text.size() && !text.empty()) {
    const std::size_t end = text.find(separator, start);
    parts.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return parts;
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char ch : text) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return out + "\"";
}

std::string utc_timestamp() {
  const auto now = std::chrono::system_clock::now();
  return fmt::format("{:%Y-%m-%dT%H:%M:%SZ}", fmt::gmtime(std::chrono::system_clock::to_time_t(now)));
}

}  // namespace dyra
