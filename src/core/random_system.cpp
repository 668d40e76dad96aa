#include "dyra/core/random_system.hpp"

#include <Eigen/QR>
#include <cmath>

namespace dyra {

namespace {

Matrix masked_gaussian(RandomStream& stream, Index rows, Index cols) {
  Matrix m(rows, cols);
  for (Index j = 0; j < cols; ++j)
    for (Index i = 0; i < rows; ++i) {
      const double value = stream.normal();
      m(i, j) = stream.uniform() < 0.25 ? 0.0 : value;
    }
  return m;
}

// A Haar-distributed orthogonal matrix: QR of a Gaussian with the signs of diag R fixed.
Matrix haar_orthogonal(RandomStream& stream, Index n) {
  Matrix g(n, n);
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < n; ++i) g(i, j) = stream.normal();
  Eigen::HouseholderQR<Matrix> qr(g);
  Matrix q = qr.householderQ();
  const Matrix r = qr.matrixQR();
  for (Index j = 0; j < n; ++j)
    if (r(j, j) < 0.0) q.col(j) = -q.col(j);
  return q;
}

}  // namespace

StateSpace random_stable_system(RandomStream& stream, Index order, Index inputs, Index outputs) {
  Matrix a = Matrix::Zero(order, order);
  double previous_real = 0.0;
  bool have_real = false;
  for (Index i = 0; i < order;) {
    if (order - i >= 2 && stream.uniform() < 0.5) {
      const double re = -std::exp(stream.normal());
      const double im = 3.0 * std::exp(stream.normal());
      a(i, i) = re;
      a(i + 1, i + 1) = re;
      a(i, i + 1) = im;
      a(i + 1, i) = -im;
      i += 2;
    } else {
      const bool repeat = have_real && stream.uniform() < 0.05;
      const double p = repeat ? previous_real : -std::exp(stream.normal());
      a(i, i) = p;
      previous_real = p;
      have_real = true;
      i += 1;
    }
  }
  const Matrix t = haar_orthogonal(stream, order);
  StateSpace sys;
  sys.A = t * a * t.transpose();
  sys.B = masked_gaussian(stream, order, inputs);
  sys.C = masked_gaussian(stream, outputs, order);
  sys.D = masked_gaussian(stream, outputs, inputs);
  return sys;
}

}  // namespace dyra
