#include "dyra/core/network_family.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace dyra {

bool NetworkFamily::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (dof < 1) return fail(fmt::format("dof = {}: expected >= 1", dof));
  if (hidden < 1 || hidden > 256) return fail(fmt::format("hidden = {}: expected 1 to 256 units", hidden));
  if (!(std::isfinite(filter_pole) && filter_pole > 0.0))
    return fail(fmt::format("filter_pole = {}: expected a pole in rad/s > 0", filter_pole));
  if (row_scale.size() != 5 * dof)
    return fail(fmt::format("row_scale has {} entries; expected {} (one per row of r)", row_scale.size(), 5 * dof));
  if (!row_scale.allFinite() || (row_scale.array() < 0.0).any()) return fail("row_scale: expected finite values >= 0");
  if (rows_used() == 0) return fail("every row of r the family uses has scale 0 (no signal under K0)");
  if (!(std::isfinite(output_gain) && output_gain > 0.0))
    return fail(fmt::format("output_gain = {}: expected > 0", output_gain));
  return true;
}

Index NetworkFamily::rows_used() const {
  const Index last = feedback_only ? 2 * dof : 5 * dof;
  Index used = 0;
  for (Index j = 0; j < std::min(last, row_scale.size()); ++j) used += row_scale(j) > 0.0 ? 1 : 0;
  return used;
}

int NetworkFamily::dimension() const { return static_cast<int>(hidden * rows_used() + hidden + dof * hidden); }

StateSpace NetworkFamily::filter() const {
  const Index used = rows_used(), ny = 5 * dof, last = feedback_only ? 2 * dof : ny;
  StateSpace f(Matrix::Zero(used, used), Matrix::Zero(used, ny), Matrix::Identity(used, used), Matrix::Zero(used, ny));
  f.A.diagonal().setConstant(-filter_pole);
  Index k = 0;
  for (Index j = 0; j < last; ++j)
    if (row_scale(j) > 0.0) f.B(k++, j) = filter_pole / row_scale(j);
  return f;
}

NetworkParameter NetworkFamily::build(const double* theta) const {
  std::string error;
  if (!IsValid(&error)) throw std::invalid_argument("network family: " + error);
  const Index used = rows_used();
  auto at = [&](int& k) { return std::clamp(theta[k++], -1.0, 1.0); };
  NetworkParameter q;
  q.filter = filter();
  NetworkLayer hidden_layer{Matrix(hidden, used), Vector(hidden), Activation::kTanh};
  NetworkLayer output{Matrix(dof, hidden), Vector::Zero(dof), Activation::kIdentity};
  int k = 0;
  for (Index i = 0; i < hidden; ++i)
    for (Index j = 0; j < used; ++j) hidden_layer.W(i, j) = at(k);
  for (Index i = 0; i < hidden; ++i) hidden_layer.b(i) = at(k);
  for (Index i = 0; i < dof; ++i)
    for (Index j = 0; j < hidden; ++j) output.W(i, j) = output_gain * at(k);
  q.layers.push_back(std::move(hidden_layer));
  q.layers.push_back(std::move(output));
  return q;
}

ProjectedNetwork project_onto_certified_set(NetworkParameter q, double filter_norm, double gamma, double rho) {
  ProjectedNetwork p;
  double lipschitz = 1.0;
  for (const NetworkLayer& l : q.layers)
    lipschitz = std::nextafter(lipschitz * spectral_norm_bound(l.W), std::numeric_limits<double>::infinity());
  p.raw_gain = std::nextafter(lipschitz * filter_norm, std::numeric_limits<double>::infinity());
  // The bounds are rounded up by a few ulps after the scaling: 1e-12 of room keeps gamma_Q gamma <= rho.
  if (gamma * p.raw_gain > rho) p.scale = rho / (gamma * p.raw_gain) * (1.0 - 1e-12);
  if (p.scale < 1.0) q.layers.back().W *= p.scale;
  p.bound.filter_norm = filter_norm;
  p.bound.lipschitz = 1.0;
  for (const NetworkLayer& l : q.layers)
    p.bound.lipschitz =
        std::nextafter(p.bound.lipschitz * spectral_norm_bound(l.W), std::numeric_limits<double>::infinity());
  p.bound.gain = std::nextafter(p.bound.lipschitz * filter_norm, std::numeric_limits<double>::infinity());
  p.loop_norm = gamma * p.bound.gain;
  p.q = std::move(q);
  return p;
}

}  // namespace dyra
