#pragma once
// Affine arithmetic (first-order Taylor models) on double with rigorous rounding: a value is
//   c + sum_k a_k e_k + [-r, r],  e_k in [-1, 1] the box's coordinates (x_k = mid_k + rad_k e_k),
// so every quantity keeps its linear dependence on the coordinates through the recursions and only
// what is nonlinear (products of the linear parts, curvature of sin, cos, 1/x, sqrt) goes into the
// remainder r. Differences of nearly equal quantities (an estimate's torque minus the truth's)
// cancel in the linear part, and a box's enclosure overestimates by the square of its width with a
// constant set by the curvature alone, where the mean-value form's also carries every dependency of
// its interval derivatives. Each floating-point operation adds a bound on its own rounding error to r
// (|fl(x) - x| <= 2^-52 |fl(x)| + 2^-1074); sin, cos and their linearisation points come from MPFR.
// Internal to the robot module.

#include <algorithm>
#include <array>
#include <cmath>

#include "robot/bounds/interval.hpp"

namespace dyra::proven {

constexpr int kMaxAffineSymbols = 16;  // a box's coordinates (and the speed symbol)

// A bound on the rounding error of one operation whose rounded result is z.
inline double rounding_error(double z) { return next_up(std::abs(z) * 0x1p-52 + 0x1p-1074); }

// The rounding errors of up to 64 operations from the sum of their results' magnitudes (summed
// rounded to nearest): each is at most 2^-53 (1 + 2^-53) |z|, and the sum's own rounding is covered
// by the factor 1 + 2^-20; 2^-1000 covers any underflow.
inline double rounding_errors(double magnitudes) { return next_up(magnitudes * 0x1.00001p-53 + 0x1p-1000); }

struct Affine {
  double c = 0.0;
  std::array<double, kMaxAffineSymbols> a{};
  double r = 0.0;  // >= 0
  int slots = 0;   // a[0 .. slots) in use, the rest zero

  Affine() = default;
  Affine(double x) : c(x) {}   // NOLINT: constants mix into the templates as in double code
  Affine(const Interval& x) {  // NOLINT
    c = median(x);
    r = std::max(sub_up(x.upper(), c), sub_up(c, x.lower()));
  }
  // The box's coordinate `slot` ranging over x: mid + rad e_slot.
  static Affine variable(const Interval& x, int slot, int slots) {
    Affine v;
    v.c = median(x);
    v.slots = slots;
    v.a[slot] = std::max(sub_up(x.upper(), v.c), sub_up(v.c, x.lower()));
    return v;
  }
};

// sum |a_k| + r, rounded up: |x - c| <= radius over the box.
inline double radius(const Affine& x) {
  double s = x.r;
  for (int k = 0; k < x.slots; ++k) s = add_up(s, std::abs(x.a[k]));
  return s;
}

inline Interval range(const Affine& x) {
  const double R = radius(x);
  return Interval(sub_down(x.c, R), add_up(x.c, R));
}
inline Interval value_of(const Affine& x) { return range(x); }
inline double magnitude(const Affine& x) { return magnitude(range(x)); }

inline Affine operator-(const Affine& x) {
  Affine y = x;
  y.c = -x.c;
  for (int k = 0; k < x.slots; ++k) y.a[k] = -x.a[k];
  return y;
}

inline Affine operator+(const Affine& x, const Affine& y) {
  Affine z;
  z.slots = std::max(x.slots, y.slots);
  z.c = x.c + y.c;
  double m = std::abs(z.c);
  for (int k = 0; k < z.slots; ++k) {
    z.a[k] = x.a[k] + y.a[k];
    m += std::abs(z.a[k]);
  }
  z.r = add_up(add_up(x.r, y.r), rounding_errors(m));
  return z;
}
inline Affine operator-(const Affine& x, const Affine& y) {
  Affine z;
  z.slots = std::max(x.slots, y.slots);
  z.c = x.c - y.c;
  double m = std::abs(z.c);
  for (int k = 0; k < z.slots; ++k) {
    z.a[k] = x.a[k] - y.a[k];
    m += std::abs(z.a[k]);
  }
  z.r = add_up(add_up(x.r, y.r), rounding_errors(m));
  return z;
}

// A constant added: only the centre moves (and rounds).
inline Affine operator+(double a, const Affine& x) {
  Affine z = x;
  z.c = a + x.c;
  z.r = add_up(x.r, rounding_error(z.c));
  return z;
}
inline Affine operator+(const Affine& x, double a) { return a + x; }
inline Affine operator-(const Affine& x, double a) { return (-a) + x; }
inline Affine operator-(double a, const Affine& x) { return a + (-x); }

inline Affine operator*(double s, const Affine& x) {
  Affine z;
  z.slots = x.slots;
  z.c = s * x.c;
  double m = std::abs(z.c);
  for (int k = 0; k < x.slots; ++k) {
    z.a[k] = s * x.a[k];
    m += std::abs(z.a[k]);
  }
  z.r = add_up(mul_up(std::abs(s), x.r), rounding_errors(m));
  return z;
}
inline Affine operator*(const Affine& x, double s) { return s * x; }

// The quadratic part (sum a_k e_k)(sum b_j e_j): its diagonal a_k b_k e_k^2 lies in
// a_k b_k [0, 1], so half of it moves into the centre and only |a_k b_k| / 2 stays in the
// remainder (the square of one symbol, sin q cos q, ... lose half their remainder); the rest is
// bounded by rad(x) rad(y) as usual.
inline Affine operator*(const Affine& x, const Affine& y) {
  Affine z;
  z.slots = std::max(x.slots, y.slots);
  double diagonal = 0.0, diagonal_magnitude = 0.0, m = 0.0;
  for (int k = 0; k < z.slots; ++k) {
    const double d = x.a[k] * y.a[k];
    diagonal += d;
    diagonal_magnitude += std::abs(d);
  }
  const double shift = 0.5 * diagonal;
  z.c = x.c * y.c + shift;
  m = std::abs(x.c * y.c) + std::abs(z.c) + diagonal_magnitude;
  for (int k = 0; k < z.slots; ++k) {
    const double p = x.c * y.a[k], q = y.c * x.a[k];
    z.a[k] = p + q;
    m += std::abs(p) + std::abs(q) + std::abs(z.a[k]);
  }
  // Rounding: the products and sums above (each |error| <= 2^-53 of its result's magnitude, summed
  // in m) and the diagonal's sum (at most slots terms: 2^-53 slots diagonal_magnitude, covered by
  // the factor 16 on it).
  const double e = rounding_errors(m + 16.0 * diagonal_magnitude);
  // x.c (y's remainder) + y.c (x's remainder) + (x - x.c)(y - y.c) - the diagonal's centred half.
  const double off = sub_up(mul_up(radius(x), radius(y)), 0.5 * diagonal_magnitude * (1.0 - 0x1p-40));
  const double rest = add_up(add_up(mul_up(std::abs(x.c), y.r), mul_up(std::abs(y.c), x.r)), std::max(0.0, off));
  z.r = add_up(rest, e);
  return z;
}

namespace affine_detail {
// y = f(c) + f'(c) (x - c) + [-rem, rem] with f(c) in fc and f'(c) in dfc (rigorous intervals).
inline Affine linearised(const Affine& x, const Interval& fc, const Interval& dfc, double rem) {
  Affine z;
  z.slots = x.slots;
  z.c = median(fc);
  double e = std::max(sub_up(fc.upper(), z.c), sub_up(z.c, fc.lower()));
  const double d = median(dfc);
  const double d_rad = std::max(sub_up(dfc.upper(), d), sub_up(d, dfc.lower()));
  for (int k = 0; k < x.slots; ++k) {
    z.a[k] = d * x.a[k];
    e = add_up(e, add_up(mul_up(d_rad, std::abs(x.a[k])), rounding_error(z.a[k])));
  }
  z.r = add_up(add_up(e, mul_up(magnitude(dfc), x.r)), rem);
  return z;
}
}  // namespace affine_detail

// 1/y; a remainder of +inf when y's range reaches 0.
inline Affine inverse(const Affine& y) {
  const double R = radius(y);
  const double m = std::abs(y.c);
  if (!(m > R)) {
    Affine z;
    z.r = std::numeric_limits<double>::infinity();
    return z;
  }
  const Interval c(y.c);
  const Interval inv = 1.0 / c;
  // 1/y - 1/c + (y - c)/c^2 = (y - c)^2 / (c^2 y): at most R^2 / (c^2 (|c| - R)).
  const Interval rem = square(Interval(R)) / (square(c) * (Interval(m) - R));
  return affine_detail::linearised(y, inv, -square(inv), rem.upper());
}

inline Affine operator/(const Affine& x, const Affine& y) { return x * inverse(y); }
inline Affine operator/(const Affine& x, double s) { return x * inverse(Affine(s)); }
inline Affine& operator+=(Affine& a, const Affine& b) { return a = a + b; }

// x^2 = c^2 + 2c (x - c) + (x - c)^2 with (x - c)^2 in [0, R^2]: centred on c^2 + R^2/2.
inline Affine square(const Affine& x) {
  const double R = radius(x);
  const double half = mul_up(0.5, mul_up(R, R));
  Affine z;
  z.slots = x.slots;
  const double c2 = x.c * x.c;
  z.c = c2 + half;
  double e = add_up(rounding_error(c2), rounding_error(z.c));
  for (int k = 0; k < x.slots; ++k) {
    z.a[k] = (2.0 * x.c) * x.a[k];
    e = add_up(e, rounding_error(z.a[k]));
  }
  z.r = add_up(add_up(mul_up(2.0 * std::abs(x.c), x.r), half), e);
  return z;
}

// sqrt(x) for x's range above 0: sqrt(c) + (x - c)/(2 sqrt c) - (x - c)^2 / (8 xi^3/2).
inline Affine sqrt(const Affine& x) {
  const double R = radius(x);
  const Interval lo = Interval(x.c) - R;
  if (!(lo.lower() > 0.0)) {
    const Interval whole = range(x);
    return Affine(boost::numeric::sqrt(Interval(std::max(0.0, whole.lower()), whole.upper())));
  }
  const Interval s = boost::numeric::sqrt(Interval(x.c));
  const Interval lo_lower(lo.lower());
  const Interval rem = square(Interval(R)) / (8.0 * lo_lower * boost::numeric::sqrt(lo_lower));
  return affine_detail::linearised(x, s, 1.0 / (2.0 * s), rem.upper());
}

// sin and cos of x: linearised at c with remainder R^2/2 times the range's |sin| (|cos|), or the
// interval enclosure of the range.
inline void sin_cos(const Affine& x, Affine* s, Affine* c) {
  const double R = radius(x);
  Interval sr, cr, sc, cc;
  sin_cos(range(x), &sr, &cr);
  sin_cos(Interval(x.c), &sc, &cc);
  const double half = mul_up(0.5, mul_up(R, R));
  *s = affine_detail::linearised(x, sc, cc, mul_up(half, magnitude(sr)));
  *c = affine_detail::linearised(x, cc, -sc, mul_up(half, magnitude(cr)));
  // The linear part carries the dependence on the coordinates; it is dropped only when the
  // remainder alone is wider than the range.
  if (s->r > 0.5 * width(sr)) *s = Affine(sr);
  if (c->r > 0.5 * width(cr)) *c = Affine(cr);
}

}  // namespace dyra::proven
