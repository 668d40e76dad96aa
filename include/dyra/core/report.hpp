#pragma once
// A result as the front ends report it: the walk over a described struct's reported fields
// (FieldTable, kReported, kInlined), once, into a small tree that the CLI writes as JSON and the
// Python module converts to a dict. Numbers keep inf and NaN here; each front end says how it
// spells them.

#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "dyra/core/fields.hpp"
#include "dyra/core/fwd.hpp"

namespace dyra {

struct ReportValue {
  enum class Kind { kNull, kBool, kInteger, kUnsigned, kNumber, kString, kList, kObject, kMatrix };
  Kind kind = Kind::kNull;
  bool boolean = false;
  std::int64_t integer = 0;
  std::uint64_t unsigned_integer = 0;
  double number = 0.0;
  std::string text;
  std::vector<std::string> keys;   // kObject: keys[k] names items[k], in the walk's order
  std::vector<ReportValue> items;  // kList, kObject
  Matrix matrix;                   // kMatrix

  static ReportValue object() {
    ReportValue v;
    v.kind = Kind::kObject;
    return v;
  }
  static ReportValue list() {
    ReportValue v;
    v.kind = Kind::kList;
    return v;
  }
  // kObject: sets `key` (replacing an earlier value under it, in its place).
  void set(std::string_view key, ReportValue value) {
    for (std::size_t k = 0; k < keys.size(); ++k)
      if (keys[k] == key) {
        items[k] = std::move(value);
        return;
      }
    keys.emplace_back(key);
    items.push_back(std::move(value));
  }
  // kObject: every entry of another object, set in order.
  void merge(const ReportValue& other) {
    for (std::size_t k = 0; k < other.keys.size(); ++k) set(other.keys[k], other.items[k]);
  }
};

template <class S>
void add_reported_fields(ReportValue& into, const S& s);

// One value: numbers, integers, flags, strings, enums by name (to_string, found by ADL), vectors as
// lists, matrices, described structs as objects, ranges as lists.
template <class T>
ReportValue report_value(const T& value) {
  ReportValue v;
  using K = ReportValue::Kind;
  if constexpr (std::is_same_v<T, bool>) {
    v.kind = K::kBool;
    v.boolean = value;
  } else if constexpr (std::is_floating_point_v<T>) {
    v.kind = K::kNumber;
    v.number = static_cast<double>(value);
  } else if constexpr (std::is_integral_v<T> && std::is_signed_v<T>) {
    v.kind = K::kInteger;
    v.integer = value;
  } else if constexpr (std::is_integral_v<T>) {
    v.kind = K::kUnsigned;
    v.unsigned_integer = value;
  } else if constexpr (std::is_enum_v<T>) {
    v.kind = K::kString;
    v.text = to_string(value);
  } else if constexpr (std::is_convertible_v<T, std::string_view>) {
    v.kind = K::kString;
    v.text = std::string(std::string_view(value));
  } else if constexpr (std::is_same_v<T, Vector>) {
    v.kind = K::kList;
    for (Index i = 0; i < value.size(); ++i) v.items.push_back(report_value(value(i)));
  } else if constexpr (std::is_same_v<T, Matrix>) {
    v.kind = K::kMatrix;
    v.matrix = value;
  } else if constexpr (requires { FieldTable<T>::fields; }) {
    v = ReportValue::object();
    add_reported_fields(v, value);
  } else {
    static_assert(
        requires {
          value.begin();
          value.end();
        },
        "report_value: a field of a type the report cannot spell");
    v.kind = K::kList;
    for (const auto& each : value) v.items.push_back(report_value(each));
  }
  return v;
}

// Every reported field of `s` under its name; an inlined struct's fields at this level.
template <class S>
void add_reported_fields(ReportValue& into, const S& s) {
  for_each_field<S>([&](const auto& f) {
    using T = typename std::decay_t<decltype(f)>::Type;
    if (!(f.roles & kReported)) return;
    if constexpr (requires { FieldTable<T>::fields; }) {
      if (f.roles & kInlined) {
        add_reported_fields(into, s.*f.member);
        return;
      }
    }
    into.set(f.name, report_value(s.*f.member));
  });
}

template <class S>
ReportValue report_of(const S& s) {
  ReportValue v = ReportValue::object();
  add_reported_fields(v, s);
  return v;
}

}  // namespace dyra
