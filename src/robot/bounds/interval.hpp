#pragma once
// The interval scalar of the proven bounds: Boost.Interval on double with outward rounding, and
// sin/cos enclosures from MPFR's correctly rounded functions. Internal to the robot module.
//
// Outward rounding by widening: every operation is computed rounded to nearest (IEEE 754: within
// half an ulp of the exact result) and its lower end moved one double down, its upper end one up.
// That needs no change of the FPU's rounding mode, which GCC does not honour reliably: with Boost's
// mode-switching policy, -frounding-math and -O2, GCC 12 gave [1, 1] / [k, k] a lower end above 1/k
// (as if -((-x) / y) were folded into x / y); tests/test_proven_bounds.cpp checks this case.

#include <algorithm>
#include <boost/numeric/interval.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace dyra::proven {

// The next double above x (x for +inf and NaN), without a libm call.
inline double next_up(double x) {
  if (!(x < std::numeric_limits<double>::infinity())) return x;
  if (x == 0.0) return std::numeric_limits<double>::denorm_min();
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  bits = x > 0.0 ? bits + 1 : bits - 1;
  std::memcpy(&x, &bits, sizeof bits);
  return x;
}
inline double next_down(double x) { return -next_up(-x); }

// Directed operations on doubles for the bounds computed outside intervals (norms, sums).
inline double add_up(double a, double b) { return next_up(a + b); }
inline double mul_up(double a, double b) { return next_up(a * b); }
inline double div_up(double a, double b) { return next_up(a / b); }
inline double sqrt_up(double a) { return next_up(std::sqrt(a)); }
inline double sub_up(double a, double b) { return next_up(a - b); }
inline double sub_down(double a, double b) { return next_down(a - b); }
inline double div_down(double a, double b) { return next_down(a / b); }

// Boost.Interval's rounding policy: nearest, then widened by one ulp.
struct WideningRounding {
  void init() {}
  template <class U>
  double conv_down(const U& v) {
    return static_cast<double>(v);  // only doubles and small integers are converted here: exact
  }
  template <class U>
  double conv_up(const U& v) {
    return static_cast<double>(v);
  }
  double add_down(double x, double y) { return next_down(x + y); }
  double add_up(double x, double y) { return next_up(x + y); }
  double sub_down(double x, double y) { return next_down(x - y); }
  double sub_up(double x, double y) { return next_up(x - y); }
  double mul_down(double x, double y) { return next_down(x * y); }
  double mul_up(double x, double y) { return next_up(x * y); }
  double div_down(double x, double y) { return next_down(x / y); }
  double div_up(double x, double y) { return next_up(x / y); }
  double median(double x, double y) { return 0.5 * x + 0.5 * y; }
  double sqrt_down(double x) { return x <= 0.0 ? 0.0 : next_down(std::sqrt(x)); }
  double sqrt_up(double x) { return next_up(std::sqrt(x)); }
  double int_down(double x) { return std::floor(x); }
  double int_up(double x) { return std::ceil(x); }
};

namespace interval_policy = boost::numeric::interval_lib;
using Interval =
    boost::numeric::interval<double, interval_policy::policies<interval_policy::save_state_nothing<WideningRounding>,
                                                               interval_policy::checking_base<double>>>;

inline Interval square(const Interval& x) { return boost::numeric::square(x); }

// x * y as Boost's, without its sign cases: the four end products rounded to nearest, the least
// moved one double down and the largest one up (|fl(p) - p| is at most half the spacing on p's
// side, so one step outward covers it). Any NaN (0 * inf) gives the whole line.
inline Interval product(const Interval& x, const Interval& y) {
  const double a = x.lower() * y.lower(), b = x.lower() * y.upper(), c = x.upper() * y.lower(),
               d = x.upper() * y.upper();
  const double lo = std::min(std::min(a, b), std::min(c, d)), hi = std::max(std::max(a, b), std::max(c, d));
  if (std::isnan(a) || std::isnan(b) || std::isnan(c) || std::isnan(d))
    return Interval(-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
  return Interval(next_down(lo), next_up(hi));
}
inline double square(double x) { return x * x; }

inline double lower(const Interval& x) { return x.lower(); }
inline double upper(const Interval& x) { return x.upper(); }
// x's upper end as a bound: +inf for an empty interval or a NaN end (std::max and std::min would
// silently drop a NaN, turning "unknown" into a small number).
inline double upper_bound(const Interval& x) {
  const double u = x.upper();
  return std::isnan(u) ? std::numeric_limits<double>::infinity() : u;
}
// max |x| over x.
inline double magnitude(const Interval& x) { return std::max(-x.lower(), x.upper()); }

// Enclosures of sin and cos over x: the values at the ends from MPFR (rounded down, so the true value
// lies within one ulp above), widened to +-1 where x contains an extremum. Whole [-1, 1] for x wider
// than 2 pi or beyond |x| > 1e6.
void sin_cos(const Interval& x, Interval* s, Interval* c);

// The double overloads, so the rigid-body templates read the same for both scalars.
void sin_cos(double x, double* s, double* c);

}  // namespace dyra::proven
