#pragma once
// Field descriptions: a result struct lists its fields once (name, member, role), and JSON output,
// MPI packing, merging and equality are all driven by that list (FieldTable<S>::fields).

#include <cmath>
#include <string_view>
#include <tuple>
#include <type_traits>

namespace dyra {

// What a field takes part in. A field without kCompared is a work or timing statistic.
enum FieldRole : unsigned {
  kCompared = 1u,  // a result: equal runs (any thread or process count) have equal values
  kSummed = 2u,    // a counter over samples: parts of a run add up
  kPacked = 4u,    // sent between processes (the rest is rebuilt on the receiving side)
  kReported = 8u,  // written to the JSON report under its name
  kInlined = 16u,  // a described struct whose reported fields are written at this level, not nested
};

template <class S, class T>
struct Field {
  using Struct = S;
  using Type = T;
  std::string_view name;
  T S::*member;
  unsigned roles;
};

template <class S, class T>
constexpr Field<S, T> field(std::string_view name, T S::*member, unsigned roles) {
  return {name, member, roles};
}

// Specialized next to each described struct: static constexpr auto fields = std::make_tuple(...).
template <class S>
struct FieldTable;

template <class S, class F>
constexpr void for_each_field(F&& f) {
  std::apply([&](const auto&... each) { (f(each), ...); }, FieldTable<S>::fields);
}

template <class T>
concept DenseMatrix = requires(const T& m) {
  m.rows();
  m.cols();
  m.array();
};

template <class S>
std::string_view first_difference(const S& a, const S& b);

// NaN equals NaN here: an undefined peak frequency is the same result on both sides.
template <class T>
bool same_value(const T& a, const T& b) {
  if constexpr (std::is_floating_point_v<T>) {
    return a == b || (std::isnan(a) && std::isnan(b));
  } else if constexpr (DenseMatrix<T>) {
    return a.rows() == b.rows() && a.cols() == b.cols() && (a.size() == 0 || (a.array() == b.array()).all());
  } else if constexpr (requires { FieldTable<T>::fields; }) {
    return first_difference(a, b).empty();  // a nested described result: its compared fields
  } else {
    return a == b;
  }
}

// The first compared field in which a and b differ, or an empty view when they agree.
template <class S>
std::string_view first_difference(const S& a, const S& b) {
  std::string_view which;
  for_each_field<S>([&](const auto& f) {
    if (which.empty() && (f.roles & kCompared) && !same_value(a.*f.member, b.*f.member)) which = f.name;
  });
  return which;
}

// Sets every summed field of `total` to the sum over `parts`.
template <class S, class Range>
void sum_counters(const Range& parts, S& total) {
  for_each_field<S>([&](const auto& f) {
    if constexpr (std::is_arithmetic_v<typename std::decay_t<decltype(f)>::Type>) {
      if (!(f.roles & kSummed)) return;
      total.*f.member = 0;
      for (const S& part : parts) total.*f.member += part.*f.member;
    }
  });
}

}  // namespace dyra
