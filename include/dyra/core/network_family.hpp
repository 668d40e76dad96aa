#pragma once
// Network Qs for the design search (dyra design with family "network"), as q_parameterization.hpp
// is for linear ones, and their projection onto the certified set gamma_Q gamma <= rho.
//
// F is one first-order low-pass p / (s + p) per row j of r that the family uses, on r_j / sigma_j:
// sigma_j is the row's RMS under K0 on the training cases (measured by the caller), so the network
// sees signals of unit size; rows with sigma_j = 0 (a reference that never moves) are left out, and
// with feedback_only only r_fb (the first 2n rows) is used. N is one hidden tanh layer of `hidden`
// units and a linear output layer. A point theta in [-1, 1]^dimension() holds W1 (hidden x rows),
// b1 (hidden) and W2 (n x hidden, times output_gain), row by row in that order.

#include <string>

#include "dyra/core/network_parameter.hpp"

namespace dyra {

struct NetworkFamily {
  int dof = 0;
  int hidden = 6;
  double filter_pole = 50.0;  // rad/s
  bool feedback_only = false;
  Vector row_scale;          // sigma_j for the 5n rows of r (>= 0)
  double output_gain = 1.0;  // W2's box

  bool IsValid(std::string* error) const;
  Index rows_used() const;
  int dimension() const;
  StateSpace filter() const;
  NetworkParameter build(const double* theta) const;  // values outside [-1, 1] are clamped
};

// The network scaled onto the certified set: W_L <- W_L min(1, rho / (gamma gamma_Q)), so that
// gamma_Q gamma <= rho; `filter_norm` is network_gain_bound's for this filter (computed once).
struct ProjectedNetwork {
  NetworkParameter q;
  NetworkGainBound bound;  // after the scaling
  double raw_gain = 0.0;   // gamma_Q before
  double scale = 1.0;
  double loop_norm = 0.0;  // gamma bound.gain <= rho
};
ProjectedNetwork project_onto_certified_set(NetworkParameter q, double filter_norm, double gamma, double rho);

}  // namespace dyra
