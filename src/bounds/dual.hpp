#pragma once
// Forward-mode derivatives on the interval scalar: a value and its partial derivatives with respect
// to a box's coordinates, each an enclosure over the box. The rigid-body templates run on it
// unchanged; the mean-value form f(box) in f(c) + sum_k df/dx_k(box) (x_k - c_k) then encloses
// differences of nearly equal quantities (an estimate's torque minus the truth's) with an
// overestimation second order in the box's width, where plain intervals are first order.
// Internal to the robot module.

#include <algorithm>
#include <array>

#include "bounds/interval.hpp"

namespace dyra::proven {

constexpr int kMaxDualSlots = 16;

struct Dual {
  Interval v;
  std::array<Interval, kMaxDualSlots> d;
  int slots = 0;  // d[0 .. slots) are in use; the rest are zero

  Dual() : v(0.0) {}
  Dual(double x) : v(x) {}           // NOLINT: constants mix into the templates as in double code
  Dual(const Interval& x) : v(x) {}  // NOLINT
  // The coordinate `slot` of the box, ranging over x.
  static Dual variable(const Interval& x, int slot, int slots) {
    Dual r(x);
    r.slots = slots;
    for (int k = 0; k < slots; ++k) r.d[k] = Interval(k == slot ? 1.0 : 0.0);
    return r;
  }
};

inline Dual operator-(const Dual& a) {
  Dual r(-a.v);
  r.slots = a.slots;
  for (int k = 0; k < a.slots; ++k) r.d[k] = -a.d[k];
  return r;
}

namespace dual_detail {
template <class F>
Dual combine(const Interval& v, const Dual& a, const Dual& b, F f) {
  Dual r(v);
  r.slots = std::max(a.slots, b.slots);
  const Interval zero(0.0);
  for (int k = 0; k < r.slots; ++k) r.d[k] = f(k < a.slots ? a.d[k] : zero, k < b.slots ? b.d[k] : zero);
  return r;
}
}  // namespace dual_detail

inline Dual operator+(const Dual& a, const Dual& b) {
  return dual_detail::combine(a.v + b.v, a, b, [](const Interval& x, const Interval& y) { return x + y; });
}
inline Dual operator-(const Dual& a, const Dual& b) {
  return dual_detail::combine(a.v - b.v, a, b, [](const Interval& x, const Interval& y) { return x - y; });
}
inline Dual operator*(const Dual& a, const Dual& b) {
  return dual_detail::combine(product(a.v, b.v), a, b,
                              [&](const Interval& x, const Interval& y) { return product(x, b.v) + product(a.v, y); });
}
inline Dual operator/(const Dual& a, const Dual& b) {
  const Interval q = a.v / b.v;
  return dual_detail::combine(q, a, b, [&](const Interval& x, const Interval& y) { return (x - q * y) / b.v; });
}
inline Dual operator+(double a, const Dual& b) { return Dual(a) + b; }
inline Dual operator+(const Dual& a, double b) { return a + Dual(b); }
inline Dual operator-(double a, const Dual& b) { return Dual(a) - b; }
inline Dual operator-(const Dual& a, double b) { return a - Dual(b); }
inline Dual operator*(double a, const Dual& b) {
  Dual r(a * b.v);
  r.slots = b.slots;
  for (int k = 0; k < b.slots; ++k) r.d[k] = a * b.d[k];
  return r;
}
inline Dual operator*(const Dual& a, double b) { return b * a; }
inline Dual operator/(const Dual& a, double b) { return a / Dual(b); }

// x^2, with the value's enclosure >= 0 (x * x of an interval around 0 would reach below 0).
inline Dual square(const Dual& a) {
  Dual r(boost::numeric::square(a.v));
  r.slots = a.slots;
  const Interval twice = 2.0 * a.v;
  for (int k = 0; k < a.slots; ++k) r.d[k] = product(twice, a.d[k]);
  return r;
}

inline Dual sqrt(const Dual& a) {
  Dual r(boost::numeric::sqrt(a.v));
  r.slots = a.slots;
  for (int k = 0; k < a.slots; ++k) r.d[k] = a.d[k] / (2.0 * r.v);
  return r;
}

inline void sin_cos(const Dual& x, Dual* s, Dual* c) {
  Interval sv, cv;
  sin_cos(x.v, &sv, &cv);
  *s = Dual(sv);
  *c = Dual(cv);
  s->slots = c->slots = x.slots;
  for (int k = 0; k < x.slots; ++k) {
    s->d[k] = cv * x.d[k];
    c->d[k] = -(sv * x.d[k]);
  }
}

}  // namespace dyra::proven
