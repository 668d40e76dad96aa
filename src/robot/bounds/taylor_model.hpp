#pragma once
// Second-order Taylor models on double with rigorous rounding: a value is
//   c + sum_k a_k e_k + sum_{k<=j} q_kj e_k e_j + [-r, r],  e_k in [-1, 1] the box's coordinates,
// so products of linear parts (sin q cos q, R R^T along a chain, m (a + w x p)) stay exact in the
// quadratic coefficients, where affine forms put them into the remainder: cos^2 + sin^2 = 1 cancels
// to the third order. A box's enclosure then overestimates by the cube of its width. Each
// floating-point operation adds a bound on its own rounding error to r, as the affine forms do
// (affine_arithmetic.hpp); sin, cos and the expansion points come from MPFR. Internal to the robot
// module.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "robot/bounds/affine_arithmetic.hpp"
#include "robot/bounds/interval.hpp"

namespace dyra::proven {

constexpr int kMaxTaylorSymbols = kMaxAffineSymbols;
constexpr int kMaxTaylorPairs = kMaxTaylorSymbols * (kMaxTaylorSymbols + 1) / 2;

// The quadratic coefficient of e_k e_j (k <= j), packed by columns so the first slots (slots + 1) / 2
// entries are those of the first `slots` symbols whatever `slots` is.
inline int pair_index(int k, int j) { return j * (j + 1) / 2 + k; }

// Only a[0 .. slots) and q[0 .. pairs()) are defined (the arrays are left uninitialised: a form is
// about 1 KB and the recursions make many); the operations read nothing beyond them.
struct Taylor2 {
  double c = 0.0;
  std::array<double, kMaxTaylorSymbols> a;
  std::array<double, kMaxTaylorPairs> q;
  double r = 0.0;  // >= 0
  int slots = 0;

  Taylor2() {}                 // NOLINT: the arrays stay uninitialised (slots = 0)
  Taylor2(double x) : c(x) {}  // NOLINT: constants mix into the templates as in double code
  Taylor2(const Taylor2& o) : c(o.c), r(o.r), slots(o.slots) { copy_parts(o); }
  Taylor2& operator=(const Taylor2& o) {
    c = o.c;
    r = o.r;
    slots = o.slots;
    copy_parts(o);
    return *this;
  }
  Taylor2(const Interval& x) {  // NOLINT
    c = median(x);
    r = std::max(sub_up(x.upper(), c), sub_up(c, x.lower()));
  }
  static Taylor2 variable(const Interval& x, int slot, int slots) {
    Taylor2 v;
    v.c = median(x);
    v.slots = slots;
    std::fill_n(v.a.begin(), slots, 0.0);
    std::fill_n(v.q.begin(), v.pairs(), 0.0);
    v.a[slot] = std::max(sub_up(x.upper(), v.c), sub_up(v.c, x.lower()));
    return v;
  }
  // This form with `wider` >= slots symbols (the new ones zero).
  Taylor2 widened(int wider) const {
    Taylor2 v = *this;
    std::fill(v.a.begin() + slots, v.a.begin() + wider, 0.0);
    std::fill(v.q.begin() + pairs(), v.q.begin() + wider * (wider + 1) / 2, 0.0);
    v.slots = wider;
    return v;
  }
  int pairs() const { return slots * (slots + 1) / 2; }

 private:
  void copy_parts(const Taylor2& o) {
    std::copy_n(o.a.begin(), slots, a.begin());
    std::copy_n(o.q.begin(), pairs(), q.begin());
  }
};

// Bounds of the parts: |linear| <= sum |a_k|, |quadratic| <= sum |q_kj|, summed to nearest (at
// most 136 terms: a relative error below 136 2^-53 < 2^-45) and then rounded up past that.
inline double sum_bound(double s) { return next_up(s * (1.0 + 0x1p-44)); }
inline double linear_magnitude(const Taylor2& x) {
  double s = 0.0;
  for (int k = 0; k < x.slots; ++k) s += std::abs(x.a[k]);
  return sum_bound(s);
}
inline double quadratic_magnitude(const Taylor2& x) {
  double s = 0.0;
  for (int k = 0; k < x.pairs(); ++k) s += std::abs(x.q[k]);
  return sum_bound(s);
}
// |x - c| over the box.
inline double radius(const Taylor2& x) { return add_up(add_up(linear_magnitude(x), quadratic_magnitude(x)), x.r); }

namespace taylor_detail {
// The range of a e + qq e^2 over e in [-1, 1], rounded outward: at e = +-1, and at the vertex
// -a / (2 qq) (value -a^2 / (4 qq)) when it lies inside.
inline Interval univariate_range(double a, double qq) {
  double lo = sub_down(qq, std::abs(a)), hi = add_up(qq, std::abs(a));
  if (qq != 0.0 && std::abs(a) < 2.0 * std::abs(qq)) {
    const double v = div_up(mul_up(a, a), 4.0 * std::abs(qq));  // |vertex value|, rounded up
    if (qq < 0.0) hi = std::max(hi, v);
    if (qq > 0.0) lo = std::min(lo, -v);
  }
  return Interval(lo, hi);
}
}  // namespace taylor_detail

// The range of x - c over the box, without the symbols in `skip` (a bit set). Two bounds, the
// tighter end of each kept: every symbol's own a e + q e^2 exactly on [-1, 1] with the mixed terms
// by their magnitudes; and the mixed terms folded into the squares (|e_k e_j| <= (e_k^2 + e_j^2) / 2),
// which is the tight one near a maximum or minimum of x, where the squares' coefficients carry the
// curvature and the linear ones vanish.
inline Interval centred_range(const Taylor2& x, unsigned skip = 0u) {
  std::array<double, kMaxTaylorSymbols> fold{};  // sum_j |q_kj| / 2 per symbol
  double mixed = 0.0;
  for (int j = 0; j < x.slots; ++j) {
    if (skip >> j & 1u) continue;
    const int base = j * (j + 1) / 2;
    for (int k = 0; k < j; ++k) {
      if (skip >> k & 1u) continue;
      const double m = std::abs(x.q[base + k]);
      mixed = add_up(mixed, m);
      fold[k] = add_up(fold[k], 0.5 * m);
      fold[j] = add_up(fold[j], 0.5 * m);
    }
  }
  double lo = sub_down(-x.r, mixed), hi = add_up(x.r, mixed), lo2 = -x.r, hi2 = x.r;
  for (int k = 0; k < x.slots; ++k) {
    if (skip >> k & 1u) continue;
    const double a = x.a[k], qq = x.q[pair_index(k, k)];
    const Interval f = taylor_detail::univariate_range(a, qq);
    lo = sub_down(lo, -f.lower());
    hi = add_up(hi, f.upper());
    if (mixed == 0.0) continue;
    hi2 = add_up(hi2, taylor_detail::univariate_range(a, add_up(qq, fold[k])).upper());
    lo2 = sub_down(lo2, -taylor_detail::univariate_range(a, sub_down(qq, fold[k])).lower());
  }
  if (mixed == 0.0) return Interval(lo, hi);
  return Interval(std::max(lo, lo2), std::min(hi, hi2));
}

inline Interval range(const Taylor2& x) {
  const Interval d = centred_range(x);
  return Interval(next_down(x.c + d.lower()), next_up(x.c + d.upper()));
}
inline Interval value_of(const Taylor2& x) { return range(x); }
inline double magnitude(const Taylor2& x) { return magnitude(range(x)); }

inline Taylor2 operator-(const Taylor2& x) {
  Taylor2 y;
  y.slots = x.slots;
  y.r = x.r;
  y.c = -x.c;
  for (int k = 0; k < x.slots; ++k) y.a[k] = -x.a[k];
  const int pairs = x.pairs();
  for (int k = 0; k < pairs; ++k) y.q[k] = -x.q[k];
  return y;
}

namespace taylor_detail {
// x op y for op = + or - (sign = +1 or -1) on forms of equal slots.
inline Taylor2 combine(const Taylor2& x, const Taylor2& y, double sign) {
  if (x.slots != y.slots) {
    const int slots = std::max(x.slots, y.slots);
    if (x.slots < slots) return combine(x.widened(slots), y, sign);
    return combine(x, y.widened(slots), sign);
  }
  Taylor2 z;
  z.slots = x.slots;
  z.c = x.c + sign * y.c;
  double m = std::abs(z.c);
  for (int k = 0; k < z.slots; ++k) {
    z.a[k] = x.a[k] + sign * y.a[k];
    m += std::abs(z.a[k]);
  }
  const int pairs = z.pairs();
  for (int k = 0; k < pairs; ++k) {
    z.q[k] = x.q[k] + sign * y.q[k];
    m += std::abs(z.q[k]);
  }
  z.r = add_up(add_up(x.r, y.r), rounding_errors(sum_bound(m)));
  return z;
}
// A constant k (no symbols, remainder k.r) plus sign y.
inline Taylor2 shifted(const Taylor2& k, const Taylor2& y, double sign) {
  Taylor2 z = sign > 0.0 ? y : -y;
  z.c = k.c + z.c;
  z.r = add_up(add_up(k.r, y.r), rounding_error(z.c));
  return z;
}
}  // namespace taylor_detail

inline Taylor2 operator+(const Taylor2& x, const Taylor2& y) {
  if (x.slots == 0) return taylor_detail::shifted(x, y, 1.0);
  if (y.slots == 0) return taylor_detail::shifted(y, x, 1.0);
  return taylor_detail::combine(x, y, 1.0);
}
inline Taylor2 operator-(const Taylor2& x, const Taylor2& y) {
  if (x.slots == 0) return taylor_detail::shifted(x, y, -1.0);
  if (y.slots == 0) return taylor_detail::shifted(-y, x, 1.0);
  return taylor_detail::combine(x, y, -1.0);
}
inline Taylor2 operator+(double s, const Taylor2& x) {
  Taylor2 z = x;
  z.c = s + x.c;
  z.r = add_up(x.r, rounding_error(z.c));
  return z;
}
inline Taylor2 operator+(const Taylor2& x, double s) { return s + x; }
inline Taylor2 operator-(const Taylor2& x, double s) { return (-s) + x; }
inline Taylor2 operator-(double s, const Taylor2& x) { return s + (-x); }

inline Taylor2 operator*(double s, const Taylor2& x) {
  Taylor2 z;
  z.slots = x.slots;
  z.c = s * x.c;
  double m = std::abs(z.c);
  for (int k = 0; k < x.slots; ++k) {
    z.a[k] = s * x.a[k];
    m += std::abs(z.a[k]);
  }
  const int pairs = x.pairs();
  for (int k = 0; k < pairs; ++k) {
    z.q[k] = s * x.q[k];
    m += std::abs(z.q[k]);
  }
  z.r = add_up(mul_up(std::abs(s), x.r), rounding_errors(sum_bound(m)));
  return z;
}
inline Taylor2 operator*(const Taylor2& x, double s) { return s * x; }

// |x| over the box: |c| + |linear| + |quadratic| + r.
inline double magnitude_bound(const Taylor2& x) {
  return add_up(add_up(add_up(std::abs(x.c), linear_magnitude(x)), quadratic_magnitude(x)), x.r);
}

// x y truncated at the second order: the linear parts' product goes into the quadratic
// coefficients exactly; lin x quad, quad x quad and everything with a remainder into r.
inline Taylor2 operator*(const Taylor2& x, const Taylor2& y) {
  if (x.slots == 0 || y.slots == 0) {
    // A constant k = k.c + [-k.r, k.r] times a form f: k.c f, and k.r |f| into the remainder.
    const Taylor2& k = x.slots == 0 ? x : y;
    const Taylor2& f = x.slots == 0 ? y : x;
    Taylor2 z = k.c * f;
    if (k.r > 0.0) z.r = add_up(z.r, mul_up(k.r, magnitude_bound(f)));
    return z;
  }
  if (x.slots != y.slots) {
    const int slots = std::max(x.slots, y.slots);
    return x.slots < slots ? x.widened(slots) * y : x * y.widened(slots);
  }
  Taylor2 z;
  const int n = x.slots;
  z.slots = n;
  z.c = x.c * y.c;
  double m = std::abs(z.c), products = 0.0;  // the magnitudes the rounding errors are proportional to
  for (int k = 0; k < n; ++k) {
    const double p = x.c * y.a[k], s = y.c * x.a[k];
    z.a[k] = p + s;
    m += std::abs(z.a[k]);
    products += std::abs(p) + std::abs(s);
  }
  for (int j = 0; j < n; ++j) {
    const int base = j * (j + 1) / 2;
    for (int k = 0; k < j; ++k) {
      const double p1 = x.c * y.q[base + k], p2 = y.c * x.q[base + k];
      const double p3 = x.a[k] * y.a[j], p4 = x.a[j] * y.a[k];
      z.q[base + k] = ((p1 + p2) + p3) + p4;
      m += std::abs(z.q[base + k]);
      products += std::abs(p1) + std::abs(p2) + std::abs(p3) + std::abs(p4);
    }
    const double p1 = x.c * y.q[base + j], p2 = y.c * x.q[base + j], p3 = x.a[j] * y.a[j];
    z.q[base + j] = (p1 + p2) + p3;
    m += std::abs(z.q[base + j]);
    products += std::abs(p1) + std::abs(p2) + std::abs(p3);
  }
  // Each coefficient is a sum of at most four rounded products: its error is below 4 2^-53 (1 +
  // 2^-50) times the products' magnitudes plus 2^-53 of its own.
  const double e = rounding_errors(sum_bound(add_up(m, 4.0 * products)));
  const double lx = linear_magnitude(x), ly = linear_magnitude(y);
  const double qx = quadratic_magnitude(x), qy = quadratic_magnitude(y);
  const double mx = add_up(add_up(std::abs(x.c), lx), qx), my = add_up(add_up(std::abs(y.c), ly), qy);
  double rest = add_up(add_up(mul_up(lx, qy), mul_up(qx, ly)), mul_up(qx, qy));
  rest = add_up(rest, add_up(add_up(mul_up(mx, y.r), mul_up(my, x.r)), mul_up(x.r, y.r)));
  z.r = add_up(rest, e);
  return z;
}

inline Taylor2& operator+=(Taylor2& a, const Taylor2& b) { return a = a + b; }

namespace taylor_detail {
// f(x) = f(c) + f'(c) d + f''(c)/2 d^2 + [-rem, rem], d = x - c, with f(c), f'(c), f''(c)/2 as
// rigorous intervals (their midpoints become coefficients, their radii go into r).
inline Taylor2 expanded(const Taylor2& x, const Interval& f0, const Interval& f1, const Interval& f2_half, double rem) {
  Taylor2 d = x;
  d.c = 0.0;
  const Taylor2 d2 = d * d;
  auto mid_rad = [](const Interval& v, double* mid) {
    *mid = median(v);
    return std::max(sub_up(v.upper(), *mid), sub_up(*mid, v.lower()));
  };
  double c0, c1, c2;
  const double r0 = mid_rad(f0, &c0), r1 = mid_rad(f1, &c1), r2 = mid_rad(f2_half, &c2);
  Taylor2 z = c1 * d + c2 * d2;
  z = c0 + z;
  z.r = add_up(add_up(z.r, add_up(r0, rem)), add_up(mul_up(r1, radius(d)), mul_up(r2, radius(d2))));
  return z;
}
}  // namespace taylor_detail

// For y = c + d with d in `d`: min |y| over the box (not > 0 where y may vanish) and D >= |d|.
struct InverseReach {
  double lowest, D;
};
inline InverseReach inverse_reach(double c, const Interval& d) {
  const double toward_zero = c > 0.0 ? -d.lower() : d.upper();
  return {sub_down(std::abs(c), toward_zero), std::max(-d.lower(), d.upper())};
}

// 1/y for y = c + d: 1/y = 1/c - d/c^2 + d^2/c^3 - d^3/(c^3 y) exactly, so the remainder is at most
// |d|^3 / (|c|^3 min|y|), |d| and min|y| from y's centred range; +inf when that range reaches 0.
inline Taylor2 inverse(const Taylor2& y) {
  const double m = std::abs(y.c);
  const auto [lowest, D] = inverse_reach(y.c, centred_range(y));
  if (!(lowest > 0.0)) {
    Taylor2 z;
    z.r = std::numeric_limits<double>::infinity();
    return z;
  }
  const Interval c(y.c), inv = 1.0 / c;
  const Interval rem = boost::numeric::pow(Interval(D), 3) / (boost::numeric::pow(Interval(m), 3) * Interval(lowest));
  return taylor_detail::expanded(y, inv, -square(inv), inv * square(inv), rem.upper());
}
inline Taylor2 operator/(const Taylor2& x, const Taylor2& y) { return x * inverse(y); }
inline Taylor2 operator/(const Taylor2& x, double s) { return x * inverse(Taylor2(s)); }

inline Taylor2 square(const Taylor2& x) { return x * x; }

// sqrt(x) for x's range above 0 (else the interval enclosure): remainder |d|^3 / (16 lo^5/2)
// (f''' = 3 / (8 x^5/2), over 3!).
inline Taylor2 sqrt(const Taylor2& x) {
  const Interval d = centred_range(x);
  const double R = std::max(-d.lower(), d.upper());  // |x - c| over the box
  const Interval lo = Interval(x.c) + d.lower();
  if (!(lo.lower() > 0.0)) {
    const Interval whole = range(x);
    return Taylor2(boost::numeric::sqrt(Interval(std::max(0.0, whole.lower()), whole.upper())));
  }
  const Interval s = boost::numeric::sqrt(Interval(x.c));
  const Interval lo_lower(lo.lower());
  const Interval rem = boost::numeric::pow(Interval(R), 3) / (16.0 * square(lo_lower) * boost::numeric::sqrt(lo_lower));
  return taylor_detail::expanded(x, s, 1.0 / (2.0 * s), -1.0 / (8.0 * s * Interval(x.c)), rem.upper());
}

// sin and cos of x expanded at c, remainder |d|^3 / 6 times the range's |cos| (|sin|); the interval
// enclosure of the range where that is tighter.
inline void sin_cos(const Taylor2& x, Taylor2* s, Taylor2* c) {
  const double R = radius(x);
  Interval sr, cr, sc, cc;
  sin_cos(range(x), &sr, &cr);
  sin_cos(Interval(x.c), &sc, &cc);
  const double cube = mul_up(mul_up(R, R), mul_up(R, 1.0 / 6.0 + 1e-16));
  *s = taylor_detail::expanded(x, sc, cc, -0.5 * sc, mul_up(cube, magnitude(cr)));
  *c = taylor_detail::expanded(x, cc, -sc, -0.5 * cc, mul_up(cube, magnitude(sr)));
  if (s->r > 0.5 * width(sr)) *s = Taylor2(sr);
  if (c->r > 0.5 * width(cr)) *c = Taylor2(cr);
}

// The affine form enclosing x over the box: each e_k^2 in [0, 1] is 1/2 +- 1/2, each e_k e_j in
// [-1, 1]; the linear coefficients stay.
inline Affine to_affine(const Taylor2& x) {
  Affine z;
  z.slots = x.slots;
  double centre = 0.0, spread = 0.0;
  for (int k = 0; k < x.slots; ++k) {
    z.a[k] = x.a[k];
    const int base = k * (k + 1) / 2;
    for (int j = 0; j < k; ++j) spread += std::abs(x.q[base + j]);
    centre += 0.5 * x.q[base + k];
    spread += 0.5 * std::abs(x.q[base + k]);
  }
  z.c = x.c + centre;
  // centre's sum and z.c's rounding: below 2^-45 of the terms' magnitudes.
  const double error = next_up((std::abs(x.c) + 2.0 * spread) * 0x1p-44);
  z.r = add_up(add_up(x.r, sum_bound(spread)), error);
  return z;
}

}  // namespace dyra::proven
