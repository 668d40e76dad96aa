#pragma once
// A Youla parameter run in continuous time with its own state, integrated with J and the robot
// (simulation.hpp, simulate_continuous_q): x' = f(x, r), s = h(x), x(0) = 0. s does not depend on r
// directly, so closing it around J (whose r has no feedthrough from s) leaves no algebraic loop.
// A nonlinear Q with a gain bound by construction (network_parameter.hpp) is one.

#include "dyra/core/fwd.hpp"

namespace dyra {

class ContinuousParameter {
 public:
  virtual ~ContinuousParameter() = default;
  virtual Index inputs() const = 0;
  virtual Index outputs() const = 0;
  virtual Index states() const = 0;
  // s = h(x). Not const: an implementation may use its own scratch (no allocation per call).
  virtual void output(ConstVectorRef x, VectorRef s) = 0;
  // x' = f(x, r).
  virtual void derivative(ConstVectorRef x, ConstVectorRef r, VectorRef xdot) = 0;
};

}  // namespace dyra
