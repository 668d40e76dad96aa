#pragma once
// Golden-section search for the minimum of a unimodal function on an interval (the min-norm
// majorant's slope, the speed of a box centre's largest ratio). Internal to the robot module.

#include <cmath>
#include <utility>

namespace dyra::bounds_detail {

// The bracket [lo, hi] around f's minimum after `iterations` steps, or once it is at most `width`.
template <class F>
std::pair<double, double> golden_section_minimum(F&& f, double lo, double hi, int iterations, double width = 0.0) {
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  double t1 = hi - phi * (hi - lo), t2 = lo + phi * (hi - lo);
  double f1 = f(t1), f2 = f(t2);
  for (int it = 0; it < iterations && hi - lo > width; ++it) {
    if (f1 <= f2) {
      hi = t2;
      t2 = t1;
      f2 = f1;
      t1 = hi - phi * (hi - lo);
      f1 = f(t1);
    } else {
      lo = t1;
      t1 = t2;
      f1 = f2;
      t2 = lo + phi * (hi - lo);
      f2 = f(t2);
    }
  }
  return {lo, hi};
}

}  // namespace dyra::bounds_detail
