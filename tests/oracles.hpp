#pragma once
// Independent references for S(Delta), evaluated pointwise at s = jw (note section 3). They use
// dense complex solves of the plant and factor realizations, never the loop realization under test.

#include "dyra/core/dual_youla.hpp"
#include "dyra/core/fwd.hpp"
#include "dyra/core/state_space.hpp"

namespace dyra::oracle {

// C (sI - A)^-1 B + D by a dense LU.
ComplexMatrix transfer(const Matrix& a, const Matrix& b, const Matrix& c, const Matrix& d, Complex s);
ComplexMatrix transfer(const StateSpace& sys, Complex s);

// R = [M0 U0; N0 V0] of (B4): inputs (s, r), outputs (u, y).
StateSpace right_factors(const DualYoulaModel& model);
// The left factors [V~0 -U~0; -N~0 M~0] = R^-1, as the state-space inverse of R.
StateSpace left_factors(const DualYoulaModel& model);

// T11, T12, T21 of (30) from the (B4) factors: S = T21 Delta (I - T11 Delta)^-1 T12.
struct LftBlocks {
  ComplexMatrix t11, t12, t21;
};
LftBlocks lft_blocks(const DualYoulaModel& model, double omega);

// (29)-(30): S = T21 Delta (I - T11 Delta)^-1 T12 with the (B4) factors.
ComplexMatrix dual_youla_from_lft(const DualYoulaModel& model, ConstMatrixRef delta, double omega);
// Proposition 2 inverted: S = (V0 - G U0)^-1 (G M0 - N0), G the uncertain plant's y/u transfer.
ComplexMatrix dual_youla_from_plant(const DualYoulaModel& model, ConstMatrixRef delta, double omega);
// The uncertain plant's y/u transfer F_u(G, Delta) at jw.
ComplexMatrix uncertain_plant(const DualYoulaModel& model, ConstMatrixRef delta, double omega);

}  // namespace dyra::oracle
