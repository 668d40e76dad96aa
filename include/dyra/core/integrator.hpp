#pragma once
// The Bogacki-Shampine 3(2) pair (MATLAB's ode23, the paper's solver for Figure 9): third-order
// steps with an embedded second-order error estimate, first-same-as-last, adaptive step size.

#include <cmath>
#include <limits>

#include "dyra/core/fwd.hpp"

namespace dyra {

struct IntegratorOptions {
  // Per component: |error| <= absolute + relative max(|y|, |y_new|). The defaults keep the P560's
  // Figure 9 error norm within 2e-6 relative of a run at 1e-7 / 1e-9 at half the cost.
  double relative_tolerance = 1e-6;
  double absolute_tolerance = 1e-8;
  double min_step = 1e-12;  // relative to max(1, |t|): below it the integration fails
  double max_step = std::numeric_limits<double>::infinity();
};

enum class IntegrationStatus {
  kOk,
  kStepTooSmall,  // the error test could not be met above min_step (a singularity or a blow-up)
  kNonFinite,     // the state became NaN or inf
};
const char* to_string(IntegrationStatus status);

struct IntegratorStatistics {
  long steps = 0, rejected = 0, evaluations = 0;
};

// Caller-owned stages, sized once for a state dimension: no allocation while stepping.
class BogackiShampine {
 public:
  explicit BogackiShampine(Index size = 0) { resize(size); }
  void resize(Index size);
  Index size() const { return k1_.size(); }

  // One step of size h from (t, y) without error control (for convergence tests); `f(t, y, dy)`.
  // Returns the error estimate's weighted max norm (<= 1: within tolerance).
  template <typename F>
  double step(F&& f, double t, const Vector& y, double h, Vector& y_new, const IntegratorOptions& options,
              bool have_k1 = false);

  // Integrates from t0 to t1 exactly (the last step is clipped), adapting h (in: the first try;
  // out: the step to try next). y is overwritten with y(t1).
  template <typename F>
  IntegrationStatus integrate(F&& f, double t0, double t1, Vector& y, double& h, const IntegratorOptions& options,
                              IntegratorStatistics& stats);

 private:
  Vector k1_, k2_, k3_, k4_, stage_, y_new_;
};

template <typename F>
double BogackiShampine::step(F&& f, double t, const Vector& y, double h, Vector& y_new,
                             const IntegratorOptions& options, bool have_k1) {
  if (!have_k1) f(t, y, k1_);
  stage_ = y + (0.5 * h) * k1_;
  f(t + 0.5 * h, stage_, k2_);
  stage_ = y + (0.75 * h) * k2_;
  f(t + 0.75 * h, stage_, k3_);
  y_new = y + h * ((2.0 / 9.0) * k1_ + (1.0 / 3.0) * k2_ + (4.0 / 9.0) * k3_);
  f(t + h, y_new, k4_);
  double error = 0.0;
  for (Index i = 0; i < y.size(); ++i) {
    const double e = h * (-5.0 / 72.0 * k1_(i) + 1.0 / 12.0 * k2_(i) + 1.0 / 9.0 * k3_(i) - 0.125 * k4_(i));
    const double scale =
        options.absolute_tolerance + options.relative_tolerance * std::max(std::abs(y(i)), std::abs(y_new(i)));
    const double ratio = std::abs(e) / scale;
    if (!(ratio <= error)) error = std::isnan(ratio) ? std::numeric_limits<double>::infinity() : ratio;
  }
  return error;
}

template <typename F>
IntegrationStatus BogackiShampine::integrate(F&& f, double t0, double t1, Vector& y, double& h,
                                             const IntegratorOptions& options, IntegratorStatistics& stats) {
  double t = t0;
  bool have_k1 = false;
  if (!(h > 0.0) || !std::isfinite(h)) h = std::min(t1 - t0, options.max_step);
  while (t < t1) {
    const double floor = options.min_step * std::max(1.0, std::abs(t));
    const bool last = t + h >= t1 - 1e-14 * std::max(1.0, std::abs(t1));
    const double step_h = std::min(last ? t1 - t : h, options.max_step);
    const double error = step(f, t, y, step_h, y_new_, options, have_k1);
    stats.evaluations += have_k1 ? 3 : 4;
    have_k1 = true;  // k1 at (t, y) stays valid after a rejection
    if (error <= 1.0) {
      t = last ? t1 : t + step_h;
      y.swap(y_new_);
      k1_.swap(k4_);  // first same as last
      ++stats.steps;
      if (!y.allFinite()) return IntegrationStatus::kNonFinite;
      const double grow = error > 0.0 ? std::min(5.0, 0.9 * std::cbrt(1.0 / error)) : 5.0;
      // A clipped last step says little about the next; keep the unclipped proposal then.
      if (!last || step_h >= h) h = std::min(step_h * grow, options.max_step);
    } else {
      ++stats.rejected;
      const double shrink = std::isfinite(error) ? std::max(0.2, 0.9 * std::cbrt(1.0 / error)) : 0.2;
      h = step_h * shrink;
      if (h < floor) return y_new_.allFinite() ? IntegrationStatus::kStepTooSmall : IntegrationStatus::kNonFinite;
    }
  }
  return IntegrationStatus::kOk;
}

}  // namespace dyra
