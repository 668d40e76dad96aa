#include "dyra/core/sampled_parameter.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dyra {

LinearSampledParameter::LinearSampledParameter(StateSpace q) : q_(std::move(q)) {
  q_.validate();
  x_.setZero(q_.states());
  next_.setZero(q_.states());
}

void LinearSampledParameter::step(const SampleInstant&, ConstVectorRef r, VectorRef s) {
  s.noalias() = q_.D * r;
  if (q_.states() == 0) return;
  s.noalias() += q_.C * x_;
  next_.noalias() = q_.A * x_;
  next_.noalias() += q_.B * r;
  x_.swap(next_);
}

GainTank::GainTank(SampledParameter& inner, double gain, double budget) : inner_(inner), gain_(gain), budget_(budget) {
  if (!(std::isfinite(gain) && gain >= 0.0))
    throw std::invalid_argument(fmt::format("gain tank: gain {}: expected a finite number >= 0", gain));
  if (!(std::isfinite(budget) && budget >= 0.0))
    throw std::invalid_argument(fmt::format("gain tank: budget {}: expected a finite number >= 0", budget));
}

void GainTank::reset() {
  inner_.reset();
  spent_ = 0.0;
  scaled_ = 0;
  min_scale_ = 1.0;
  records_.clear();
}

void GainTank::step(const SampleInstant& at, ConstVectorRef r, VectorRef s) {
  inner_.step(at, r, s);
  GainTankRecord rec;
  rec.t = at.t;
  rec.input_energy = at.input_energy;
  rec.level = std::max(0.0, budget_ + gain_ * gain_ * at.input_energy - spent_);
  const double cost = s.squaredNorm() * at.h;
  double scale = 1.0;
  if (!std::isfinite(cost)) {
    scale = 0.0;  // a non-finite candidate is never passed on
  } else if (cost > rec.level) {
    // sigma^2 cost <= level; the square root is rounded down by one ulp so that rounding never
    // spends more than the level.
    scale = std::nextafter(std::sqrt(rec.level / cost), 0.0);
  }
  if (scale < 1.0) {
    ++scaled_;
    min_scale_ = std::min(min_scale_, scale);
    if (scale == 0.0)
      s.setZero();
    else
      s *= scale;
  }
  spent_ += s.squaredNorm() * at.h;
  rec.output_norm = s.norm();
  rec.scale = scale;
  rec.output_energy = spent_;
  records_.push_back(rec);
}

}  // namespace dyra
