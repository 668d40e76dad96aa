#include "robot/bounds/global_search.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "dyra/core/sobol.hpp"
#include "search/local_search.hpp"

namespace dyra::bounds_detail {

// Global search for max f over [0,1]^d: Sobol points, then BOBYQA from the best `starts`.
Found maximize(int dims, const BoundsOptions& options, const std::function<double(const double*)>& f) {
  SobolSequence sobol(dims);
  std::vector<double> points(static_cast<std::size_t>(options.sobol_points) * dims);
  std::vector<double> values(options.sobol_points);
  for (int i = 0; i < options.sobol_points; ++i) {
    sobol.next(&points[static_cast<std::size_t>(i) * dims]);
    values[i] = f(&points[static_cast<std::size_t>(i) * dims]);
  }
  std::vector<int> order(options.sobol_points);
  std::iota(order.begin(), order.end(), 0);
  const int starts = std::min(options.starts, options.sobol_points);
  std::partial_sort(order.begin(), order.begin() + starts, order.end(),
                    [&](int a, int b) { return values[a] > values[b] || (values[a] == values[b] && a < b); });
  Found best;
  best.value = values[order[0]];
  best.u.assign(&points[static_cast<std::size_t>(order[0]) * dims],
                &points[static_cast<std::size_t>(order[0]) * dims] + dims);
  for (int s = 0; s < starts; ++s) {
    std::vector<double> x(&points[static_cast<std::size_t>(order[s]) * dims],
                          &points[static_cast<std::size_t>(order[s]) * dims] + dims);
    nlopt::opt opt(nlopt::LN_BOBYQA, static_cast<unsigned>(dims));
    opt.set_lower_bounds(std::vector<double>(dims, 0.0));
    opt.set_upper_bounds(std::vector<double>(dims, 1.0));
    opt.set_maxeval(options.max_evaluations);
    opt.set_xtol_rel(1e-12);
    opt.set_ftol_rel(1e-15);
    opt.set_initial_step(std::vector<double>(dims, 1.0 / 64.0));
    auto objective = [](unsigned, const double* x, double*, void* data) {
      const auto& fn = *static_cast<const std::function<double(const double*)>*>(data);
      const double v = fn(x);
      return std::isfinite(v) ? v : -1e300;
    };
    double value = values[order[s]];
    (void)detail::run_local_search(opt, /*maximize=*/true, objective,
                                   const_cast<std::function<double(const double*)>*>(&f), x, value);
    // Re-evaluate at the returned point: the reported value is the function's value there.
    value = f(x.data());
    if (value > best.value) {
      best.value = value;
      best.u = x;
    }
  }
  return best;
}

}  // namespace dyra::bounds_detail
