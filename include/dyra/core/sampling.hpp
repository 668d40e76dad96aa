#pragma once
// Exactly uniform samples of Delta over the spectral-norm balls (note section 4), from
// counter-based random streams: sample i is a pure function of (seed, i), whatever the thread.

#include <array>
#include <cstdint>
#include <vector>

#include "dyra/core/fwd.hpp"
#include "dyra/core/uncertainty.hpp"

namespace dyra {

// Philox4x32-10 keyed by the seed, counting over (sample, stream, block): independent streams for
// every (sample, stream) pair with no state shared between threads.
class RandomStream {
 public:
  RandomStream(std::uint64_t seed, std::uint64_t sample, std::uint32_t stream);

  double uniform();  // in the open interval (0, 1), 53 random bits
  double normal();   // standard normal by Box-Muller

 private:
  void refill();

  std::array<std::uint32_t, 2> key_;
  std::array<std::uint32_t, 4> counter_;
  std::array<std::uint32_t, 4> block_{};
  int used_ = 4;
  double spare_normal_ = 0.0;
  bool has_spare_ = false;
};

// Scratch for draws of one block shape; sized on first use, then reused without allocation.
struct BallSamplerWorkspace {
  Matrix gaussian;     // (n + m + 1) x m, overwritten by its Householder QR
  Vector householder;  // the reflectors' scalars
  Vector signs;        // sign(diag R)
  Matrix q;            // thin Q, (n + m + 1) x m
};

// Writes a uniform sample of {X in R^{n x m} : sigma_max(X) <= 1} into `out` (n x m), by the
// truncated-Haar construction: the top n x m block of a Haar-distributed O(n + m + 1) matrix.
void sample_unit_spectral_ball(RandomStream& stream, BallSamplerWorkspace& workspace, MatrixRef out);

// One thread's scratch for Delta: one ball workspace per block, sized on first use.
struct SamplerWorkspace {
  std::vector<BallSamplerWorkspace> blocks;
};

class DeltaSampler {
 public:
  DeltaSampler(const UncertaintyStructure& structure, std::uint64_t seed);

  const UncertaintyStructure& structure() const { return structure_; }
  std::uint64_t seed() const { return seed_; }

  // Sample `index` on the unit balls (every block at radius 1; block k draws from stream k); off-block entries are
  // zero. Common random numbers: every bound pair scales these same unit samples.
  void sample_unit(std::uint64_t index, SamplerWorkspace& workspace, MatrixRef delta) const;

  // Sample `index` scaled to the bounds.
  void sample(std::uint64_t index, const UncertaintyBounds& bounds, SamplerWorkspace& workspace, MatrixRef delta) const;

 private:
  UncertaintyStructure structure_;
  std::uint64_t seed_;
};

}  // namespace dyra
