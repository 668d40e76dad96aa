#include "dyra/sobol.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace dyra {

namespace {

struct SobolDirection {
  int degree;
  unsigned coefficients;
  std::uint32_t m[6];
};

// Joe & Kuo (2008), new-joe-kuo-6.21201, dimensions 2..16.
constexpr SobolDirection kSobolTable[] = {
    {1, 0, {1}},
    {2, 1, {1, 3}},
    {3, 1, {1, 3, 1}},
    {3, 2, {1, 1, 1}},
    {4, 1, {1, 1, 3, 3}},
    {4, 4, {1, 3, 5, 13}},
    {5, 2, {1, 1, 5, 5, 17}},
    {5, 4, {1, 1, 5, 5, 5}},
    {5, 7, {1, 1, 7, 11, 19}},
    {5, 11, {1, 1, 5, 1, 1}},
    {5, 13, {1, 1, 1, 3, 11}},
    {5, 14, {1, 3, 5, 5, 31}},
    {6, 1, {1, 3, 3, 9, 7, 49}},
    {6, 13, {1, 1, 1, 15, 21, 21}},
    {6, 16, {1, 3, 1, 13, 27, 49}},
};

}  // namespace

SobolSequence::SobolSequence(int dims)
    : dims_(dims), state_(dims, 0u), directions_(static_cast<std::size_t>(dims) * 32) {
  if (dims < 1 || dims > kMaxDimensions)
    throw std::invalid_argument(fmt::format("Sobol sequence: {} dimensions, expected 1..{}", dims, kMaxDimensions));
  for (int k = 0; k < 32; ++k) directions_[k] = 1u << (31 - k);
  for (int d = 1; d < dims; ++d) {
    const SobolDirection& dir = kSobolTable[d - 1];
    std::uint32_t* v = &directions_[static_cast<std::size_t>(d) * 32];
    const int s = dir.degree;
    for (int k = 0; k < s; ++k) v[k] = dir.m[k] << (31 - k);
    for (int k = s; k < 32; ++k) {
      std::uint32_t value = v[k - s] ^ (v[k - s] >> s);
      for (int l = 1; l < s; ++l)
        if ((dir.coefficients >> (s - 1 - l)) & 1u) value ^= v[k - l];
      v[k] = value;
    }
  }
}

void SobolSequence::next(double* point) {
  // Gray-code step: flip the direction of the lowest zero bit of the index.
  int bit = 0;
  for (std::uint64_t i = index_; i & 1u; i >>= 1) ++bit;
  if (bit >= 32) throw std::out_of_range("Sobol sequence exhausted (2^32 points)");
  ++index_;
  for (int d = 0; d < dims_; ++d) {
    state_[d] ^= directions_[static_cast<std::size_t>(d) * 32 + bit];
    point[d] = state_[d] * 0x1p-32;
  }
}

}  // namespace dyra
