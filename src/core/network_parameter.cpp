#include "dyra/core/network_parameter.hpp"

#include <fmt/format.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "dyra/core/hinf.hpp"

namespace dyra {

bool NetworkParameter::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  const StateSpace& f = filter;
  if (f.A.rows() != f.A.cols() || f.B.rows() != f.A.rows() || f.C.cols() != f.A.rows())
    return fail(fmt::format("the filter's A {}x{}, B {}x{}, C {}x{} do not fit together", f.A.rows(), f.A.cols(),
                            f.B.rows(), f.B.cols(), f.C.rows(), f.C.cols()));
  if (f.states() == 0) return fail("the filter has no states; expected a stable, strictly proper filter bank");
  if (f.D.size() != 0 && (f.D.rows() != f.C.rows() || f.D.cols() != f.B.cols() || f.D.cwiseAbs().maxCoeff() != 0.0))
    return fail("the filter's D is not zero; expected a strictly proper filter (s must not depend on r directly)");
  if (!f.A.allFinite() || !f.B.allFinite() || !f.C.allFinite()) return fail("the filter has a non-finite entry");
  EigenvalueSolver eig(f.states());
  if (!eig.compute(f.A)) return fail("the filter's poles could not be computed");
  const double abscissa = eig.eigenvalues().real().maxCoeff();
  if (!(abscissa < 0.0)) return fail(fmt::format("the filter is not stable (a pole with real part {:.6g})", abscissa));
  if (layers.empty()) return fail("no layers; expected at least one");
  Index width = f.outputs();
  for (std::size_t k = 0; k < layers.size(); ++k) {
    const NetworkLayer& l = layers[k];
    if (l.W.cols() != width)
      return fail(fmt::format("layer {}: W has {} columns; expected {} (the {}'s outputs)", k + 1, l.W.cols(), width,
                              k == 0 ? "filter" : "previous layer"));
    if (l.W.rows() == 0) return fail(fmt::format("layer {}: W has no rows", k + 1));
    if (l.b.size() != l.W.rows())
      return fail(fmt::format("layer {}: b has {} entries; expected {} (W's rows)", k + 1, l.b.size(), l.W.rows()));
    if (!l.W.allFinite() || !l.b.allFinite()) return fail(fmt::format("layer {}: a non-finite weight", k + 1));
    width = l.W.rows();
  }
  return true;
}

double spectral_norm_bound(ConstMatrixRef W) {
  if (W.size() == 0) return 0.0;
  const double sigma = Eigen::JacobiSVD<Matrix>(W).singularValues()(0);
  const double k = static_cast<double>(std::max(W.rows(), W.cols()));
  const double raised = sigma * (1.0 + 64.0 * k * k * std::numeric_limits<double>::epsilon());
  // The Frobenius norm is a bound too; below sigma's raised value only for rank-one W.
  return std::nextafter(std::min(raised, W.norm() * (1.0 + 4.0 * k * std::numeric_limits<double>::epsilon())),
                        std::numeric_limits<double>::infinity());
}

NetworkGainBound network_gain_bound(const NetworkParameter& q) {
  std::string error;
  if (!q.IsValid(&error)) throw std::invalid_argument("network Q: " + error);
  NetworkGainBound g;
  g.lipschitz = 1.0;
  for (const NetworkLayer& l : q.layers)
    g.lipschitz = std::nextafter(g.lipschitz * spectral_norm_bound(l.W), std::numeric_limits<double>::infinity());
  HinfOptions options;
  options.tolerance = 1e-10;
  StateSpace f = q.filter;
  f.D = Matrix::Zero(f.C.rows(), f.B.cols());
  const HinfSummary h = hinf_norm(f, options);
  if (h.status != HinfStatus::kStable || !std::isfinite(h.value))
    throw std::invalid_argument(
        fmt::format("network Q: the filter's H-infinity norm could not be computed ({})", to_string(h.status)));
  // value <= ||F||_inf <= (1 + tolerance) value.
  g.filter_norm = std::nextafter(h.value * (1.0 + 2.0 * options.tolerance), std::numeric_limits<double>::infinity());
  g.gain = std::nextafter(g.lipschitz * g.filter_norm, std::numeric_limits<double>::infinity());
  return g;
}

NetworkParameter network_from_linear(const StateSpace& q) {
  q.validate();
  if (q.D.size() > 0 && q.D.cwiseAbs().maxCoeff() != 0.0)
    throw std::invalid_argument("network Q from a linear Q: D is not zero; expected a strictly proper Q");
  NetworkParameter n;
  n.filter.A = q.A;
  n.filter.B = q.B;
  n.filter.C = Matrix::Identity(q.states(), q.states());
  n.filter.D = Matrix::Zero(q.states(), q.inputs());
  n.layers.push_back({q.C, Vector::Zero(q.outputs()), Activation::kIdentity});
  return n;
}

NetworkOperator::NetworkOperator(const NetworkParameter& q) : q_(q) {
  std::string error;
  if (!q.IsValid(&error)) throw std::invalid_argument("network Q: " + error);
  Index widest = q.filter.outputs();
  for (const NetworkLayer& l : q.layers) widest = std::max(widest, l.W.rows());
  z_.setZero(q.filter.outputs());
  a_.setZero(widest);
  b_.setZero(widest);
  offset_.setZero(q.outputs());
  Vector s(q.outputs());
  forward(Vector::Zero(q.filter.outputs()), s);
  offset_ = s;
}

void NetworkOperator::forward(ConstVectorRef z, VectorRef s) {
  const std::size_t last = q_.layers.size() - 1;
  Vector* in = &a_;
  Vector* out = &b_;
  in->head(z.size()) = z;
  Index width = z.size();
  for (std::size_t k = 0; k <= last; ++k) {
    const NetworkLayer& l = q_.layers[k];
    const Index rows = l.W.rows();
    auto y = out->head(rows);
    y.noalias() = l.W * in->head(width);
    y += l.b;
    switch (l.activation) {
      case Activation::kTanh:
        y = y.array().tanh();
        break;
      case Activation::kRelu:
        y = y.cwiseMax(0.0);
        break;
      case Activation::kIdentity:
        break;
    }
    std::swap(in, out);
    width = rows;
  }
  s = in->head(width);
}

void NetworkOperator::evaluate(ConstVectorRef z, VectorRef s) {
  forward(z, s);
  s -= offset_;
}

void NetworkOperator::output(ConstVectorRef x, VectorRef s) {
  z_.noalias() = q_.filter.C * x;
  evaluate(z_, s);
}

void NetworkOperator::derivative(ConstVectorRef x, ConstVectorRef r, VectorRef xdot) {
  xdot.noalias() = q_.filter.A * x;
  xdot.noalias() += q_.filter.B * r;
}

}  // namespace dyra
