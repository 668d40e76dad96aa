#pragma once
// The eigenvalues of a real upper Hessenberg matrix by the Francis double-shift QR iteration, with
// no Schur vectors and no full Schur form (LAPACK's dlahqr with WANTT = WANTZ = false): each sweep
// updates only the active unreduced window, and its 3-element reflectors are applied as scalar
// loops. Eigen's RealSchur::computeFromHessenberg updates the whole matrix through block
// expressions; for the 8 to 30 state blocks of the certificates this does the same iteration at a
// fraction of the cost. Deflation follows dlahqr (Ahues and Tisseur's test), as do the exceptional
// shifts and the standardization of 2 x 2 blocks (dlanv2), so the eigenvalues are backward stable:
// exact for a matrix within a small multiple of eps ||H|| of the input.

#include <algorithm>
#include <cmath>
#include <limits>

#include "dyra/core/fwd.hpp"

namespace dyra {

namespace hessenberg_detail {

// The eigenvalues (rt1, rt2) of the real 2 x 2 block [a b; c d], by dlanv2's standardization:
// a complex pair comes out as (p + i q, p - i q) with equal real parts, a real pair to full accuracy.
inline void two_by_two_eigenvalues(double a, double b, double c, double d, Complex& rt1, Complex& rt2) {
  constexpr double precision = std::numeric_limits<double>::epsilon();  // dlamch('P')
  const double safe_min = std::numeric_limits<double>::min();
  // The power of 2 nearest sqrt(safe_min / precision), and its inverse (dlanv2's safmn2, safmx2).
  static const double scale_min = std::exp2(std::trunc(std::log2(safe_min / precision) / 2.0));
  static const double scale_max = 1.0 / scale_min;
  auto sign = [](double magnitude, double of) { return std::copysign(std::abs(magnitude), of); };

  if (c == 0.0) {
  } else if (b == 0.0) {
    std::swap(a, d);  // swap rows and columns
    b = -c;
    c = 0.0;
  } else if (a - d == 0.0 && std::signbit(b) != std::signbit(c)) {
  } else {
    double temp = a - d;
    double p = 0.5 * temp;
    const double bcmax = std::max(std::abs(b), std::abs(c));
    const double bcmis = std::min(std::abs(b), std::abs(c)) * sign(1.0, b) * sign(1.0, c);
    double scale = std::max(std::abs(p), bcmax);
    double z = (p / scale) * p + (bcmax / scale) * bcmis;
    if (z >= 4.0 * precision) {
      // Real eigenvalues.
      z = p + sign(std::sqrt(scale) * std::sqrt(z), p);
      a = d + z;
      d = d - (bcmax / z) * bcmis;
      b = b - c;
      c = 0.0;
    } else {
      // Complex, or real and (almost) equal: make the diagonal elements equal.
      double sigma = b + c;
      for (int count = 0; count <= 20; ++count) {
        scale = std::max(std::abs(temp), std::abs(sigma));
        if (scale >= scale_max) {
          sigma *= scale_min;
          temp *= scale_min;
        } else if (scale <= scale_min) {
          sigma *= scale_max;
          temp *= scale_max;
        } else {
          break;
        }
      }
      p = 0.5 * temp;
      const double tau = std::hypot(sigma, temp);
      const double cs = std::sqrt(0.5 * (1.0 + std::abs(sigma) / tau));
      const double sn = -(p / (tau * cs)) * sign(1.0, sigma);
      // [aa bb; cc dd] = [a b; c d] [cs -sn; sn cs], then [a b; c d] = [cs sn; -sn cs] [aa bb; cc dd].
      const double aa = a * cs + b * sn, bb = -a * sn + b * cs;
      const double cc = c * cs + d * sn, dd = -c * sn + d * cs;
      b = bb * cs + dd * sn;
      c = -aa * sn + cc * cs;
      temp = 0.5 * ((aa * cs + cc * sn) + (-bb * sn + dd * cs));
      a = temp;
      d = temp;
      if (c != 0.0) {
        if (b != 0.0) {
          if (std::signbit(b) == std::signbit(c)) {
            // Real eigenvalues after all: split them.
            const double root = sign(std::sqrt(std::abs(b)) * std::sqrt(std::abs(c)), c);
            a = temp + root;
            d = temp - root;
            b = b - c;
            c = 0.0;
          }
        } else {
          b = -c;
          c = 0.0;
        }
      }
    }
  }
  if (c == 0.0) {
    rt1 = Complex(a, 0.0);
    rt2 = Complex(d, 0.0);
  } else {
    const double imaginary = std::sqrt(std::abs(b)) * std::sqrt(std::abs(c));
    rt1 = Complex(a, imaginary);
    rt2 = Complex(d, -imaginary);
  }
}

}  // namespace hessenberg_detail

// Computes the n eigenvalues of the upper Hessenberg matrix h (entries below the subdiagonal are
// ignored) into `eigenvalues`, destroying h. False for an entry that is not finite. Complex pairs are adjacent,
// positive imaginary part first. False when an eigenvalue fails to converge in 30 max(10, n) iterations per deflation
// window, as in dlahqr. No allocation when `eigenvalues` has n entries already (or a fixed size).
template <class Square, class Values>
bool hessenberg_eigenvalues(Square& h, Values& eigenvalues) {
  const Index n = h.rows();
  eigenvalues.resize(n);
  if (n == 0) return true;
  if (n == 1) {
    eigenvalues[0] = Complex(h(0, 0), 0.0);
    return std::isfinite(h(0, 0));
  }
  constexpr double ulp = std::numeric_limits<double>::epsilon();
  const double safe_min = std::numeric_limits<double>::min();
  const double small = safe_min * (static_cast<double>(n) / ulp);
  const double tiny = safe_min / ulp;  // dlarfg rescales below this
  constexpr double exceptional_1 = 0.75, exceptional_2 = -0.4375;
  constexpr int exceptional_every = 10;
  const int max_iterations = 30 * static_cast<int>(std::max<Index>(10, n));
  for (Index j = 0; j + 2 < n; ++j) h(j + 2, j) = 0.0;
  // Deflation treats entries below n safe_min / ulp as zero, so a matrix far down the exponent range
  // (or far up, where squares overflow) is first scaled by a power of 2, which is exact (as dgeev
  // scales before dhseqr).
  double largest = 0.0, not_finite = 0.0;  // x * 0 is NaN exactly when x is inf or NaN
  for (Index j = 0; j < n; ++j)
    for (Index r = 0; r <= std::min(j + 1, n - 1); ++r) {
      largest = std::max(largest, std::abs(h(r, j)));
      not_finite += h(r, j) * 0.0;
    }
  if (not_finite != 0.0) return false;
  int exponent = 0;
  if (largest != 0.0 && (largest < 0x1p-400 || largest > 0x1p400)) {
    exponent = std::ilogb(largest);
    for (Index j = 0; j < n; ++j)
      for (Index r = 0; r <= std::min(j + 1, n - 1); ++r) h(r, j) = std::ldexp(h(r, j), -exponent);
  }

  int since_deflation = 0;
  Index i = n - 1;  // the active window is rows and columns l .. i
  while (i >= 0) {
    Index l = 0;
    bool converged = false;
    for (int iteration = 0; iteration <= max_iterations; ++iteration) {
      // A negligible subdiagonal entry splits the window.
      Index k = i;
      for (; k > l; --k) {
        const double sub = std::abs(h(k, k - 1));
        if (sub <= small) break;
        double test = std::abs(h(k - 1, k - 1)) + std::abs(h(k, k));
        if (test == 0.0) {
          if (k - 2 >= 0) test += std::abs(h(k - 1, k - 2));
          if (k + 1 < n) test += std::abs(h(k + 1, k));
        }
        if (sub <= ulp * test) {
          // Ahues and Tisseur: negligible relative to the 2 x 2 block it couples.
          const double super = std::abs(h(k - 1, k));
          const double ab = std::max(sub, super), ba = std::min(sub, super);
          const double diagonal_gap = std::abs(h(k - 1, k - 1) - h(k, k));
          const double aa = std::max(std::abs(h(k, k)), diagonal_gap);
          const double bb = std::min(std::abs(h(k, k)), diagonal_gap);
          const double s = aa + ab;
          if (ba * (ab / s) <= std::max(small, ulp * (bb * (aa / s)))) break;
        }
      }
      l = k;
      if (l > 0) h(l, l - 1) = 0.0;
      if (l >= i - 1) {
        converged = true;
        break;
      }
      ++since_deflation;

      // Shifts: the trailing 2 x 2 block's eigenvalues, or an exceptional shift now and then.
      double h11, h12, h21, h22;
      if (since_deflation % (2 * exceptional_every) == 0) {
        const double s = std::abs(h(i, i - 1)) + std::abs(h(i - 1, i - 2));
        h11 = exceptional_1 * s + h(i, i);
        h12 = exceptional_2 * s;
        h21 = s;
        h22 = h11;
      } else if (since_deflation % exceptional_every == 0) {
        const double s = std::abs(h(l + 1, l)) + std::abs(h(l + 2, l + 1));
        h11 = exceptional_1 * s + h(l, l);
        h12 = exceptional_2 * s;
        h21 = s;
        h22 = h11;
      } else {
        h11 = h(i - 1, i - 1);
        h21 = h(i, i - 1);
        h12 = h(i - 1, i);
        h22 = h(i, i);
      }
      double rt1r = 0.0, rt1i = 0.0, rt2r = 0.0, rt2i = 0.0;
      const double s = std::abs(h11) + std::abs(h12) + std::abs(h21) + std::abs(h22);
      if (s != 0.0) {
        h11 /= s;
        h21 /= s;
        h12 /= s;
        h22 /= s;
        const double trace = 0.5 * (h11 + h22);
        const double det = (h11 - trace) * (h22 - trace) - h12 * h21;
        const double root = std::sqrt(std::abs(det));
        if (det >= 0.0) {
          rt1r = trace * s;
          rt2r = rt1r;
          rt1i = root * s;
          rt2i = -rt1i;
        } else {
          // Two real shifts: use the one nearer h22 twice.
          rt1r = trace + root;
          rt2r = trace - root;
          if (std::abs(rt1r - h22) <= std::abs(rt2r - h22)) {
            rt1r *= s;
            rt2r = rt1r;
          } else {
            rt2r *= s;
            rt1r = rt2r;
          }
        }
      }

      // Start the bulge where two consecutive subdiagonal entries are small enough.
      double v[3];
      auto first_column = [&](Index m) {  // of (H - rt1 I)(H - rt2 I) at row m, scaled
        double scale = std::abs(h(m, m) - rt2r) + std::abs(rt2i) + std::abs(h(m + 1, m));
        const double h21s = h(m + 1, m) / scale;
        v[0] = h21s * h(m, m + 1) + (h(m, m) - rt1r) * ((h(m, m) - rt2r) / scale) - rt1i * (rt2i / scale);
        v[1] = h21s * (h(m, m) + h(m + 1, m + 1) - rt1r - rt2r);
        v[2] = h21s * h(m + 2, m + 1);
        scale = std::abs(v[0]) + std::abs(v[1]) + std::abs(v[2]);
        v[0] /= scale;
        v[1] /= scale;
        v[2] /= scale;
      };
      Index m = i - 2;
      for (; m > l; --m) {
        first_column(m);
        const double coupling = std::abs(h(m, m - 1)) * (std::abs(v[1]) + std::abs(v[2]));
        const double size =
            std::abs(v[0]) * (std::abs(h(m - 1, m - 1)) + std::abs(h(m, m)) + std::abs(h(m + 1, m + 1)));
        if (coupling <= ulp * size) break;
      }
      if (m == l) first_column(l);

      // The double-shift sweep, chasing the bulge down the window.
      const Index end = i + 1;
      for (Index k2 = m; k2 < i; ++k2) {
        const Index length = std::min<Index>(3, i - k2 + 1);
        if (k2 > m)
          for (Index r = 0; r < length; ++r) v[r] = h(k2 + r, k2 - 1);
        // Reflector I - tau [1; u] [1 u^T] with (I - ...) v = beta e_1 (dlarfg).
        if (length == 2) v[2] = 0.0;
        double tau = 0.0, u1 = 0.0, u2 = 0.0, beta = v[0];
        if (v[1] != 0.0 || v[2] != 0.0) {
          // The sum of squares where it can neither overflow nor lose digits to underflow (hypot
          // costs more than the rest of the reflector).
          const double squares = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
          const double norm =
              squares > tiny && squares < 1.0 / tiny ? std::sqrt(squares) : std::hypot(v[0], std::hypot(v[1], v[2]));
          beta = -std::copysign(norm, v[0]);
          // Entries this small would lose the reflector to underflow: scale them up first.
          double unscale = 1.0;
          for (int count = 0; std::abs(beta) < tiny && count < 20; ++count) {
            for (double& entry : v) entry *= 1.0 / tiny;
            beta *= 1.0 / tiny;
            unscale *= tiny;
          }
          tau = (beta - v[0]) / beta;
          const double inverse = 1.0 / (v[0] - beta);
          u1 = v[1] * inverse;
          u2 = v[2] * inverse;
          beta *= unscale;
        }
        if (k2 > m) {
          h(k2, k2 - 1) = beta;
          h(k2 + 1, k2 - 1) = 0.0;
          if (k2 < i - 1) h(k2 + 2, k2 - 1) = 0.0;
        } else if (m > l) {
          h(k2, k2 - 1) *= 1.0 - tau;  // dlahqr's form of -h(k, k-1): safe when u underflows
        }
        if (tau == 0.0) continue;
        const double t1 = tau, t2 = tau * u1;
        if (length == 3) {
          const double t3 = tau * u2;
          for (Index c = k2; c < end; ++c) {
            const double sum = h(k2, c) + u1 * h(k2 + 1, c) + u2 * h(k2 + 2, c);
            h(k2, c) -= sum * t1;
            h(k2 + 1, c) -= sum * t2;
            h(k2 + 2, c) -= sum * t3;
          }
          const Index last = std::min(k2 + 4, end);
          for (Index r = l; r < last; ++r) {
            const double sum = h(r, k2) + u1 * h(r, k2 + 1) + u2 * h(r, k2 + 2);
            h(r, k2) -= sum * t1;
            h(r, k2 + 1) -= sum * t2;
            h(r, k2 + 2) -= sum * t3;
          }
        } else {
          for (Index c = k2; c < end; ++c) {
            const double sum = h(k2, c) + u1 * h(k2 + 1, c);
            h(k2, c) -= sum * t1;
            h(k2 + 1, c) -= sum * t2;
          }
          for (Index r = l; r < end; ++r) {
            const double sum = h(r, k2) + u1 * h(r, k2 + 1);
            h(r, k2) -= sum * t1;
            h(r, k2 + 1) -= sum * t2;
          }
        }
      }
    }
    if (!converged) return false;
    if (l == i) {
      eigenvalues[i] = Complex(h(i, i), 0.0);
    } else {
      hessenberg_detail::two_by_two_eigenvalues(h(i - 1, i - 1), h(i - 1, i), h(i, i - 1), h(i, i), eigenvalues[i - 1],
                                                eigenvalues[i]);
    }
    since_deflation = 0;
    i = l - 1;
  }
  if (exponent != 0)
    for (Index j = 0; j < n; ++j)
      eigenvalues[j] =
          Complex(std::ldexp(eigenvalues[j].real(), exponent), std::ldexp(eigenvalues[j].imag(), exponent));
  return true;
}

}  // namespace dyra
