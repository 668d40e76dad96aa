#pragma once
// Discrete-time systems x[k+1] = A x[k] + B u[k], y[k] = C x[k] + D u[k]: zero-order-hold
// discretization, stability, and the H-infinity norm on the unit circle.

#include "dyra/core/hinf.hpp"
#include "dyra/core/state_space.hpp"

namespace dyra {

// The exact discretization of x' = A x + B u with u held constant over each step of `ts`:
// A_d = e^{A ts}, B_d = int_0^ts e^{A t} dt B (one exponential of [A B; 0 0] ts), C and D unchanged.
StateSpace zoh_discretize(const StateSpace& sys, double ts);

// The longest sampling time dyra accepts (s): a robot's outer loop runs at 1 Hz or faster, and past
// it exp(A ts) of a double integrator loses every digit of its input map.
inline constexpr double kMaxSamplingTime = 1.0;

// Largest |lambda| of a square matrix (0 for an empty one).
double spectral_radius(ConstMatrixRef a);

// Schur stable with a relative margin: every eigenvalue has |lambda| < 1 - margin.
bool is_schur_stable(ConstMatrixRef a, double margin = 1e-10);

// The continuous-time system with the same frequency response, G_c(jw) = G_d(z) at
// z = (1 + jw) / (1 - jw) (the Cayley map, which takes the imaginary axis onto the unit circle):
// A_c = (A + I)^-1 (A - I), B_c = sqrt(2) (A + I)^-1 B, C_c = sqrt(2) C (A + I)^-1, D_c = D - C (A + I)^-1 B.
// Needs A + I invertible (no pole at z = -1); throws std::invalid_argument otherwise.
StateSpace cayley_to_continuous(const StateSpace& discrete);

// max over |z| = 1 of sigma_max(G_d(z)) for a Schur-stable system, through cayley_to_continuous (the
// map preserves the norm and the tolerance contract of HinfSolver). An unstable system reports
// kUnstable. peak_frequency is the angle theta of z = e^{j theta} in rad/sample.
HinfSummary discrete_hinf_norm(const StateSpace& sys, const HinfOptions& options = {});

}  // namespace dyra
