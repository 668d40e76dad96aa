#include "random_systems.hpp"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <complex>

#include "oracles.hpp"

namespace dyra::oracle {

Matrix random_matrix(std::mt19937_64& rng, Index n) {
  std::normal_distribution<double> normal;
  Matrix m(n, n);
  for (Index i = 0; i < m.size(); ++i) m.data()[i] = normal(rng);
  return m;
}

StateSpace random_stable_system(std::mt19937_64& rng, Index n, Index m, Index p, bool with_d) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  auto random_matrix = [&](Index r, Index c) {
    Matrix x(r, c);
    for (Index i = 0; i < r; ++i)
      for (Index j = 0; j < c; ++j) x(i, j) = normal(rng);
    return x;
  };
  Matrix a;
  if (uniform(rng) < 0.5) {
    a = random_matrix(n, n) / std::sqrt(static_cast<double>(n));
    const double abscissa = spectral_abscissa(a);
    a -= (abscissa + 0.05 + uniform(rng)) * Matrix::Identity(n, n);
  } else {
    a = Matrix::Zero(n, n);
    Index i = 0;
    for (; i + 1 < n; i += 2) {
      const double w = std::pow(10.0, 2.0 * uniform(rng) - 0.5), zeta = std::pow(10.0, -2.5 * uniform(rng));
      a(i, i) = a(i + 1, i + 1) = -zeta * w;
      a(i, i + 1) = w;
      a(i + 1, i) = -w;
    }
    if (i < n) a(i, i) = -0.1 - uniform(rng);
    const Matrix t = Matrix::Identity(n, n) + 0.3 * random_matrix(n, n) / std::sqrt(static_cast<double>(n));
    a = t * a * t.inverse();
  }
  return StateSpace(a, random_matrix(n, m), random_matrix(p, n),
                    with_d ? Matrix(0.3 * random_matrix(p, m)) : Matrix::Zero(p, m));
}

StateSpace lightly_damped_system(std::mt19937_64& rng, int index) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const Index n = 8, m = 2, p = 2;
  Matrix a = Matrix::Zero(n, n);
  for (Index i = 0; i < n; i += 2) {
    const double zeta = std::pow(10.0, -6.0 + 5.0 * uniform(rng));
    const double w = std::pow(10.0, -1.0 + 4.0 * uniform(rng));
    const double wd = w * std::sqrt(1.0 - zeta * zeta);
    a(i, i) = a(i + 1, i + 1) = -zeta * w;
    a(i, i + 1) = wd;
    a(i + 1, i) = -wd;
  }
  Matrix b(n, m), c(p, n), t(n, n);
  for (auto* x : {&b, &c, &t})
    for (Index k = 0; k < x->size(); ++k) x->data()[k] = normal(rng);
  if (index % 3 == 2) c.row(1) *= 1e-6;  // a nearly unobservable output
  // T = U diag(10^[0, 3]) V^T: a similarity with condition number up to 1e3.
  Eigen::JacobiSVD<Matrix> svd(t, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Vector spread(n);
  const double decades = 3.0 * uniform(rng);
  for (Index k = 0; k < n; ++k) spread(k) = std::pow(10.0, decades * static_cast<double>(k) / (n - 1));
  const Matrix similarity = svd.matrixU() * spread.asDiagonal() * svd.matrixV().transpose();
  const Matrix inverse = similarity.inverse();
  Matrix d = Matrix::Zero(p, m);
  if (index % 2 == 1)
    for (Index k = 0; k < d.size(); ++k) d.data()[k] = normal(rng);
  return StateSpace(similarity * a * inverse, similarity * b, c * inverse, d);
}

namespace {
// sigma_max(G(jw)) with G formed in long double (Gaussian elimination with partial pivoting on the
// exact double entries): near a lightly damped pole of a non-normal A, a double evaluation's error
// eps ||A|| ||(jw I - A)^-1|| reaches 1e-5 relative; 11 more bits keep it below 1e-8 here.
double dense_gain(const StateSpace& sys, double w) {
  using L = std::complex<long double>;
  const Index n = sys.states(), m = sys.inputs(), p = sys.outputs();
  std::vector<L> a(static_cast<std::size_t>(n * n)), x(static_cast<std::size_t>(n * m));
  for (Index i = 0; i < n; ++i) {
    for (Index j = 0; j < n; ++j) a[i * n + j] = L(-static_cast<long double>(sys.A(i, j)), 0.0L);
    a[i * n + i] += L(0.0L, static_cast<long double>(w));
    for (Index j = 0; j < m; ++j) x[i * m + j] = L(static_cast<long double>(sys.B(i, j)), 0.0L);
  }
  for (Index k = 0; k < n; ++k) {
    Index pivot = k;
    for (Index i = k + 1; i < n; ++i)
      if (std::abs(a[i * n + k]) > std::abs(a[pivot * n + k])) pivot = i;
    if (pivot != k) {
      for (Index j = 0; j < n; ++j) std::swap(a[k * n + j], a[pivot * n + j]);
      for (Index j = 0; j < m; ++j) std::swap(x[k * m + j], x[pivot * m + j]);
    }
    if (a[k * n + k] == L(0.0L, 0.0L)) return INFINITY;
    for (Index i = k + 1; i < n; ++i) {
      const L f = a[i * n + k] / a[k * n + k];
      for (Index j = k; j < n; ++j) a[i * n + j] -= f * a[k * n + j];
      for (Index j = 0; j < m; ++j) x[i * m + j] -= f * x[k * m + j];
    }
  }
  for (Index k = n - 1; k >= 0; --k) {
    for (Index j = 0; j < m; ++j) {
      L v = x[k * m + j];
      for (Index i = k + 1; i < n; ++i) v -= a[k * n + i] * x[i * m + j];
      x[k * m + j] = v / a[k * n + k];
    }
  }
  ComplexMatrix g(p, m);
  for (Index i = 0; i < p; ++i)
    for (Index j = 0; j < m; ++j) {
      L v(static_cast<long double>(sys.D(i, j)), 0.0L);
      for (Index k = 0; k < n; ++k) v += static_cast<long double>(sys.C(i, k)) * x[k * m + j];
      g(i, j) = Complex(static_cast<double>(v.real()), static_cast<double>(v.imag()));
    }
  return Eigen::JacobiSVD<ComplexMatrix>(g).singularValues()(0);
}

// Golden-section search for the largest gain on [lo, hi]; returns it and sets *at.
double refine_peak(const StateSpace& sys, double lo, double hi, double* at) {
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - r * (hi - lo), x2 = lo + r * (hi - lo);
  double f1 = dense_gain(sys, x1), f2 = dense_gain(sys, x2);
  for (int k = 0; k < 200 && hi - lo > 1e-16 * hi; ++k) {
    if (f1 < f2) {
      lo = x1, x1 = x2, f1 = f2, x2 = lo + r * (hi - lo), f2 = dense_gain(sys, x2);
    } else {
      hi = x2, x2 = x1, f2 = f1, x1 = hi - r * (hi - lo), f1 = dense_gain(sys, x1);
    }
  }
  *at = f1 > f2 ? x1 : x2;
  return std::max(f1, f2);
}
}  // namespace

double accurate_gain(const StateSpace& sys, double omega) { return dense_gain(sys, omega); }

double best_attained_gain(const StateSpace& sys, const std::vector<double>& hints, double* frequency) {
  double best = Eigen::JacobiSVD<Matrix>(sys.D).singularValues()(0), best_w = INFINITY;
  auto offer = [&](double g, double w) {
    if (g > best) best = g, best_w = w;
  };
  // refine_peak writes its argmax: called before offer reads it (argument order is unspecified).
  auto offer_peak = [&](double lo, double hi) {
    double at = 0.0;
    const double g = refine_peak(sys, lo, hi, &at);
    offer(g, at);
  };
  offer(dense_gain(sys, 0.0), 0.0);
  std::vector<double> grid;
  for (int k = 0; k <= 4000; ++k) grid.push_back(std::pow(10.0, -3.0 + 8.0 * k / 4000.0));
  std::vector<double> gains(grid.size());
  for (std::size_t k = 0; k < grid.size(); ++k) offer(gains[k] = dense_gain(sys, grid[k]), grid[k]);
  for (std::size_t k = 1; k + 1 < grid.size(); ++k)
    if (gains[k] >= gains[k - 1] && gains[k] >= gains[k + 1]) offer_peak(grid[k - 1], grid[k + 1]);
  Eigen::EigenSolver<Matrix> poles(sys.A, false);
  std::vector<double> centres = hints;
  for (Index i = 0; i < poles.eigenvalues().size(); ++i) {
    const Complex l = poles.eigenvalues()(i);
    if (l.imag() <= 0.0) continue;
    centres.push_back(l.imag());
    const double width = 50.0 * std::abs(l.real()) + 1e-9 * l.imag();
    offer_peak(std::max(0.0, l.imag() - width), l.imag() + width);
  }
  for (double w : hints) {
    if (!(w > 0.0) || !std::isfinite(w)) continue;
    offer(dense_gain(sys, w), w);
    offer_peak(w * (1.0 - 1e-6), w * (1.0 + 1e-6));
  }
  if (frequency) *frequency = best_w;
  return best;
}

}  // namespace dyra::oracle
