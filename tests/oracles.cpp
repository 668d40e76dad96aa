#include "oracles.hpp"

#include <Eigen/LU>

namespace dyra::oracle {

ComplexMatrix transfer(const Matrix& a, const Matrix& b, const Matrix& c, const Matrix& d, Complex s) {
  const Index n = a.rows();
  if (n == 0) return d.cast<Complex>();
  const ComplexMatrix resolvent = s * ComplexMatrix::Identity(n, n) - a.cast<Complex>();
  return c.cast<Complex>() * resolvent.partialPivLu().solve(b.cast<Complex>()) + d.cast<Complex>();
}

ComplexMatrix transfer(const StateSpace& sys, Complex s) { return transfer(sys.A, sys.B, sys.C, sys.D, s); }

StateSpace right_factors(const DualYoulaModel& model) {
  const GeneralizedPlant& p = model.plant();
  const Controller& k = model.controller();
  const Matrix& fg = model.gains().FG;
  const Matrix& fk = model.gains().FK;
  const Index nx = p.states(), nk = k.states(), nu = p.controls(), ny = p.measurements();
  StateSpace r;
  r.A = Matrix::Zero(nx + nk, nx + nk);
  r.A.topLeftCorner(nx, nx) = p.A11 + p.B13 * fg;
  r.A.bottomRightCorner(nk, nk) = k.A + k.B * fk;
  r.B = Matrix::Zero(nx + nk, nu + ny);
  r.B.topLeftCorner(nx, nu) = p.B13;
  r.B.bottomRightCorner(nk, ny) = k.B;
  r.C = Matrix::Zero(nu + ny, nx + nk);
  r.C.topLeftCorner(nu, nx) = fg;
  r.C.topRightCorner(nu, nk) = k.C + k.D * fk;
  r.C.bottomLeftCorner(ny, nx) = p.C31;
  r.C.bottomRightCorner(ny, nk) = fk;
  r.D = Matrix::Identity(nu + ny, nu + ny);
  r.D.topRightCorner(nu, ny) = k.D;
  return r;
}

StateSpace left_factors(const DualYoulaModel& model) {
  const StateSpace r = right_factors(model);
  const Matrix d_inv = r.D.inverse();
  StateSpace l;
  l.A = r.A - r.B * d_inv * r.C;
  l.B = r.B * d_inv;
  l.C = -d_inv * r.C;
  l.D = d_inv;
  return l;
}

namespace {
struct PlantBlocks {
  ComplexMatrix zw, zu, yw, yu;
};
PlantBlocks plant_blocks(const GeneralizedPlant& p, Complex s) {
  const Index nx = p.states();
  const ComplexMatrix resolvent = s * ComplexMatrix::Identity(nx, nx) - p.A11.cast<Complex>();
  const auto lu = resolvent.partialPivLu();
  const ComplexMatrix xw = lu.solve(p.B11.cast<Complex>());
  const ComplexMatrix xu = lu.solve(p.B13.cast<Complex>());
  PlantBlocks g;
  g.zw = p.C11.cast<Complex>() * xw + p.D11.cast<Complex>();
  g.zu = p.C11.cast<Complex>() * xu + p.D13.cast<Complex>();
  g.yw = p.C31.cast<Complex>() * xw + p.D31.cast<Complex>();
  g.yu = p.C31.cast<Complex>() * xu;
  return g;
}
}  // namespace

LftBlocks lft_blocks(const DualYoulaModel& model, double omega) {
  const Complex s(0.0, omega);
  const GeneralizedPlant& p = model.plant();
  const Index nu = p.controls(), ny = p.measurements();
  const PlantBlocks g = plant_blocks(p, s);
  const ComplexMatrix r = transfer(right_factors(model), s);
  const ComplexMatrix l = transfer(left_factors(model), s);
  const ComplexMatrix m0 = r.topLeftCorner(nu, nu);
  const ComplexMatrix u0 = r.topRightCorner(nu, ny);
  const ComplexMatrix m0_left = l.bottomRightCorner(ny, ny);  // M~0
  LftBlocks t;
  t.t11 = g.zw + g.zu * u0 * m0_left * g.yw;
  t.t12 = g.zu * m0;
  t.t21 = m0_left * g.yw;
  return t;
}

ComplexMatrix dual_youla_from_lft(const DualYoulaModel& model, ConstMatrixRef delta, double omega) {
  const LftBlocks t = lft_blocks(model, omega);
  const ComplexMatrix d = delta.cast<Complex>();
  const Index nz = t.t11.rows();
  const ComplexMatrix inner = ComplexMatrix::Identity(nz, nz) - t.t11 * d;
  return t.t21 * d * inner.partialPivLu().solve(t.t12);
}

ComplexMatrix uncertain_plant(const DualYoulaModel& model, ConstMatrixRef delta, double omega) {
  const PlantBlocks g = plant_blocks(model.plant(), Complex(0.0, omega));
  const ComplexMatrix d = delta.cast<Complex>();
  const Index nw = d.rows();
  const ComplexMatrix inner = ComplexMatrix::Identity(nw, nw) - d * g.zw;
  return g.yu + g.yw * inner.partialPivLu().solve(d * g.zu);
}

ComplexMatrix dual_youla_from_plant(const DualYoulaModel& model, ConstMatrixRef delta, double omega) {
  const Index nu = model.plant().controls(), ny = model.plant().measurements();
  const ComplexMatrix r = transfer(right_factors(model), Complex(0.0, omega));
  const ComplexMatrix m0 = r.topLeftCorner(nu, nu), u0 = r.topRightCorner(nu, ny);
  const ComplexMatrix n0 = r.bottomLeftCorner(ny, nu), v0 = r.bottomRightCorner(ny, ny);
  const ComplexMatrix g = uncertain_plant(model, delta, omega);
  const ComplexMatrix lhs = v0 - g * u0;
  return lhs.partialPivLu().solve(g * m0 - n0);
}

}  // namespace dyra::oracle
