#pragma once
// Third-order Taylor models on double with rigorous rounding, for the mass matrix's recursion:
//   c + sum a_k e_k + sum q_kj e_k e_j + sum t_kjl e_k e_j e_l + [-r, r],  e_k in [-1, 1],
// so a chain of rotation products keeps its cubic terms exact where a second-order model sums
// their magnitudes at every product (the composite inertias of a 6-joint arm: a remainder 17x the
// function's own deviation from its quadratic part). Only what the composite-rigid-body recursion
// uses is here; to_taylor2 hands the result back to the second-order code. Internal to the robot
// module.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "robot/bounds/affine_arithmetic.hpp"
#include "robot/bounds/interval.hpp"
#include "robot/bounds/taylor_model.hpp"

namespace dyra::proven {

constexpr int kMaxTaylor3Symbols = 8;
constexpr int kMaxTaylor3Pairs = kMaxTaylor3Symbols * (kMaxTaylor3Symbols + 1) / 2;
constexpr int kMaxTaylor3Triples = kMaxTaylor3Pairs * (kMaxTaylor3Symbols + 2) / 3;

// The cubic coefficient of e_i e_j e_l (i <= j <= l), packed so the first `slots` symbols' triples
// come first whatever `slots` is.
constexpr int triple_index(int i, int j, int l) { return l * (l + 1) * (l + 2) / 6 + j * (j + 1) / 2 + i; }

struct Taylor3 {
  double c = 0.0;
  std::array<double, kMaxTaylor3Symbols> a;
  std::array<double, kMaxTaylor3Pairs> q;    // pair_index(k, j), k <= j
  std::array<double, kMaxTaylor3Triples> t;  // triple_index(i, j, l)
  double r = 0.0;                            // >= 0
  int slots = 0;

  Taylor3() {}                 // NOLINT: the arrays stay uninitialised (slots = 0)
  Taylor3(double x) : c(x) {}  // NOLINT: constants mix into the templates as in double code
  Taylor3(const Taylor3& o) : c(o.c), r(o.r), slots(o.slots) { copy_parts(o); }
  Taylor3& operator=(const Taylor3& o) {
    c = o.c;
    r = o.r;
    slots = o.slots;
    copy_parts(o);
    return *this;
  }
  explicit Taylor3(const Interval& x) {
    c = median(x);
    r = std::max(sub_up(x.upper(), c), sub_up(c, x.lower()));
  }
  // c + a e_slot, nothing else.
  static Taylor3 linear(double centre, double a, int slot, int slots) {
    Taylor3 v = zero(slots);
    v.c = centre;
    v.a[slot] = a;
    return v;
  }
  static Taylor3 zero(int slots) {
    Taylor3 v;
    v.slots = slots;
    std::fill_n(v.a.begin(), slots, 0.0);
    std::fill_n(v.q.begin(), v.pairs(), 0.0);
    std::fill_n(v.t.begin(), v.triples(), 0.0);
    return v;
  }
  Taylor3 widened(int wider) const {
    Taylor3 v = *this;
    std::fill(v.a.begin() + slots, v.a.begin() + wider, 0.0);
    std::fill(v.q.begin() + pairs(), v.q.begin() + wider * (wider + 1) / 2, 0.0);
    std::fill(v.t.begin() + triples(), v.t.begin() + triple_index(0, 0, wider), 0.0);
    v.slots = wider;
    return v;
  }
  int pairs() const { return slots * (slots + 1) / 2; }
  int triples() const { return triple_index(0, 0, slots); }

 private:
  void copy_parts(const Taylor3& o) {
    std::copy_n(o.a.begin(), slots, a.begin());
    std::copy_n(o.q.begin(), pairs(), q.begin());
    std::copy_n(o.t.begin(), triples(), t.begin());
  }
};

namespace taylor3_detail {

// Sums of up to a few hundred magnitudes rounded to nearest: below 2^-43 relative, covered here.
inline double sum_bound3(double s) { return next_up(s * (1.0 + 0x1p-40)); }

template <std::size_t N>
double magnitude_of(const std::array<double, N>& v, int count) {
  double s = 0.0;
  for (int k = 0; k < count; ++k) s += std::abs(v[k]);
  return sum_bound3(s);
}

struct Parts {
  double linear, quadratic, cubic, whole;  // |parts| bounds; whole = |c| + all + r
};
inline Parts parts_of(const Taylor3& x) {
  Parts p;
  p.linear = magnitude_of(x.a, x.slots);
  p.quadratic = magnitude_of(x.q, x.pairs());
  p.cubic = magnitude_of(x.t, x.triples());
  p.whole = add_up(add_up(add_up(add_up(std::abs(x.c), p.linear), p.quadratic), p.cubic), x.r);
  return p;
}

// For a linear symbol l and a pair (k <= j): the triple of e_l e_k e_j.
struct TripleTable {
  std::array<std::array<int, kMaxTaylor3Pairs>, kMaxTaylor3Symbols> of{};
  constexpr TripleTable() {
    for (int l = 0; l < kMaxTaylor3Symbols; ++l)
      for (int j = 0; j < kMaxTaylor3Symbols; ++j)
        for (int k = 0; k <= j; ++k) {
          int x = l, y = k, z = j;  // sort
          if (x > y) std::swap(x, y);
          if (y > z) std::swap(y, z);
          if (x > y) std::swap(x, y);
          of[l][j * (j + 1) / 2 + k] = triple_index(x, y, z);
        }
  }
};
inline constexpr TripleTable kTriples{};

inline Taylor3 combine(const Taylor3& x, const Taylor3& y, double sign) {
  if (x.slots != y.slots) {
    const int slots = std::max(x.slots, y.slots);
    if (x.slots < slots) return combine(x.widened(slots), y, sign);
    return combine(x, y.widened(slots), sign);
  }
  Taylor3 z;
  z.slots = x.slots;
  z.c = x.c + sign * y.c;
  double m = std::abs(z.c);
  for (int k = 0; k < z.slots; ++k) {
    z.a[k] = x.a[k] + sign * y.a[k];
    m += std::abs(z.a[k]);
  }
  for (int k = 0; k < z.pairs(); ++k) {
    z.q[k] = x.q[k] + sign * y.q[k];
    m += std::abs(z.q[k]);
  }
  for (int k = 0; k < z.triples(); ++k) {
    z.t[k] = x.t[k] + sign * y.t[k];
    m += std::abs(z.t[k]);
  }
  z.r = add_up(add_up(x.r, y.r), rounding_errors(sum_bound3(m)));
  return z;
}

inline Taylor3 scaled(double s, const Taylor3& x) {
  Taylor3 z;
  z.slots = x.slots;
  z.c = s * x.c;
  double m = std::abs(z.c);
  for (int k = 0; k < x.slots; ++k) {
    z.a[k] = s * x.a[k];
    m += std::abs(z.a[k]);
  }
  for (int k = 0; k < x.pairs(); ++k) {
    z.q[k] = s * x.q[k];
    m += std::abs(z.q[k]);
  }
  for (int k = 0; k < x.triples(); ++k) {
    z.t[k] = s * x.t[k];
    m += std::abs(z.t[k]);
  }
  z.r = add_up(mul_up(std::abs(s), x.r), rounding_errors(sum_bound3(m)));
  return z;
}

// A constant k (no symbols, remainder k.r) plus sign y.
inline Taylor3 shifted(const Taylor3& k, const Taylor3& y, double sign) {
  Taylor3 z = sign > 0.0 ? y : scaled(-1.0, y);
  z.c = k.c + z.c;
  z.r = add_up(add_up(k.r, z.r), rounding_error(z.c));
  return z;
}

}  // namespace taylor3_detail

inline Taylor3 operator-(const Taylor3& x) { return taylor3_detail::scaled(-1.0, x); }
inline Taylor3 operator+(const Taylor3& x, const Taylor3& y) {
  if (x.slots == 0) return taylor3_detail::shifted(x, y, 1.0);
  if (y.slots == 0) return taylor3_detail::shifted(y, x, 1.0);
  return taylor3_detail::combine(x, y, 1.0);
}
inline Taylor3 operator-(const Taylor3& x, const Taylor3& y) {
  if (x.slots == 0) return taylor3_detail::shifted(x, y, -1.0);
  if (y.slots == 0) return taylor3_detail::shifted(-y, x, 1.0);
  return taylor3_detail::combine(x, y, -1.0);
}
inline Taylor3 operator+(double s, const Taylor3& x) {
  Taylor3 z = x;
  z.c = s + x.c;
  z.r = add_up(x.r, rounding_error(z.c));
  return z;
}
inline Taylor3 operator+(const Taylor3& x, double s) { return s + x; }
inline Taylor3 operator-(const Taylor3& x, double s) { return (-s) + x; }
inline Taylor3 operator*(double s, const Taylor3& x) { return taylor3_detail::scaled(s, x); }
inline Taylor3 operator*(const Taylor3& x, double s) { return taylor3_detail::scaled(s, x); }

// x y truncated at the third order: lin x lin into the quadratic coefficients, lin x quad into the
// cubic ones, exactly; what has degree four or more and everything with a remainder into r.
inline Taylor3 operator*(const Taylor3& x, const Taylor3& y) {
  using namespace taylor3_detail;
  if (x.slots == 0 || y.slots == 0) {
    const Taylor3& k = x.slots == 0 ? x : y;
    const Taylor3& f = x.slots == 0 ? y : x;
    Taylor3 z = scaled(k.c, f);
    if (k.r > 0.0) z.r = add_up(z.r, mul_up(k.r, parts_of(f).whole));
    return z;
  }
  if (x.slots != y.slots) {
    const int slots = std::max(x.slots, y.slots);
    return x.slots < slots ? x.widened(slots) * y : x * y.widened(slots);
  }
  const int n = x.slots, pairs = x.pairs(), triples = x.triples();
  Taylor3 z;
  z.slots = n;
  z.c = x.c * y.c;
  for (int k = 0; k < n; ++k) z.a[k] = x.c * y.a[k] + y.c * x.a[k];
  for (int j = 0; j < n; ++j) {
    const int base = j * (j + 1) / 2;
    for (int k = 0; k < j; ++k)
      z.q[base + k] = ((x.c * y.q[base + k] + y.c * x.q[base + k]) + x.a[k] * y.a[j]) + x.a[j] * y.a[k];
    z.q[base + j] = (x.c * y.q[base + j] + y.c * x.q[base + j]) + x.a[j] * y.a[j];
  }
  for (int k = 0; k < triples; ++k) z.t[k] = x.c * y.t[k] + y.c * x.t[k];
  // lin x quad over the nonzero quadratic coefficients only: a rotation's entries depend on one
  // joint, so one factor of most products has a single one.
  std::array<int, kMaxTaylor3Pairs> nonzero_x, nonzero_y;
  int count_x = 0, count_y = 0;
  for (int k = 0; k < pairs; ++k) {
    if (x.q[k] != 0.0) nonzero_x[count_x++] = k;
    if (y.q[k] != 0.0) nonzero_y[count_y++] = k;
  }
  for (int l = 0; l < n; ++l) {
    const auto& to = kTriples.of[l];
    if (const double xl = x.a[l]; xl != 0.0)
      for (int b = 0; b < count_y; ++b) z.t[to[nonzero_y[b]]] += xl * y.q[nonzero_y[b]];
    if (const double yl = y.a[l]; yl != 0.0)
      for (int b = 0; b < count_x; ++b) z.t[to[nonzero_x[b]]] += yl * x.q[nonzero_x[b]];
  }
  const Parts px = parts_of(x), py = parts_of(y);
  // A coefficient is a sum of at most 8 rounded products (a triple: c t twice and lin x quad for
  // each of its three symbols in both orders): its error is below 2^-53 (1 + 2^-50) times 16
  // times its products' magnitudes, and all products together are bounded by the parts' products.
  const double ax = std::abs(x.c), ay = std::abs(y.c);
  const double polynomial_x = add_up(add_up(px.linear, px.quadratic), px.cubic);
  const double polynomial_y = add_up(add_up(py.linear, py.quadratic), py.cubic);
  const double products =
      add_up(add_up(mul_up(ax, add_up(ay, polynomial_y)), mul_up(ay, polynomial_x)),
             add_up(mul_up(px.linear, add_up(py.linear, py.quadratic)), mul_up(px.quadratic, py.linear)));
  const double e = rounding_errors(mul_up(16.0, products));
  double rest =
      add_up(add_up(mul_up(px.linear, py.cubic), mul_up(px.cubic, py.linear)),
             add_up(mul_up(px.quadratic, py.quadratic),
                    add_up(mul_up(px.quadratic, py.cubic), mul_up(px.cubic, add_up(py.quadratic, py.cubic)))));
  rest = add_up(rest, add_up(add_up(mul_up(px.whole, y.r), mul_up(py.whole, x.r)), mul_up(x.r, y.r)));
  z.r = add_up(rest, e);
  return z;
}

inline Taylor3& operator+=(Taylor3& a, const Taylor3& b) { return a = a + b; }

// What lowering x to second order puts into the remainder, at most: r and the cubic terms.
inline double truncation(const Taylor3& x) { return add_up(x.r, taylor3_detail::magnitude_of(x.t, x.triples())); }

// sin and cos of c + a e_slot (or, for slots == 0, of the constant's interval): the cubic Taylor
// polynomial at c, exact but for the coefficients' rounding, and the Lagrange remainder a^4 / 24
// times the range's |sin| (|cos|); the interval enclosure where it is tighter.
inline void sin_cos_linear(double centre, double a, int slot, int slots, Taylor3* s, Taylor3* c) {
  const Interval x = Interval(centre) + Interval(-std::abs(a), std::abs(a));
  Interval sr, cr;
  sin_cos(x, &sr, &cr);
  if (slots == 0 || a == 0.0) {
    *s = Taylor3(sr);
    *c = Taylor3(cr);
    return;
  }
  Interval s0, c0;
  sin_cos(Interval(centre), &s0, &c0);
  const Interval h(a), h2 = square(h), h3 = h2 * h;
  const double quartic = (square(h2) / 24.0).upper();
  auto fill = [&](Taylor3* out, const Interval& k0, const Interval& k1, const Interval& k2, const Interval& k3,
                  double rem, const Interval& range) {
    *out = Taylor3::zero(slots);
    double r = rem;
    auto mid = [&r](const Interval& v) {
      const double m = median(v);
      r = add_up(r, std::max(sub_up(v.upper(), m), sub_up(m, v.lower())));
      return m;
    };
    out->c = mid(k0);
    out->a[slot] = mid(k1);
    out->q[pair_index(slot, slot)] = mid(k2);
    out->t[triple_index(slot, slot, slot)] = mid(k3);
    out->r = r;
    if (r > 0.5 * width(range)) *out = Taylor3(range);
  };
  fill(s, s0, c0 * h, -s0 * h2 / 2.0, -c0 * h3 / 6.0, mul_up(quartic, magnitude(sr)), sr);
  fill(c, c0, -s0 * h, -c0 * h2 / 2.0, s0 * h3 / 6.0, mul_up(quartic, magnitude(cr)), cr);
}

// The second-order model enclosing x, its symbol k at slot map[k] of `slots` (distinct slots): the cubic terms are
// economised onto the linear ones where that halves their range (e^3 = 3e/4 + [-1/4, 1/4] on
// [-1, 1], e_i^2 e_l = e_l / 2 + [-1/2, 1/2]), the rest by their magnitudes into the remainder.
inline Taylor2 to_taylor2(const Taylor3& x, const int* map, int slots) {
  Taylor2 z;
  z.c = x.c;
  z.r = x.r;
  z.slots = x.slots == 0 ? 0 : slots;
  if (x.slots == 0) return z;
  std::fill_n(z.a.begin(), slots, 0.0);
  std::fill_n(z.q.begin(), z.pairs(), 0.0);
  for (int k = 0; k < x.slots; ++k) z.a[map[k]] = x.a[k];
  for (int j = 0; j < x.slots; ++j)
    for (int k = 0; k <= j; ++k)  // the map need not be increasing (lift_model appends to it)
      z.q[pair_index(std::min(map[k], map[j]), std::max(map[k], map[j]))] = x.q[pair_index(k, j)];
  double rest = 0.0, rounding = 0.0;
  auto onto = [&](int k, double share) {  // a[k] += share, its rounding into the remainder
    const double before = z.a[map[k]];
    z.a[map[k]] = before + share;
    rounding = add_up(rounding, add_up(rounding_error(share), rounding_error(z.a[map[k]])));
  };
  for (int l = 0; l < x.slots; ++l)
    for (int j = 0; j <= l; ++j)
      for (int i = 0; i <= j; ++i) {
        const double t = x.t[triple_index(i, j, l)];
        if (t == 0.0) continue;
        if (i == l) {  // e^3
          onto(l, 0.75 * t);
          rest = add_up(rest, 0.25 * std::abs(t));
        } else if (i == j || j == l) {  // e_i^2 e_l or e_i e_l^2
          onto(i == j ? l : i, 0.5 * t);
          rest = add_up(rest, 0.5 * std::abs(t));
        } else {
          rest = add_up(rest, std::abs(t));
        }
      }
  z.r = add_up(z.r, add_up(rest, rounding));
  return z;
}

// The range of x - c: x lowered to second order (its own symbols) and centred_range's bound.
inline Interval centred_range(const Taylor3& x) {
  if (x.slots == 0) return Interval(-x.r, x.r);
  static constexpr std::array<int, kMaxTaylor3Symbols> identity = [] {
    std::array<int, kMaxTaylor3Symbols> m{};
    for (int k = 0; k < kMaxTaylor3Symbols; ++k) m[k] = k;
    return m;
  }();
  return centred_range(to_taylor2(x, identity.data(), x.slots));
}
inline Interval range(const Taylor3& x) {
  const Interval d = centred_range(x);
  return Interval(next_down(x.c + d.lower()), next_up(x.c + d.upper()));
}
inline Interval value_of(const Taylor3& x) { return range(x); }

// The most |d| / |c| at which inverse() keeps 1/y's cubic term: beyond it the product d^2 d,
// bounded by its parts' magnitudes, costs more than the term it keeps.
inline constexpr double kCubicInverseReach = 0.2;

// 1/y for y = c + d: 1/y = 1/c - d/c^2 + d^2/c^3 - d^3/c^4 + d^4/(c^4 y) exactly, so the remainder
// is at most D^4 / (|c|^4 min|y|), D >= |d| from y's centred range (with D > kCubicInverseReach |c|,
// to the quadratic term: D^3 / (|c|^3 min|y|)); +inf when that range reaches 0. The coefficients'
// intervals leave their radii times D^k in the remainder.
inline Taylor3 inverse(const Taylor3& y) {
  const double m = std::abs(y.c);
  const auto [lowest, reach] = inverse_reach(y.c, centred_range(y));
  if (!(lowest > 0.0)) {
    Taylor3 z;
    z.r = std::numeric_limits<double>::infinity();
    return z;
  }
  const Interval D(reach);
  const int terms = D.upper() <= kCubicInverseReach * m ? 4 : 3;  // 1, d, d^2 (, d^3)
  const Interval inv = 1.0 / Interval(y.c);
  Interval k[4] = {inv, -square(inv), Interval(0.0), Interval(0.0)};
  k[2] = -k[1] * inv;
  k[3] = -k[2] * inv;
  Interval tail = Interval(1.0) / Interval(lowest);  // D^terms / (|c|^terms min|y|)
  for (int t = 0; t < terms; ++t) tail = tail * D / Interval(m);
  Taylor3 dy = y;
  dy.c = 0.0;
  Taylor3 power = dy, z = Taylor3(0.0);
  double r = tail.upper();
  Interval D_power(1.0);
  for (int t = 0; t < terms; ++t) {
    const double mid = median(k[t]);
    r = add_up(r, mul_up(std::max(sub_up(k[t].upper(), mid), sub_up(mid, k[t].lower())), D_power.upper()));
    D_power = D_power * D;
    if (t == 0) continue;
    z = z + mid * power;
    if (t + 1 < terms) power = power * dy;
  }
  z = median(k[0]) + z;
  z.r = add_up(z.r, r);
  return z;
}
inline Taylor3 operator/(const Taylor3& x, const Taylor3& y) { return x * inverse(y); }

}  // namespace dyra::proven
