#include "dyra/core/trajectory.hpp"

#include <fmt/format.h>

#include <cmath>
#include <utility>

namespace dyra {

bool SinusoidTrajectory::IsValid(int dof, std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  for (const auto& [name, v] :
       {std::pair{"q0", &q0}, std::pair{"amplitude", &amplitude}, std::pair{"frequency", &frequency}}) {
    if (v->size() != dof) return fail(fmt::format("trajectory {}: {} entries, expected {}", name, v->size(), dof));
    if (!v->allFinite()) return fail(fmt::format("trajectory {}: not finite", name));
  }
  if (frequency.size() && frequency.minCoeff() < 0.0) return fail("trajectory frequency: expected >= 0");
  if (!std::isfinite(duration) || duration <= 0.0)
    return fail(fmt::format("trajectory duration {}: expected > 0", duration));
  return true;
}

void SinusoidTrajectory::at(double t, Vector& q, Vector& qdot) const {
  for (Index i = 0; i < q0.size(); ++i) {
    const double w = 2.0 * M_PI * frequency(i);
    q(i) = q0(i) + amplitude(i) * std::sin(w * t);
    qdot(i) = amplitude(i) * w * std::cos(w * t);
  }
}

void SinusoidTrajectory::at(double t, Vector& q, Vector& qdot, Vector& qddot) const {
  at(t, q, qdot);
  for (Index i = 0; i < q0.size(); ++i) {
    const double w = 2.0 * M_PI * frequency(i);
    qddot(i) = -amplitude(i) * w * w * std::sin(w * t);
  }
}

}  // namespace dyra
