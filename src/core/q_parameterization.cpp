#include "dyra/core/q_parameterization.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace dyra {

bool QParameterization::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (dof < 1) return fail(fmt::format("dof = {}: expected >= 1", dof));
  if (order < 0 || order > 20) return fail(fmt::format("order = {}: expected 0 to 20", order));
  if (!(std::isfinite(pole_min) && std::isfinite(pole_max) && pole_min > 0.0 && pole_min <= pole_max))
    return fail(fmt::format("pole range [{}, {}] rad/s: expected 0 < min <= max", pole_min, pole_max));
  if (!(std::isfinite(gain) && gain > 0.0)) return fail(fmt::format("gain = {}: expected a finite number > 0", gain));
  return true;
}

int QParameterization::dimension() const {
  if (structure == QStructure::kDecentralized) return dof * (3 * order + 2);
  return order * (1 + 3 * dof) + 2 * dof * dof;
}

YoulaParameter QParameterization::build(const double* theta) const {
  const Index n = dof, k = order, states = structure == QStructure::kDecentralized ? n * k : k;
  int next = 0;
  auto take = [&] { return std::clamp(theta[next++], -1.0, 1.0); };
  auto pole = [&] { return pole_min * std::pow(pole_max / pole_min, 0.5 * (take() + 1.0)); };
  YoulaParameter q;
  q.system = StateSpace(Matrix::Zero(states, states), Matrix::Zero(states, 5 * n), Matrix::Zero(n, states),
                        Matrix::Zero(n, 5 * n));
  StateSpace& s = q.system;
  if (structure == QStructure::kDecentralized) {
    for (Index i = 0; i < n; ++i) {
      for (Index j = 0; j < k; ++j) {
        const Index x = i * k + j;
        const double p = pole();
        s.A(x, x) = -p;
        s.B(x, i) = p * gain * take();
        s.B(x, n + i) = p * gain * take();
        s.C(i, x) = 1.0;
      }
      s.D(i, i) = gain * take();
      s.D(i, n + i) = gain * take();
    }
  } else {
    for (Index j = 0; j < k; ++j) {
      const double p = pole();
      s.A(j, j) = -p;
      for (Index c = 0; c < 2 * n; ++c) s.B(j, c) = p * gain * take();
      for (Index i = 0; i < n; ++i) s.C(i, j) = take();
    }
    for (Index i = 0; i < n; ++i)
      for (Index c = 0; c < 2 * n; ++c) s.D(i, c) = gain * take();
  }
  return q;
}

void QParameterization::scale_gains(std::vector<double>& theta, double factor) const {
  const int n = dof, k = order;
  std::size_t next = 0;
  auto skip = [&] { ++next; };
  auto scale = [&] { theta.at(next++) *= factor; };
  if (structure == QStructure::kDecentralized) {
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < k; ++j) skip(), scale(), scale();
      scale(), scale();
    }
  } else {
    for (int j = 0; j < k; ++j) {
      skip();
      for (int c = 0; c < 2 * n; ++c) scale();
      for (int i = 0; i < n; ++i) skip();
    }
    for (int c = 0; c < 2 * n * n; ++c) scale();
  }
}

ProjectedParameter project_onto_certified_set(YoulaParameter q, double gamma, double rho) {
  ProjectedParameter p;
  p.raw_norm = parameter_norm(q);
  p.scale = p.raw_norm * gamma > rho ? rho / (gamma * p.raw_norm) : 1.0;
  q.system.C *= p.scale;
  q.system.D *= p.scale;
  p.q_norm = p.scale < 1.0 ? parameter_norm(q) : p.raw_norm;
  p.loop_norm = gamma * p.q_norm;
  p.q = std::move(q);
  return p;
}

}  // namespace dyra
