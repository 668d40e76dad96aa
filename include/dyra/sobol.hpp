#pragma once
// A low-discrepancy point set for global searches over boxes (bounds.hpp's workspace searches).

#include <cstdint>
#include <vector>

namespace dyra {

// Sobol points in [0, 1)^dims (Joe-Kuo direction numbers, Gray-code order, the origin skipped).
class SobolSequence {
 public:
  static constexpr int kMaxDimensions = 16;
  explicit SobolSequence(int dims);  // throws std::invalid_argument beyond kMaxDimensions
  int dims() const { return dims_; }
  void next(double* point);

 private:
  int dims_;
  std::uint64_t index_ = 0;
  std::vector<std::uint32_t> state_;
  std::vector<std::uint32_t> directions_;  // dims x 32
};

}  // namespace dyra
