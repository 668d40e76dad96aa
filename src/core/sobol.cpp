#include "dyra/core/sobol.hpp"

#include <fmt/format.h>

#include <boost/random/sobol.hpp>
#include <stdexcept>

namespace dyra {

SobolSequence::SobolSequence(int dims)
    : dims_(dims), state_(dims, 0u), directions_(static_cast<std::size_t>(dims) * 32) {
  if (dims < 1 || dims > kMaxDimensions)
    throw std::invalid_argument(fmt::format("Sobol sequence: {} dimensions, expected 1..{}", dims, kMaxDimensions));
  for (int k = 0; k < 32; ++k) directions_[k] = 1u << (31 - k);
  using Table = boost::random::default_sobol_table;
  static_assert(Table::max_dimension == kMaxDimensions);
  for (int d = 1; d < dims; ++d) {
    // Dimension d's primitive polynomial x^s + a_1 x^(s-1) + ... + 1: bit j holds x^j's coefficient.
    const unsigned polynomial = Table::polynomial(d - 1);
    int s = 0;
    while ((polynomial >> (s + 1)) != 0u) ++s;
    std::uint32_t* v = &directions_[static_cast<std::size_t>(d) * 32];
    for (int k = 0; k < s; ++k) v[k] = static_cast<std::uint32_t>(Table::minit(d - 1, k)) << (31 - k);
    for (int k = s; k < 32; ++k) {
      std::uint32_t value = v[k - s] ^ (v[k - s] >> s);
      for (int l = 1; l < s; ++l)
        if ((polynomial >> (s - l)) & 1u) value ^= v[k - l];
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
