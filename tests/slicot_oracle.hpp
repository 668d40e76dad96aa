#pragma once
// SLICOT AB13DD, the reference H-infinity norm (test and benchmark oracle only).

#include "dyra/state_space.hpp"

namespace dyra::oracle {

struct SlicotResult {
  int info = -1;
  double value = 0.0;
  double frequency = 0.0;
};

SlicotResult slicot_hinf_norm(const StateSpace& sys, double tolerance = 1e-10);

}  // namespace dyra::oracle
