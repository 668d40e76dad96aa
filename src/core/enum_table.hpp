#pragma once
// The lookups behind every module's enum <-> name table (src/<module>/*_names.cpp): one table per
// enum, its names in order. Internal to dyra.

#include <fmt/format.h>

#include <cstddef>
#include <string>
#include <string_view>

namespace dyra::enum_table {

template <class E>
struct Named {
  E value;
  const char* name;
};

template <class E, std::size_t N>
const char* name_in(const Named<E> (&table)[N], E value) {
  for (const Named<E>& entry : table)
    if (entry.value == value) return entry.name;
  return "unknown";
}

template <class E, std::size_t N>
bool parse_in(const Named<E> (&table)[N], std::string_view text, E* out) {
  for (const Named<E>& entry : table)
    if (text == entry.name) {
      *out = entry.value;
      return true;
    }
  return false;
}

// "a", "b" or "c"
template <class E, std::size_t N>
std::string list_in(const Named<E> (&table)[N]) {
  std::string out;
  for (std::size_t i = 0; i < N; ++i) {
    if (i > 0) out += i + 1 == N ? " or " : ", ";
    out += fmt::format("\"{}\"", table[i].name);
  }
  return out;
}

}  // namespace dyra::enum_table
