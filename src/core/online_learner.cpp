#include "dyra/core/online_learner.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "dyra/core/discrete.hpp"

namespace dyra {

bool OnlineLearnerOptions::IsValid(std::string* error) const {
  if (!(rate > 0.0 && rate < 2.0)) {
    if (error) *error = fmt::format("learner rate {}: expected a normalized step in (0, 2)", rate);
    return false;
  }
  if (period < 1 || period > 1000000) {
    if (error) *error = fmt::format("learner period {}: expected 1 to 1e6 samples per update", period);
    return false;
  }
  return true;
}

OnlineLearner::OnlineLearner(const DualYoulaModel& model, double ts, OnlineLearnerOptions options) : options_(options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("online learner: " + error);
  if (!(std::isfinite(ts) && ts > 0.0))
    throw std::invalid_argument(fmt::format("online learner: ts = {}: expected a sampling time > 0", ts));
  const GeneralizedPlant& plant = model.plant();
  n_ = model.inputs();
  na_ = plant.states();
  m_ = features(n_);
  if (model.outputs() != 5 * n_)
    throw std::invalid_argument(
        "online learner: expected the manipulator's measurements y = (q, q', q_d, q'_d, q''_d)");
  const StateSpace p(model.factor_dynamics(), plant.B13, plant.C31.topRows(n_), Matrix::Zero(n_, n_));
  const StateSpace d = zoh_discretize(p, ts);
  ad_ = d.A;
  bd_ = d.B;
  cq_ = d.C;
  theta_.setZero(n_, m_);
  xa_.setZero(na_);
  xa_next_.setZero(na_);
  phi_.setZero(m_);
  e_.setZero(n_);
  u_.setZero(n_);
  filtered_.setZero(na_, n_ * m_);
  filtered_next_.setZero(na_, n_ * m_);
  step_.setZero(n_, m_);
}

void OnlineLearner::reset() {
  theta_.setZero();
  xa_.setZero();
  filtered_.setZero();
  step_.setZero();
  energy_ = 0.0;
  in_period_ = 0;
  updates_ = 0;
}

void OnlineLearner::step(const SampleInstant&, ConstVectorRef r, VectorRef s) {
  const Index n = n_;
  const auto r_pos = r.head(n);
  const auto q_d = r.segment(2 * n, n), qd_d = r.segment(3 * n, n), qdd_d = r.segment(4 * n, n);
  phi_(0) = 1.0;
  phi_.segment(1, n) = q_d;
  phi_.segment(1 + n, n) = qd_d;
  phi_.segment(1 + 2 * n, n) = qdd_d;
  phi_.segment(1 + 3 * n, n) = q_d.array().sin().matrix();
  phi_.segment(1 + 4 * n, n) = q_d.array().cos().matrix();
  // The tracking error now: e = q_d - r_pos - P s, P s from the learner's x_a.
  e_.noalias() = q_d - r_pos;
  e_.noalias() -= cq_ * xa_;
  // G_ij at this instant, and the period's gradient sums.
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < m_; ++j) {
      const auto g = filtered_.col(i * m_ + j);
      u_.noalias() = cq_ * g;
      step_(i, j) += e_.dot(u_);
      energy_ += u_.squaredNorm();
    }
  if (++in_period_ == options_.period) {
    theta_ += (options_.rate / (1e-12 + energy_)) * step_;
    step_.setZero();
    energy_ = 0.0;
    in_period_ = 0;
    ++updates_;
  }
  s.noalias() = theta_ * phi_;
  // Advance x_a on the s given, and each G_ij on e_i phi_j (held over the period, as s is).
  xa_next_.noalias() = ad_ * xa_;
  xa_next_.noalias() += bd_ * s;
  xa_.swap(xa_next_);
  filtered_next_.noalias() = ad_ * filtered_;
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < m_; ++j) filtered_next_.col(i * m_ + j) += bd_.col(i) * phi_(j);
  filtered_.swap(filtered_next_);
}

}  // namespace dyra
