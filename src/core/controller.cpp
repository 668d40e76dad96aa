#include "dyra/core/controller.hpp"

#include <fmt/format.h>

#include <Eigen/LU>
#include <stdexcept>

#include "dyra/core/state_space.hpp"

namespace dyra {

void Controller::validate(const GeneralizedPlant& plant) const {
  const Index nk = A.rows();
  const Index nu = plant.controls();
  const Index ny = plant.measurements();
  check_size("controller A", nk, nk, A);
  check_size("controller B", nk, ny, B);
  check_size("controller C", nu, nk, C);
  check_size("controller D", nu, ny, D);
}

namespace {
Index checked_dof(const PdGains& g) {
  const Index n = g.Kp.size();
  if (n < 1) throw std::invalid_argument("PdGains: Kp is empty");
  check_size("PdGains Kd", n, 1, g.Kd.size(), 1);
  check_size("PdGains Kff", n, 1, g.Kff.size(), 1);
  return n;
}
}  // namespace

Controller make_pd(const PdGains& g) {
  const Index n = checked_dof(g);
  Controller k;
  k.A.resize(0, 0);
  k.B.resize(0, 5 * n);
  k.C.resize(n, 0);
  k.D = Matrix::Zero(n, 5 * n);
  k.D.block(0, 0, n, n) = (-g.Kp).asDiagonal();
  k.D.block(0, n, n, n) = (-g.Kd).asDiagonal();
  k.D.block(0, 2 * n, n, n) = g.Kp.asDiagonal();
  k.D.block(0, 3 * n, n, n) = g.Kd.asDiagonal();
  k.D.block(0, 4 * n, n, n) = g.Kff.asDiagonal();
  return k;
}

Controller make_filtered_pd(const PdGains& g, double tau) {
  const Index n = checked_dof(g);
  if (!(tau > 0.0)) throw std::invalid_argument(fmt::format("filtered PD: tau must be > 0, got {}", tau));
  Controller k;
  k.A = -Matrix::Identity(n, n) / tau;
  k.B = Matrix::Zero(n, 5 * n);
  k.B.block(0, n, n, n) = Matrix::Identity(n, n) / tau;
  k.B.block(0, 3 * n, n, n) = -Matrix::Identity(n, n) / tau;
  k.C = -Matrix(g.Kd.asDiagonal());
  k.D = Matrix::Zero(n, 5 * n);
  k.D.block(0, 0, n, n) = (-g.Kp).asDiagonal();
  k.D.block(0, 2 * n, n, n) = g.Kp.asDiagonal();
  k.D.block(0, 4 * n, n, n) = g.Kff.asDiagonal();
  return k;
}

StabilizingGains default_stabilizing_gains(const GeneralizedPlant& plant, const Controller& k0) {
  k0.validate(plant);
  StabilizingGains gains;
  if (k0.is_static()) {
    gains.FG = k0.D * plant.C31;
    gains.FK.resize(plant.measurements(), 0);
  } else {
    const double abscissa = spectral_abscissa(k0.A);
    if (!(abscissa < 0.0)) {
      throw std::invalid_argument(
          fmt::format("controller: A_K is not stable (spectral abscissa {}), so no default F_K = 0 exists; "
                      "give controller.FK (ny x nK) and controller.FG (nu x 2n)",
                      abscissa));
    }
    const Matrix dc_gain = k0.D - k0.C * k0.A.partialPivLu().solve(k0.B);
    gains.FG = dc_gain * plant.C31;
    gains.FK = Matrix::Zero(plant.measurements(), k0.states());
  }
  return gains;
}

}  // namespace dyra
