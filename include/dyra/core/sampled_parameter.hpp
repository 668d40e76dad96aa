#pragma once
// A Youla parameter run at sampling instants, s_k = Q(r_k) held over [t_k, t_k + h), for the loop in
// which J runs in continuous time (simulation.hpp, simulate_sampled_q): a linear Q discretized by ZOH,
// or any causal operator, e.g. a learner. GainTank wraps one and makes its l2 gain bound true by
// construction (docs/learning-inside-the-certified-set.md, "A run-time gain tank"): with budget
// beta and gain gamma_Q, each s_k = sigma_k s_hat_k, sigma_k in [0, 1] the largest value with
//   ||s_k||^2 h <= E(t_k) = beta + gamma_Q^2 int_0^t_k ||r||^2 - sum_{j<k} ||s_j||^2 h_j,
// so int_0^t ||s||^2 <= gamma_Q^2 int_0^t ||r||^2 + beta at every t, whatever the wrapped Q does.

#include <vector>

#include "dyra/core/state_space.hpp"

namespace dyra {

struct SampleInstant {
  double t = 0.0, h = 0.0;    // the instant and the period s is held for
  double input_energy = 0.0;  // int_0^t ||r||^2, integrated with the loop
};

class SampledParameter {
 public:
  virtual ~SampledParameter() = default;
  virtual Index inputs() const = 0;
  virtual Index outputs() const = 0;
  virtual void reset() = 0;
  // s_k from r_k; advances the operator's state to the next instant.
  virtual void step(const SampleInstant& at, ConstVectorRef r, VectorRef s) = 0;
};

// x[k+1] = A x[k] + B r[k], s[k] = C x[k] + D r[k] (a discrete StateSpace), from x = 0.
class LinearSampledParameter final : public SampledParameter {
 public:
  explicit LinearSampledParameter(StateSpace q);
  Index inputs() const override { return q_.inputs(); }
  Index outputs() const override { return q_.outputs(); }
  void reset() override { x_.setZero(); }
  void step(const SampleInstant& at, ConstVectorRef r, VectorRef s) override;

 private:
  StateSpace q_;
  Vector x_, next_;
};

struct GainTankRecord {
  double t = 0.0, scale = 1.0;  // sigma_k
  double level = 0.0;           // E(t_k) before s_k is spent
  double output_energy = 0.0;   // sum_{j<=k} ||s_j||^2 h_j
  double input_energy = 0.0;    // int_0^t_k ||r||^2
  double output_norm = 0.0;     // ||s_k|| after scaling
};

class GainTank final : public SampledParameter {
 public:
  // `inner` is referenced and must outlive the tank. gain >= 0, budget >= 0 (finite).
  GainTank(SampledParameter& inner, double gain, double budget);
  Index inputs() const override { return inner_.inputs(); }
  Index outputs() const override { return inner_.outputs(); }
  void reset() override;
  void step(const SampleInstant& at, ConstVectorRef r, VectorRef s) override;

  double gain() const { return gain_; }
  double budget() const { return budget_; }
  // One record per instant since reset (reserved for `expected_samples`: no allocation per step).
  const std::vector<GainTankRecord>& records() const { return records_; }
  void reserve(std::size_t expected_samples) { records_.reserve(expected_samples); }
  long scaled_samples() const { return scaled_; }  // instants with sigma_k < 1
  double min_scale() const { return min_scale_; }

 private:
  SampledParameter& inner_;
  double gain_, budget_;
  double spent_ = 0.0;
  long scaled_ = 0;
  double min_scale_ = 1.0;
  std::vector<GainTankRecord> records_;
};

}  // namespace dyra
