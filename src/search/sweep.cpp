#include "dyra/search/sweep.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace dyra {

const char* column_name(ParameterKey key) {
  switch (key) {
    case ParameterKey::kAlphaM:
      return "alpha_M";
    case ParameterKey::kAlphaPsi:
      return "alpha_Psi";
    case ParameterKey::kKp:
      return "Kp";
    case ParameterKey::kKd:
      return "Kd";
    case ParameterKey::kKff:
      return "Kff";
    case ParameterKey::kTau:
      return "tau";
    case ParameterKey::kScale:
      return "scale";
  }
  return "unknown";
}

bool is_gain(ParameterKey key) {
  return key == ParameterKey::kKp || key == ParameterKey::kKd || key == ParameterKey::kKff || key == ParameterKey::kTau;
}

bool is_bound(ParameterKey key) { return !is_gain(key); }

std::size_t SweepGrid::size() const {
  if (axes.empty()) return 0;
  std::size_t n = 1;
  for (const SweepAxis& a : axes) n *= a.values.size();
  return n;
}

std::vector<double> SweepGrid::coordinates(std::size_t index) const {
  std::vector<double> c(axes.size());
  for (std::size_t k = axes.size(); k-- > 0;) {
    const std::size_t n = axes[k].values.size();
    c[k] = axes[k].values[index % n];
    index /= n;
  }
  return c;
}

std::vector<double> spaced_values(double from, double to, int steps, bool logarithmic) {
  if (steps < 1) throw std::invalid_argument(fmt::format("steps: expected an integer >= 1, got {}", steps));
  if (!std::isfinite(from) || !std::isfinite(to))
    throw std::invalid_argument(fmt::format("from/to: expected finite numbers, got {} and {}", from, to));
  if (logarithmic && !(from > 0.0 && to > 0.0 && from <= to))
    throw std::invalid_argument(
        fmt::format("a logarithmic axis needs 0 < from <= to, got from = {}, to = {}", from, to));
  if (!logarithmic && from > to)
    throw std::invalid_argument(fmt::format("from = {} > to = {}: expected from <= to", from, to));
  std::vector<double> v(static_cast<std::size_t>(steps));
  for (int i = 0; i < steps; ++i) {
    const double t = steps == 1 ? 0.0 : static_cast<double>(i) / (steps - 1);
    v[i] = logarithmic ? std::exp(std::log(from) + t * (std::log(to) - std::log(from))) : from + t * (to - from);
  }
  v.front() = from;  // the end points exactly, whatever exp(log(x)) rounds to
  v.back() = steps == 1 ? from : to;
  return v;
}

bool run_sweep_point(const SweepGrid& grid, const SweepPointBuilder& build, const SweepOptions& options,
                     std::size_t index, std::uint64_t* warm_index, SweepPointResult& result) {
  result = SweepPointResult{};
  result.index = index;
  result.coordinates = grid.coordinates(index);
  const SweepPoint point = build(result.coordinates);
  MonteCarloOptions mc = options.monte_carlo;
  mc.cancel = options.cancel;
  if (options.warm_start && warm_index) mc.warm_start_indices = {*warm_index};
  if (options.refine) {
    result.refinement = refine_worst_case(point.model, point.bounds, mc, options.refine_options);
    result.refined = true;
    result.summary = result.refinement.monte_carlo;
  } else {
    result.summary = run_monte_carlo(point.model, point.bounds, mc);
  }
  if (result.summary.cancelled) return false;
  if (options.certify) {
    result.certification = certify_upper_bound(point.model, point.bounds, options.certify_options);
    result.certified = true;
  }
  if (warm_index) *warm_index = result.summary.worst_index;
  return true;
}

}  // namespace dyra
