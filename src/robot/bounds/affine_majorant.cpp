#include "robot/bounds/affine_majorant.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "dyra/core/sobol.hpp"
#include "robot/bounds/golden_section.hpp"
#include "search/local_search.hpp"

namespace dyra::bounds_detail {

// min ||(a0, a1)|| subject to a0 + a1 x_i >= h_i, a0, a1 >= 0: F(t) = A(t)^2 + t^2 with
// A(t) = max(0, max_i h_i - t x_i) is convex in t = a1; golden section on the upper hull.
std::pair<double, double> min_norm_affine(const std::vector<Point>& points) {
  std::vector<std::pair<double, double>> xy;
  xy.reserve(points.size());
  for (const Point& p : points) xy.emplace_back(p.x, p.h);
  std::sort(xy.begin(), xy.end());
  std::vector<std::pair<double, double>> hull;
  for (const auto& p : xy) {
    while (!hull.empty() && hull.back().first == p.first && hull.back().second <= p.second) hull.pop_back();
    if (!hull.empty() && hull.back().first == p.first) continue;
    while (hull.size() >= 2) {
      const auto& a = hull[hull.size() - 2];
      const auto& b = hull.back();
      // Drop b when it lies on or below the chord a-p (upper concave hull).
      if ((b.first - a.first) * (p.second - a.second) - (b.second - a.second) * (p.first - a.first) >= 0.0)
        hull.pop_back();
      else
        break;
    }
    hull.push_back(p);
  }
  auto A = [&](double t) {
    double a = 0.0;
    for (const auto& [x, h] : hull) a = std::max(a, h - t * x);
    return a;
  };
  // (A(0), 0) is feasible, so the optimum has t <= ||(a0, t)|| <= A(0); points with tiny x would
  // otherwise stretch the bracket far beyond it.
  double T = 0.0;
  for (const auto& [x, h] : hull)
    if (x > 0.0) T = std::max(T, h / x);
  T = std::min(T, A(0.0));
  if (T <= 0.0) return {A(0.0), 0.0};
  auto F = [&](double t) {
    const double a = A(t);
    return a * a + t * t;
  };
  const auto [lo, hi] = golden_section_minimum(F, 0.0, T, 200, 1e-15 * T);
  double t = 0.5 * (lo + hi);
  for (double candidate : {0.0, T})
    if (F(candidate) < F(t)) t = candidate;
  return {A(t), t};
}

AffineBound tightest_affine(Evaluator& eval, const Decoder& decoder, const BoundsOptions& used, bool through_inverse,
                            double* outside) {
  const int n = eval.dof();
  const int sdims = decoder.state_dims();
  const double vmax = used.v_max;
  Vector q(n), w(n);
  double p = 0.0;
  AffineBound bound;
  NTilde ntilde(eval, used, through_inverse);
  std::vector<std::vector<double>> states;
  std::vector<Point> points;
  SobolSequence sobol(sdims);
  std::vector<double> u(sdims);
  const int K = used.radii;
  for (int i = 0; i < used.sobol_points; ++i) {
    sobol.next(u.data());
    if (!decoder.state(u.data(), q, w, p)) continue;
    states.push_back(u);
    for (int k = 0; k <= K; ++k) {
      if (decoder.on_trajectory() && k > 0) break;
      const double rho = decoder.on_trajectory() ? decoder.speed_fraction(u.data()) : static_cast<double>(k) / K;
      const StateValue v = ntilde.at(q, w, p, rho);
      *outside = std::max(*outside, v.outside);
      points.push_back({v.x, v.h, static_cast<int>(states.size()) - 1, rho});
    }
  }
  auto [a0, a1] = min_norm_affine(points);
  for (int round = 0; round < 30; ++round) {
    bound.rounds = round + 1;
    // The worst violators among the points so far, one per state, seed local searches.
    struct Seed {
      double violation;
      int state;
      double rho;
    };
    std::vector<Seed> seeds(states.size(), Seed{-std::numeric_limits<double>::infinity(), 0, 0.0});
    for (std::size_t i = 0; i < states.size(); ++i) seeds[i].state = static_cast<int>(i);
    for (const Point& pt : points) {
      const double v = pt.h - a0 - a1 * pt.x;
      if (v > seeds[pt.state].violation) seeds[pt.state] = Seed{v, pt.state, pt.rho};
    }
    const std::size_t keep = std::min<std::size_t>(used.starts, seeds.size());
    std::partial_sort(seeds.begin(), seeds.begin() + keep, seeds.end(), [](const Seed& a, const Seed& b) {
      return a.violation > b.violation || (a.violation == b.violation && a.state < b.state);
    });
    seeds.resize(keep);
    double largest = -std::numeric_limits<double>::infinity();
    for (const Seed& seed : seeds) {
      std::vector<double> x = states[seed.state];
      const bool traj = decoder.on_trajectory();
      if (!traj) x.push_back(seed.rho);
      const int dims = traj ? sdims : sdims + 1;
      std::function<double(const double*)> violation = [&, b0 = a0, b1 = a1](const double* xx) {
        double pp = 0.0;
        if (!decoder.state(xx, q, w, pp)) return -1e300;
        const StateValue v = ntilde.at(q, w, pp, traj ? decoder.speed_fraction(xx) : xx[sdims]);
        return v.h - b0 - b1 * v.x;
      };
      nlopt::opt local(nlopt::LN_BOBYQA, static_cast<unsigned>(dims));
      local.set_lower_bounds(std::vector<double>(dims, 0.0));
      local.set_upper_bounds(std::vector<double>(dims, 1.0));
      local.set_maxeval(used.max_evaluations);
      local.set_xtol_rel(1e-12);
      local.set_initial_step(std::vector<double>(dims, 1.0 / 64.0));
      const nlopt::func objective = [](unsigned, const double* xx, double*, void* raw) {
        return (*static_cast<std::function<double(const double*)>*>(raw))(xx);
      };
      double value = violation(x.data());
      (void)detail::run_local_search(local, /*maximize=*/true, objective, &violation, x, value);
      value = violation(x.data());
      largest = std::max(largest, value);
      double pp = 0.0;
      if (decoder.state(x.data(), q, w, pp)) {
        const double rho = traj ? decoder.speed_fraction(x.data()) : x[sdims];
        const StateValue v = ntilde.at(q, w, pp, rho);
        *outside = std::max(*outside, v.outside);
        states.emplace_back(x.begin(), x.begin() + sdims);
        points.push_back({v.x, v.h, static_cast<int>(states.size()) - 1, rho});
      }
    }
    bound.max_violation = largest;
    const double scale = std::max(1e-300, a0 + a1 * vmax);
    if (largest <= 1e-10 * scale) {
      bound.converged = true;
      break;
    }
    std::tie(a0, a1) = min_norm_affine(points);  // valid on every state found so far
  }
  bound.alpha0 = a0;
  bound.alpha1 = a1;
  {
    double x_max = 0.0;
    for (const Point& pt : points) x_max = std::max(x_max, pt.x);
    constexpr int kBins = 200;
    std::vector<std::pair<double, double>> bins(kBins, {0.0, -1.0});
    for (const Point& pt : points) {
      const int b = x_max > 0.0 ? std::min(kBins - 1, static_cast<int>(pt.x / x_max * kBins)) : 0;
      if (pt.h > bins[b].second) bins[b] = {pt.x, pt.h};
    }
    for (const auto& bin : bins)
      if (bin.second >= 0.0) bound.envelope.push_back(bin);
  }
  // The active points: where the bound touches ||n_tilde||.
  const double tol = 1e-9 * std::max(1.0, a0 + a1 * vmax);
  std::vector<const Point*> active;
  for (const Point& pt : points)
    if (pt.h - a0 - a1 * pt.x >= -tol) active.push_back(&pt);
  std::sort(active.begin(), active.end(), [](const Point* a, const Point* b) { return a->x < b->x; });
  // Keep the extremes in ||x|| (at most two: the optimum is fixed by at most two constraints).
  std::vector<const Point*> keep;
  if (!active.empty()) keep.push_back(active.front());
  if (active.size() > 1 && active.back()->x > active.front()->x + tol) keep.push_back(active.back());
  for (const Point* pt : keep)
    bound.active.push_back(witness_state(decoder, n, states[pt->state].data(), pt->rho * vmax, pt->h));
  return bound;
}

}  // namespace dyra::bounds_detail
