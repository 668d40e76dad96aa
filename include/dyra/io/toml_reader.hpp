#pragma once
// Typed reads from a parsed TOML table with errors that name the file, the key, the value and what
// was expected (ConfigError), for the small input files (Q files, study configs).

#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "dyra/core/fwd.hpp"

namespace dyra {

class TomlReader {
 public:
  // Parses `text`; a syntax error becomes a ConfigError naming `origin`, line and column.
  TomlReader(const std::string& text, std::string origin);
  ~TomlReader();
  TomlReader(const TomlReader&) = delete;
  TomlReader& operator=(const TomlReader&) = delete;

  const std::string& origin() const { return origin_; }
  bool has(const std::string& key) const;
  bool is_string(const std::string& key) const;  // present and a TOML string

  [[noreturn]] void fail(const std::string& key, const std::string& expected) const;

  double number(const std::string& key, std::optional<double> fallback = std::nullopt) const;
  std::int64_t integer(const std::string& key, std::optional<std::int64_t> fallback = std::nullopt) const;
  std::string string(const std::string& key, std::optional<std::string> fallback = std::nullopt) const;
  bool boolean(const std::string& key, std::optional<bool> fallback = std::nullopt) const;
  std::vector<std::string> strings(const std::string& key) const;
  // A list of finite numbers; `size` >= 0 requires that many.
  Vector numbers(const std::string& key, Index size = -1) const;
  // A matrix as a list of rows of finite numbers (an empty list is 0 x 0); `rows`, `cols` >= 0 require them.
  Matrix matrix(const std::string& key, Index rows = -1, Index cols = -1) const;
  // Every key is one of `allowed` ("table.key" or a table name for a whole table).
  void check_keys(const std::set<std::string>& allowed) const;

 private:
  std::string describe(const std::string& key) const;

  struct Impl;
  std::string origin_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dyra
