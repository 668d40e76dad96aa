#include "robot/bounds/affine_matrix.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "robot/bounds/interval_matrix.hpp"

namespace dyra::proven {

namespace {

// The noise symbols any entry depends on.
std::vector<int> symbols_of(const std::vector<Affine>& X) {
  std::vector<int> used;
  int slots = 0;
  for (const Affine& x : X) slots = std::max(slots, x.slots);
  for (int k = 0; k < slots; ++k)
    if (std::any_of(X.begin(), X.end(), [k](const Affine& x) { return k < x.slots && x.a[k] != 0.0; }))
      used.push_back(k);
  return used;
}

// The vertex `mask` of the cube over `used`: c + sum_k (+-a_k) in interval arithmetic, widened by r
// (or, with `shift`, the remainders left out and the diagonal lowered by shift instead).
void vertex(const std::vector<Affine>& X, int cols, const std::vector<int>& used, unsigned mask,
            const std::vector<double>* shift, IntervalMatrix& V) {
  for (std::size_t e = 0; e < X.size(); ++e) {
    const Affine& x = X[e];
    Interval v(x.c);
    for (std::size_t b = 0; b < used.size(); ++b) {
      const double a = used[b] < x.slots ? x.a[used[b]] : 0.0;
      v += (mask >> b) & 1u ? a : -a;
    }
    const int i = static_cast<int>(e) / cols;
    if (!shift)
      V.a[e] = v + Interval(-x.r, x.r);
    else
      V.a[e] = i == static_cast<int>(e) % cols ? v - (*shift)[i] : v;
  }
}

template <class F>
void for_each_vertex(const std::vector<Affine>& X, int rows, int cols, const std::vector<double>* shift, F&& f) {
  IntervalMatrix V(rows, cols);
  const std::vector<int> used = symbols_of(X);
  if (static_cast<int>(used.size()) > kMaxVertexSymbols) {
    for (std::size_t e = 0; e < X.size(); ++e) V.a[e] = range(X[e]);
    f(V);
    return;
  }
  for (unsigned mask = 0; mask < (1u << used.size()); ++mask) {
    vertex(X, cols, used, mask, shift, V);
    if (!f(V)) return;
  }
}

// The remainders as a diagonal shift: for |E| <= R entrywise and t_ij t_ji >= 1,
// |x'Ex| <= sum_ij R_ij |x_i| |x_j| <= sum_i s_i x_i^2 with s_i = sum_j (R_ij + R_ji) t_ij / 2
// (2|ab| <= t a^2 + b^2 / t), so lambda_min(X_lin + E) >= lambda_min(X_lin - diag(s)).
// t_ij = sqrt(w_i / w_j), w the centre's diagonal, gives a coupling's share to the joint with the
// larger inertia, which carries it: a manipulator's remainders sit in the base joints' entries,
// its smallest eigenvalue in the wrist's.
std::vector<double> remainder_shift(const std::vector<Affine>& M, int n) {
  std::vector<double> w(n), s(n, 0.0);
  bool weighted = true;
  for (int i = 0; i < n; ++i) {
    w[i] = M[static_cast<std::size_t>(i) * n + i].c;
    weighted = weighted && w[i] > 0.0 && std::isfinite(w[i]);
  }
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) {
      const double r = add_up(M[static_cast<std::size_t>(i) * n + j].r, M[static_cast<std::size_t>(j) * n + i].r);
      if (i == j) {
        s[i] = add_up(s[i], 0.5 * r);
        continue;
      }
      const double t = weighted ? std::sqrt(w[i] / w[j]) : 1.0, t_inverse = div_up(1.0, t);
      s[i] = add_up(s[i], mul_up(0.5 * r, t));
      s[j] = add_up(s[j], mul_up(0.5 * r, t_inverse));
    }
  return s;
}

}  // namespace

void for_each_affine_vertex(const std::vector<Affine>& X, int rows, int cols,
                            const std::function<bool(const IntervalMatrix&)>& f) {
  for_each_vertex(X, rows, cols, nullptr, f);
}

double affine_spectral_norm_upper(const std::vector<Affine>& X, int rows, int cols) {
  double worst = 0.0;
  for_each_vertex(X, rows, cols, nullptr, [&](const IntervalMatrix& V) {
    const double v = spectral_norm_upper(V);
    worst = std::isnan(v) ? std::numeric_limits<double>::infinity() : std::max(worst, v);  // NaN: unknown
    return std::isfinite(worst);
  });
  return worst;
}

namespace {

// The symbols second-order models use (a linear or a quadratic coefficient).
void taylor_symbols(const Taylor2* X, std::size_t entries, std::vector<int>& used) {
  int slots = 0;
  for (std::size_t e = 0; e < entries; ++e) slots = std::max(slots, X[e].slots);
  used.clear();
  for (int k = 0; k < slots; ++k) {
    const bool uses = std::any_of(X, X + entries, [k](const Taylor2& x) {
      if (k >= x.slots) return false;
      if (x.a[k] != 0.0) return true;
      for (int j = 0; j < x.slots; ++j)
        if (x.q[j < k ? pair_index(j, k) : pair_index(k, j)] != 0.0) return true;
      return false;
    });
    if (uses) used.push_back(k);
  }
}

struct TaylorVertexScratch {
  std::vector<int> used;
  std::vector<double> sign, centre, radius;
  IntervalMatrix V;
};

// The vertices of taylor_spectral_norm_upper's B(e) + [-rho, rho], `used` (<= kMaxVertexSymbols)
// the symbols, in s.
template <class F>
void taylor_vertices(const Taylor2* X, int rows, int cols, TaylorVertexScratch& s, F&& f) {
  const std::size_t entries = static_cast<std::size_t>(rows) * cols;
  int slots = 0;
  for (std::size_t e = 0; e < entries; ++e) slots = std::max(slots, X[e].slots);
  // Each entry's constant (c and the squares' centres) and the radius it carries at every vertex:
  // the remainder, the squares' spread and the rounding of a vertex's sum in double, which is at
  // most 2^-44 of the magnitudes summed (at most 1 + 16 + 136 + 16 terms; 2^-1000: underflow).
  s.centre.resize(entries);
  s.radius.resize(entries);
  for (std::size_t e = 0; e < entries; ++e) {
    const Taylor2& x = X[e];
    double half = 0.0, spread = 0.0, terms = std::abs(x.c);
    for (int k = 0; k < x.slots; ++k) {
      const int base = k * (k + 1) / 2;
      half += 0.5 * x.q[base + k];
      spread += 0.5 * std::abs(x.q[base + k]);
      terms += std::abs(x.a[k]);
      for (int j = 0; j < k; ++j) terms += std::abs(x.q[base + j]);
    }
    s.centre[e] = x.c + half;
    const double rounding = next_up(add_up(add_up(terms, spread), spread) * 0x1p-44 + 0x1p-1000);
    s.radius[e] = add_up(add_up(x.r, sum_bound(spread)), rounding);
  }
  s.sign.assign(slots, 0.0);
  s.V.rows = rows;
  s.V.cols = cols;
  s.V.a.resize(entries);
  for (unsigned mask = 0; mask < (1u << s.used.size()); ++mask) {
    for (std::size_t b = 0; b < s.used.size(); ++b) s.sign[s.used[b]] = (mask >> b) & 1u ? 1.0 : -1.0;
    for (std::size_t e = 0; e < entries; ++e) {
      const Taylor2& x = X[e];
      double v = s.centre[e];
      for (int k = 0; k < x.slots; ++k) {
        const double sk = s.sign[k];  // 0 for a symbol no entry uses (its coefficients are 0)
        const int base = k * (k + 1) / 2;
        double mixed = x.a[k];
        for (int j = 0; j < k; ++j) mixed += s.sign[j] * x.q[base + j];
        v += sk * mixed;
      }
      s.V.a[e] = Interval(sub_down(v, s.radius[e]), add_up(v, s.radius[e]));
    }
    if (!f(s.V)) return;
  }
}

}  // namespace

void for_each_taylor_vertex(const Taylor2* X, int rows, int cols, const std::function<bool(const IntervalMatrix&)>& f) {
  thread_local TaylorVertexScratch s;
  const std::size_t entries = static_cast<std::size_t>(rows) * cols;
  taylor_symbols(X, entries, s.used);
  if (static_cast<int>(s.used.size()) > kMaxVertexSymbols) {
    s.V.rows = rows;
    s.V.cols = cols;
    s.V.a.resize(entries);
    for (std::size_t e = 0; e < entries; ++e) s.V.a[e] = range(X[e]);
    f(s.V);
    return;
  }
  taylor_vertices(X, rows, cols, s, f);
}

double taylor_spectral_norm_upper(const Taylor2* X, int rows, int cols, double stop_above) {
  const std::size_t entries = static_cast<std::size_t>(rows) * cols;
  thread_local TaylorVertexScratch s;
  taylor_symbols(X, entries, s.used);
  if (static_cast<int>(s.used.size()) > kMaxVertexSymbols) {
    std::vector<Affine> A(entries);
    for (std::size_t e = 0; e < entries; ++e) A[e] = to_affine(X[e]);
    return affine_spectral_norm_upper(A, rows, cols);
  }
  double worst = 0.0;
  taylor_vertices(X, rows, cols, s, [&](const IntervalMatrix& V) {
    const double norm = spectral_norm_upper(V);
    worst = std::isnan(norm) ? std::numeric_limits<double>::infinity() : std::max(worst, norm);  // NaN: unknown
    return std::isfinite(worst) && worst < stop_above;
  });
  return worst;
}

double affine_min_eigenvalue_lower(const std::vector<Affine>& M, int n) {
  // Two bounds, the better one kept: the remainders by their spectral norm (Weyl), and as a
  // diagonal shift; the vertices' minimum of each is a bound on its own (not their vertex-wise max).
  auto least_over_vertices = [&](const std::vector<double>* shift) {
    double least = std::numeric_limits<double>::infinity();
    for_each_vertex(M, n, n, shift, [&](const IntervalMatrix& V) {
      const double v = min_eigenvalue_lower(V);
      least = std::isnan(v) ? -std::numeric_limits<double>::infinity() : std::min(least, v);  // NaN: unknown
      return least > -std::numeric_limits<double>::infinity();
    });
    return least;
  };
  const std::vector<double> shift = remainder_shift(M, n);
  return std::max(least_over_vertices(nullptr), least_over_vertices(&shift));
}

}  // namespace dyra::proven
