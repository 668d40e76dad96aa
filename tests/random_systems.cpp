#include "random_systems.hpp"

#include <Eigen/LU>
#include <cmath>

namespace dyra::oracle {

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

}  // namespace dyra::oracle
