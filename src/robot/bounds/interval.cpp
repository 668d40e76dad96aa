#include "robot/bounds/interval.hpp"

#include <mpfr.h>

#include <cmath>
#include <limits>

namespace dyra::proven {

namespace {

// MPFR's working numbers, one set per thread (mpfr_init is an allocation).
struct MpfrScratch {
  mpfr_t x, s, c;
  MpfrScratch() {
    mpfr_init2(x, 53);
    mpfr_init2(s, 53);
    mpfr_init2(c, 53);
  }
  ~MpfrScratch() {
    mpfr_clear(x);
    mpfr_clear(s);
    mpfr_clear(c);
  }
};

// sin(x) and cos(x) of one double, each as [down-rounded value, the next double above]: MPFR rounds
// correctly, so the exact value lies in that range (and is the lower end when MPFR says exact).
void point_sin_cos(double x, Interval* s, Interval* c) {
  thread_local MpfrScratch m;
  mpfr_set_d(m.x, x, MPFR_RNDN);  // exact: 53 bits
  const bool s_exact = mpfr_sin(m.s, m.x, MPFR_RNDD) == 0;
  const bool c_exact = mpfr_cos(m.c, m.x, MPFR_RNDD) == 0;
  const double s_lo = mpfr_get_d(m.s, MPFR_RNDD), c_lo = mpfr_get_d(m.c, MPFR_RNDD);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  *s = Interval(s_lo, s_exact ? s_lo : std::min(1.0, std::nextafter(s_lo, kInf)));
  *c = Interval(c_lo, c_exact ? c_lo : std::min(1.0, std::nextafter(c_lo, kInf)));
}

// Whether [a, b] may contain phase + 2 pi k for some integer k. The test is widened by 1e-9, far
// above the rounding of the few operations here for |a|, |b| <= 1e6: it may say yes when the
// answer is no (a slightly wider enclosure), never the reverse.
bool may_contain(double a, double b, double phase) {
  constexpr double kTwoPi = 6.283185307179586;
  const double k = std::ceil((a - phase) / kTwoPi - 1e-9);
  return phase + k * kTwoPi <= b + 1e-9;
}

}  // namespace

void sin_cos(const Interval& x, Interval* s, Interval* c) {
  constexpr double kPi = 3.141592653589793;
  const double a = x.lower(), b = x.upper();
  if (!(b - a < 6.28) || std::abs(a) > 1e6 || std::abs(b) > 1e6) {
    *s = *c = Interval(-1.0, 1.0);
    return;
  }
  Interval sa, ca, sb, cb;
  point_sin_cos(a, &sa, &ca);
  point_sin_cos(b, &sb, &cb);
  *s = boost::numeric::hull(sa, sb);
  *c = boost::numeric::hull(ca, cb);
  if (may_contain(a, b, 0.5 * kPi)) *s = Interval(s->lower(), 1.0);
  if (may_contain(a, b, -0.5 * kPi)) *s = Interval(-1.0, s->upper());
  if (may_contain(a, b, 0.0)) *c = Interval(c->lower(), 1.0);
  if (may_contain(a, b, kPi)) *c = Interval(-1.0, c->upper());
}

void sin_cos(double x, double* s, double* c) {
  *s = std::sin(x);
  *c = std::cos(x);
}

}  // namespace dyra::proven
