#pragma once
// Random stable test systems shared by the H-infinity tests and benchmarks.

#include <random>

#include "dyra/state_space.hpp"

namespace dyra::oracle {

// Half dense random matrices shifted stable, half lightly damped modal systems (damping down to
// 3e-3, frequencies 0.3..30 rad/s) in random coordinates; D random when with_d.
StateSpace random_stable_system(std::mt19937_64& rng, Index n, Index m, Index p, bool with_d);

}  // namespace dyra::oracle
