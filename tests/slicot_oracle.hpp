#pragma once
// SLICOT AB13DD, the reference H-infinity norm (test and benchmark oracle only).

#include "dyra/core/state_space.hpp"

namespace dyra::oracle {

struct SlicotResult {
  int info = -1;
  double value = 0.0;
  double frequency = 0.0;
};

// False when SLICOT was not found at configure time; slicot_hinf_norm then throws.
bool slicot_available();
SlicotResult slicot_hinf_norm(const StateSpace& sys, double tolerance = 1e-10);

}  // namespace dyra::oracle

// At the top of a test that compares with AB13DD.
#define DYRA_SKIP_WITHOUT_SLICOT()                                                                \
  do {                                                                                            \
    if (!::dyra::oracle::slicot_available())                                                      \
      GTEST_SKIP() << "SLICOT (libslicot-dev) was not found when this build was configured: the " \
                      "comparison with AB13DD is skipped";                                        \
  } while (false)

namespace dyra::oracle {}  // namespace dyra::oracle
