#pragma once
// The byte form of a described result (fields.hpp): every kPacked field, one 64-bit word per scalar
// (doubles by their bits, so a result crosses processes bit-exact) and a length before each list or
// matrix. A nested struct with its own FieldTable packs its packed fields in place.

#include <bit>
#include <cstdint>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include "dyra/core/fields.hpp"
#include "dyra/core/fwd.hpp"

namespace dyra {

template <class T>
concept Described = requires {
  FieldTable<T>::fields;
};

template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};

template <class S>
void pack_fields(std::vector<std::uint64_t>& w, const S& s);
template <class S>
void unpack_fields(const std::vector<std::uint64_t>& w, std::size_t& k, S& s);

template <class T>
void put_value(std::vector<std::uint64_t>& w, const T& v) {
  if constexpr (std::is_same_v<T, double>) {
    w.push_back(std::bit_cast<std::uint64_t>(v));
  } else if constexpr (Described<T>) {
    pack_fields(w, v);
  } else if constexpr (IsVector<T>::value) {
    w.push_back(v.size());
    for (const auto& each : v) put_value(w, each);
  } else if constexpr (DenseMatrix<T>) {
    w.push_back(static_cast<std::uint64_t>(v.rows()));
    w.push_back(static_cast<std::uint64_t>(v.cols()));
    for (Index i = 0; i < v.size(); ++i) put_value(w, v.data()[i]);
  } else {
    static_assert(std::is_integral_v<T> || std::is_enum_v<T>, "no packing for this field type");
    w.push_back(static_cast<std::uint64_t>(v));
  }
}

// Throws std::out_of_range for a message shorter than its lengths say.
template <class T>
void take_value(const std::vector<std::uint64_t>& w, std::size_t& k, T& v) {
  if constexpr (std::is_same_v<T, double>) {
    v = std::bit_cast<double>(w.at(k++));
  } else if constexpr (Described<T>) {
    unpack_fields(w, k, v);
  } else if constexpr (IsVector<T>::value) {
    const std::uint64_t n = w.at(k++);
    if (n > w.size() - k) throw std::out_of_range("unpack: a list longer than the message");
    v.resize(n);
    for (auto& each : v) take_value(w, k, each);
  } else if constexpr (DenseMatrix<T>) {
    const auto rows = static_cast<Index>(w.at(k++));
    const auto cols = static_cast<Index>(w.at(k++));
    if (rows < 0 || cols < 0 || static_cast<std::uint64_t>(rows) * static_cast<std::uint64_t>(cols) > w.size() - k)
      throw std::out_of_range("unpack: a matrix longer than the message");
    v.resize(rows, cols);
    for (Index i = 0; i < v.size(); ++i) take_value(w, k, v.data()[i]);
  } else if constexpr (std::is_same_v<T, bool>) {
    v = w.at(k++) != 0;
  } else {
    v = static_cast<T>(w.at(k++));
  }
}

template <class S>
void pack_fields(std::vector<std::uint64_t>& w, const S& s) {
  for_each_field<S>([&](const auto& f) {
    if (f.roles & kPacked) put_value(w, s.*f.member);
  });
}

template <class S>
void unpack_fields(const std::vector<std::uint64_t>& w, std::size_t& k, S& s) {
  for_each_field<S>([&](const auto& f) {
    if (f.roles & kPacked) take_value(w, k, s.*f.member);
  });
}

}  // namespace dyra
