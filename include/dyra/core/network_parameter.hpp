#pragma once
// A nonlinear Youla parameter with an L2 gain bound by construction
// (docs/learning-inside-the-certified-set.md, "A network Q"):
//   x' = A_F x + B_F r,  z = C_F x,  s = N(z) - N(0),  x(0) = 0,
// F = (A_F, B_F, C_F) a stable, strictly proper filter bank and N a feedforward network
//   N(z) = W_L phi_L(... phi_1(W_1 z + b_1) ...) + b_L
// whose activations are 1-Lipschitz (tanh, relu, identity). Then |s(t)| <= Lip(N) |z(t)| at every t
// and ||s||_T <= Lip(N) ||F||_inf ||r||_T for every T: gamma_Q = Lip(N) ||F||_inf with
// Lip(N) <= prod ||W_i||_2. Both factors are computed here from the weights, never assumed.

#include <string>
#include <string_view>
#include <vector>

#include "dyra/core/continuous_parameter.hpp"
#include "dyra/core/state_space.hpp"

namespace dyra {

enum class Activation { kTanh, kRelu, kIdentity };
const char* to_string(Activation activation);
bool from_string(std::string_view text, Activation* activation);
std::string name_list(Activation);

struct NetworkLayer {
  Matrix W;
  Vector b;
  Activation activation = Activation::kTanh;
};

struct NetworkParameter {
  StateSpace filter;  // F: D must be zero (s must not depend on r directly)
  std::vector<NetworkLayer> layers;

  Index inputs() const { return filter.inputs(); }
  Index outputs() const { return layers.empty() ? 0 : layers.back().W.rows(); }
  Index states() const { return filter.states(); }
  // Sizes that chain (C_F's rows = W_1's columns, ...), finite entries, F strictly proper and stable
  // (every pole in the open left half-plane), at least one layer.
  bool IsValid(std::string* error) const;
};

struct NetworkGainBound {
  double lipschitz = 0.0;    // >= Lip(N): the product of the layers' spectral-norm bounds
  double filter_norm = 0.0;  // >= ||F||_inf (the H-infinity norm's upper end)
  double gain = 0.0;         // gamma_Q = lipschitz * filter_norm, rounded up
};
// Throws std::invalid_argument for an invalid network or a filter whose norm cannot be computed.
NetworkGainBound network_gain_bound(const NetworkParameter& q);

// An upper bound of ||W||_2: sigma_max from the SVD, raised by its backward-error bound (the
// computed value is exact for W + E with ||E||_2 <= p(k) eps ||W||_2; p(k) = 64 k^2 here, k the
// larger dimension, generous for the one-sided Jacobi SVD).
double spectral_norm_bound(ConstMatrixRef W);

// The linear strictly proper continuous Q (A, B, C, D = 0) as a network: F = (A, B, I), one
// identity layer W = C, b = 0. Throws std::invalid_argument for D != 0 or a discrete Q.
NetworkParameter network_from_linear(const StateSpace& q);

// The network as an operator for the simulation: references `q` (which must outlive it); N(0) is
// computed once, every evaluation uses the operator's own scratch (no allocation).
class NetworkOperator final : public ContinuousParameter {
 public:
  explicit NetworkOperator(const NetworkParameter& q);
  Index inputs() const override { return q_.inputs(); }
  Index outputs() const override { return q_.outputs(); }
  Index states() const override { return q_.states(); }
  void output(ConstVectorRef x, VectorRef s) override;
  void derivative(ConstVectorRef x, ConstVectorRef r, VectorRef xdot) override;
  // s = N(z) - N(0) for a filter output z.
  void evaluate(ConstVectorRef z, VectorRef s);

 private:
  void forward(ConstVectorRef z, VectorRef s);
  const NetworkParameter& q_;
  Vector z_, a_, b_, offset_;
};

}  // namespace dyra
