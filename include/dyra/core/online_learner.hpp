#pragma once
// An online learner for the loop with J in continuous time and Q at the sampling instants
// (simulate_sampled_q), to run behind a GainTank (sampled_parameter.hpp): the tank makes its gain
// bound true whatever the learner does, so the loop stays certified while it learns.
//
// It learns a feedforward s_k = Theta phi_k on features of the reference rows of r (r_ff = (q_d,
// q'_d, q''_d)): phi = (1, q_d, q'_d, q''_d, sin q_d, cos q_d), 5n + 1 numbers. In J, r_pos = q -
// P s with P the nominal channel from s to q (J's x_a, `model`), so the learner knows the tracking
// error exactly: e = q_d - q = q_d - r_pos - P s, with its own copy of x_a run on the s it gave.
// Every `period` samples Theta takes a normalized filtered-regressor LMS step (FxLMS) on the mean of
// e' e / 2 over the period: de / dTheta_ij = -P(e_i phi_j) for slowly varying Theta, so
//   Theta_ij += rate sum_k e_k' G_ij,k / (eps + sum_k |G_k|^2),  G_ij = P(e_i phi_j) (ZOH at ts).
// No allocation per step.

#include <vector>

#include "dyra/core/dual_youla.hpp"
#include "dyra/core/sampled_parameter.hpp"

namespace dyra {

struct OnlineLearnerOptions {
  double rate = 0.5;  // the normalized step, in (0, 2)
  int period = 20;    // samples per update (>= 1)
  bool IsValid(std::string* error) const;
};

class OnlineLearner final : public SampledParameter {
 public:
  // `ts` is the loop's sampling time (the learner's P is discretized at it). Throws
  // std::invalid_argument for invalid options or ts.
  OnlineLearner(const DualYoulaModel& model, double ts, OnlineLearnerOptions options = {});
  Index inputs() const override { return 5 * n_; }
  Index outputs() const override { return n_; }
  void reset() override;
  void step(const SampleInstant& at, ConstVectorRef r, VectorRef s) override;

  const Matrix& weights() const { return theta_; }  // Theta, n x (5n + 1)
  int updates() const { return updates_; }
  static Index features(Index n) { return 5 * n + 1; }

 private:
  Index n_, na_, m_;
  OnlineLearnerOptions options_;
  Matrix ad_, bd_, cq_;  // P at ts: x[k+1] = ad x[k] + bd s[k], P s = cq x
  Matrix theta_;
  Vector xa_, xa_next_, phi_, e_, u_;
  Matrix filtered_, filtered_next_;  // the states of G_ij, na x (n m), column block (i, j)
  Matrix step_;                      // the period's accumulated sum_k e_k' G_ij,k, n x m
  double energy_ = 0.0;              // the period's sum_k |G_k|^2
  int in_period_ = 0, updates_ = 0;
};

}  // namespace dyra
