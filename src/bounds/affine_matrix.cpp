#include "bounds/affine_matrix.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "bounds/interval_matrix.hpp"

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

// The vertex `mask` of the cube over `used`: c + sum_k (+-a_k) in interval arithmetic, widened by r.
void vertex(const std::vector<Affine>& X, const std::vector<int>& used, unsigned mask, IntervalMatrix& V) {
  for (std::size_t e = 0; e < X.size(); ++e) {
    const Affine& x = X[e];
    Interval v(x.c);
    for (std::size_t b = 0; b < used.size(); ++b) {
      const double a = used[b] < x.slots ? x.a[used[b]] : 0.0;
      v += (mask >> b) & 1u ? a : -a;
    }
    V.a[e] = v + Interval(-x.r, x.r);
  }
}

template <class F>
void for_each_vertex(const std::vector<Affine>& X, int rows, int cols, F&& f) {
  IntervalMatrix V(rows, cols);
  const std::vector<int> used = symbols_of(X);
  if (static_cast<int>(used.size()) > kMaxVertexSymbols) {
    for (std::size_t e = 0; e < X.size(); ++e) V.a[e] = range(X[e]);
    f(V);
    return;
  }
  for (unsigned mask = 0; mask < (1u << used.size()); ++mask) {
    vertex(X, used, mask, V);
    if (!f(V)) return;
  }
}

}  // namespace

double affine_spectral_norm_upper(const std::vector<Affine>& X, int rows, int cols) {
  double worst = 0.0;
  for_each_vertex(X, rows, cols, [&](const IntervalMatrix& V) {
    const double v = spectral_norm_upper(V);
    worst = std::isnan(v) ? std::numeric_limits<double>::infinity() : std::max(worst, v);  // NaN: unknown
    return std::isfinite(worst);
  });
  return worst;
}

double affine_min_eigenvalue_lower(const std::vector<Affine>& M, int n) {
  double least = std::numeric_limits<double>::infinity();
  for_each_vertex(M, n, n, [&](const IntervalMatrix& V) {
    const double v = min_eigenvalue_lower(V);
    least = std::isnan(v) ? -std::numeric_limits<double>::infinity() : std::min(least, v);  // NaN: unknown
    return least > -std::numeric_limits<double>::infinity();
  });
  return least;
}

}  // namespace dyra::proven
