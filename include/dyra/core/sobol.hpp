#pragma once
// A low-discrepancy point set for global searches over boxes (bounds.hpp's workspace searches).

#include <cstdint>
#include <vector>

namespace dyra {

// Sobol points in [0, 1)^dims (Joe-Kuo new-joe-kuo-6.21201 direction numbers as Boost.Random ships
// them, Gray-code order, 32 bits, the origin skipped).
class SobolSequence {
 public:
  static constexpr int kMaxDimensions = 3667;  // Boost.Random's table: primitive polynomials < 2^16
  explicit SobolSequence(int dims);            // throws std::invalid_argument beyond kMaxDimensions
  int dims() const { return dims_; }
  void next(double* point);

 private:
  int dims_;
  std::uint64_t index_ = 0;
  std::vector<std::uint32_t> state_;
  std::vector<std::uint32_t> directions_;  // dims x 32
};

}  // namespace dyra
