#pragma once
// Step 5 of the paper: the controller K(Q) = F_l(J, Q), the central system J (Figure 5, (37); for a
// dynamic K0 the form of note section 2) closed with a stable Youla parameter s = Q r.
//
//   r    = y - C31 x_a - F_K x_K            (5n: r_fb = the first 2n rows, r_ff = the last 3n)
//   s    = Q r
//   x_a' = (A11 + B13 F_G) x_a + B13 s       x_a(0) = 0
//   x_K' = A_K x_K + B_K (y - C31 x_a)
//   u    = D_K y + C_K x_K + (F_G - D_K C31) x_a + s
//
// Q = 0 gives K0 exactly (x_a stays 0). The discrete implementation at a sampling time ts builds the
// same J on the zero-order-hold discretization of the nominal plant (and of K0), so that with an
// exact double integrator seen through the hold, r_fb does not depend on Q (the sampled S is 0).

#include <string>

#include "dyra/core/dual_youla.hpp"
#include "dyra/core/state_space.hpp"

namespace dyra {

// s = Q r: inputs r (the model's 5n measurements), outputs s (n). ts = 0: continuous time;
// ts > 0: a discrete-time system at that sampling time.
struct YoulaParameter {
  StateSpace system;
  double ts = 0.0;

  bool is_discrete() const { return ts > 0.0; }
  Index order() const { return system.states(); }

  // Names the first problem: sizes that do not fit `model`, non-finite entries, a negative or
  // non-finite ts, or an unstable Q (Hurwitz, or inside the unit circle when discrete).
  bool IsValid(const DualYoulaModel& model, std::string* error) const;
};

// The zero parameter (no states) of `model`'s size.
YoulaParameter zero_parameter(const DualYoulaModel& model);

// K(Q) in continuous time: inputs y, outputs u, states (x_a, x_K, x_Q). Throws std::invalid_argument
// for a discrete or invalid Q.
StateSpace augmented_controller(const DualYoulaModel& model, const YoulaParameter& q);

// The discrete implementation of K(Q) at `ts` (state update x[k+1] = A x[k] + B y[k],
// u[k] = C x[k] + D y[k]): J on the ZOH discretization of (A11, B13) and of K0; a continuous Q is
// discretized by ZOH, a discrete Q must have the same ts. Throws std::invalid_argument when the
// sampled nominal loop or the sampled factor dynamics are not stable, or the ts do not match.
StateSpace discrete_augmented_controller(const DualYoulaModel& model, const YoulaParameter& q, double ts);

// J itself in continuous time: inputs (y, s), outputs (u, r), states (x_a, x_K), so that closing it
// with s = Q r gives augmented_controller(model, Q). For a Q that is not a linear system (sampled,
// nonlinear, learning: simulate_sampled_q).
StateSpace central_system(const DualYoulaModel& model);

// The realization a simulation runs: augmented_controller (continuous) or
// discrete_augmented_controller at ts.
StateSpace implemented_controller(const DualYoulaModel& model, const YoulaParameter& q, bool continuous, double ts);

// ||Q||_inf: the continuous norm, or the discrete one on the unit circle.
double parameter_norm(const YoulaParameter& q);

}  // namespace dyra
