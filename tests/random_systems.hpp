#pragma once
// Random stable test systems shared by the H-infinity tests and benchmarks.

#include <random>
#include <vector>

#include "dyra/core/state_space.hpp"

namespace dyra::oracle {

// An n x n matrix of independent standard normal entries, drawn column by column.
Matrix random_matrix(std::mt19937_64& rng, Index n);

// Half dense random matrices shifted stable, half lightly damped modal systems (damping down to
// 3e-3, frequencies 0.3..30 rad/s) in random coordinates; D random when with_d.
StateSpace random_stable_system(std::mt19937_64& rng, Index n, Index m, Index p, bool with_d);

// The hard regime of the H-infinity contract: 8 states in 4 modes with damping log-uniform in
// [1e-6, 1e-1] and natural frequency log-uniform in [0.1, 1000] rad/s, made non-normal by a random
// similarity (condition number up to ~1e3), 2 inputs and 2 outputs, D = 0 or random (every other
// system), and in every third system the second output nearly unobservable (1e-6 of the first).
StateSpace lightly_damped_system(std::mt19937_64& rng, int index);

// The largest sigma_max(G(jw)) this oracle can attain: a dense log grid (decades -3..5), each grid
// maximum and each pole's damped frequency and every frequency in `hints` refined by golden-section
// search, all on the dense transfer matrix (not dyra's Hessenberg evaluation). A lower bound on
// ||G||_inf that is, on these systems, within rounding of it.
double best_attained_gain(const StateSpace& sys, const std::vector<double>& hints, double* frequency = nullptr);

// sigma_max(G(jw)) from G formed in long double: the oracle's gain at one frequency.
double accurate_gain(const StateSpace& sys, double omega);

}  // namespace dyra::oracle
