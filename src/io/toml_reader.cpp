#include "dyra/io/toml_reader.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <cmath>
#include <functional>
#include <sstream>

#include "dyra/io/input_error.hpp"

namespace dyra {

struct TomlReader::Impl {
  toml::table root;
  const toml::node* find(const std::string& key) const { return root.at_path(key).node(); }
};

TomlReader::TomlReader(const std::string& text, std::string origin)
    : origin_(std::move(origin)), impl_(std::make_unique<Impl>()) {
  try {
    impl_->root = toml::parse(text, origin_);
  } catch (const toml::parse_error& e) {
    throw ConfigError(fmt::format("{}: TOML syntax error at line {}, column {}: {}", origin_, e.source().begin.line,
                                  e.source().begin.column, e.description()));
  }
}

TomlReader::~TomlReader() = default;

bool TomlReader::has(const std::string& key) const { return impl_->find(key) != nullptr; }

bool TomlReader::is_string(const std::string& key) const {
  const toml::node* node = impl_->find(key);
  return node && node->is_string();
}

std::string TomlReader::describe(const std::string& key) const {
  const toml::node* node = impl_->find(key);
  if (!node) return "";
  std::ostringstream out;
  if (auto* s = node->as_string())
    out << '"' << s->get() << '"';
  else if (node->is_table())
    out << "a table";
  else
    node->visit([&](auto&& n) { out << n; });
  std::string text = out.str();
  if (text.size() > 80) text = text.substr(0, 77) + "...";
  return " = " + text;
}

void TomlReader::fail(const std::string& key, const std::string& expected) const {
  throw ConfigError(fmt::format("{}: key '{}'{}: expected {}", origin_, key, describe(key), expected));
}

double TomlReader::number(const std::string& key, std::optional<double> fallback) const {
  const toml::node* node = impl_->find(key);
  if (!node) {
    if (fallback) return *fallback;
    fail(key, "a number (required)");
  }
  auto v = node->value<double>();
  if (!node->is_number() || !v || !std::isfinite(*v)) fail(key, "a finite number");
  return *v;
}

std::int64_t TomlReader::integer(const std::string& key, std::optional<std::int64_t> fallback) const {
  const toml::node* node = impl_->find(key);
  if (!node) {
    if (fallback) return *fallback;
    fail(key, "an integer (required)");
  }
  if (auto* i = node->as_integer()) return i->get();
  fail(key, "an integer");
}

std::string TomlReader::string(const std::string& key, std::optional<std::string> fallback) const {
  const toml::node* node = impl_->find(key);
  if (!node) {
    if (fallback) return *fallback;
    fail(key, "a string (required)");
  }
  if (auto* s = node->as_string()) return s->get();
  fail(key, "a string");
}

std::vector<std::string> TomlReader::strings(const std::string& key) const {
  const toml::node* node = impl_->find(key);
  if (!node) fail(key, "a list of strings (required)");
  auto* arr = node->as_array();
  if (!arr) fail(key, "a list of strings");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    auto* s = arr->get(i)->as_string();
    if (!s) fail(key, fmt::format("a list of strings; entry {} is not", i + 1));
    out.push_back(s->get());
  }
  return out;
}

bool TomlReader::boolean(const std::string& key, std::optional<bool> fallback) const {
  const toml::node* node = impl_->find(key);
  if (!node) {
    if (fallback) return *fallback;
    fail(key, "true or false (required)");
  }
  if (auto* b = node->as_boolean()) return b->get();
  fail(key, "true or false");
}

Vector TomlReader::numbers(const std::string& key, Index size) const {
  const toml::node* node = impl_->find(key);
  const std::string what = size >= 0 ? fmt::format("a list of {} finite numbers", size) : "a list of finite numbers";
  if (!node) fail(key, what + " (required)");
  auto* arr = node->as_array();
  if (!arr || (size >= 0 && static_cast<Index>(arr->size()) != size)) fail(key, what);
  Vector v(static_cast<Index>(arr->size()));
  for (Index i = 0; i < v.size(); ++i) {
    const toml::node& e = *arr->get(static_cast<std::size_t>(i));
    auto x = e.value<double>();
    if (!e.is_number() || !x || !std::isfinite(*x)) fail(key, what + fmt::format("; entry {} is not", i + 1));
    v(i) = *x;
  }
  return v;
}

Matrix TomlReader::matrix(const std::string& key, Index rows, Index cols) const {
  const toml::node* node = impl_->find(key);
  const std::string shape =
      rows >= 0 && cols >= 0 ? fmt::format("a {}x{} matrix as a list of {} rows of {} numbers", rows, cols, rows, cols)
                             : std::string("a matrix as a list of rows of numbers");
  if (!node) fail(key, shape + " (required)");
  auto* arr = node->as_array();
  if (!arr) fail(key, shape);
  const Index r = static_cast<Index>(arr->size());
  if (rows >= 0 && r != rows) fail(key, shape + fmt::format(", got {} rows", r));
  Index c = cols;
  if (r > 0) {
    auto* first = arr->get(0)->as_array();
    if (!first) fail(key, shape + ", row 1 is not a list");
    if (c < 0) c = static_cast<Index>(first->size());
  }
  if (c < 0) c = 0;
  Matrix m(r, c);
  for (Index i = 0; i < r; ++i) {
    auto* row = arr->get(static_cast<std::size_t>(i))->as_array();
    if (!row || static_cast<Index>(row->size()) != c)
      fail(key, shape + fmt::format(", row {} has {} entries, not {}", i + 1, row ? row->size() : 0, c));
    for (Index j = 0; j < c; ++j) {
      const toml::node& e = *row->get(static_cast<std::size_t>(j));
      auto x = e.value<double>();
      if (!e.is_number() || !x || !std::isfinite(*x))
        fail(key, shape + fmt::format(", entry ({}, {}) is not a finite number", i + 1, j + 1));
      m(i, j) = *x;
    }
  }
  return m;
}

void TomlReader::check_keys(const std::set<std::string>& allowed) const {
  // Tables are walked down to the keys `allowed` names (a table named whole is taken as it is).
  const std::function<void(const toml::table&, const std::string&)> check = [&](const toml::table& table,
                                                                                const std::string& prefix) {
    for (auto&& [key, node] : table) {
      const std::string full = prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
      if (allowed.count(full)) continue;
      if (auto* sub = node.as_table()) {
        check(*sub, full);
        continue;
      }
      if (prefix.empty()) throw ConfigError(fmt::format("{}: unknown key '{}'", origin_, full));
      std::vector<std::string> options;
      for (const std::string& a : allowed)
        if (a.rfind(prefix + ".", 0) == 0 && a.find('.', prefix.size() + 1) == std::string::npos) options.push_back(a);
      throw ConfigError(fmt::format(
          "{}: unknown key '{}'; expected one of {}", origin_, full,
          options.empty() ? std::string("(no keys in this table)") : fmt::format("{}", fmt::join(options, ", "))));
    }
  };
  check(impl_->root, "");
}

}  // namespace dyra
