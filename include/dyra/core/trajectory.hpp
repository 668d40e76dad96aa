#pragma once
// A joint-space reference trajectory: what the simulations track and what trajectory bounds
// (bounds.hpp) are taken along.

#include <string>

#include "dyra/core/fwd.hpp"

namespace dyra {

// q(t) = q0 + amplitude sin(2 pi frequency t) for t in [0, duration]: bounds along one task
// trajectory (the paper's section 5.2 takes them from a simulation) instead of the whole workspace.
// Valid only while the arm stays on it.
struct SinusoidTrajectory {
  Vector q0, amplitude, frequency;  // rad, rad, Hz
  double duration = 10.0;           // s

  bool IsValid(int dof, std::string* error) const;
  void at(double t, Vector& q, Vector& qdot) const;
  void at(double t, Vector& q, Vector& qdot, Vector& qddot) const;  // with the acceleration
};

}  // namespace dyra
