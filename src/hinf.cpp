#include "dyra/hinf.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace dyra {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = std::numeric_limits<double>::epsilon();
}  // namespace

const char* to_string(HinfStatus status) {
  switch (status) {
    case HinfStatus::kNotRun:
      return "not_run";
    case HinfStatus::kStable:
      return "stable";
    case HinfStatus::kUnstable:
      return "unstable";
    case HinfStatus::kFailed:
      return "failed";
  }
  return "unknown";
}

bool HinfOptions::IsValid(std::string* error) const {
  auto fail = [&](std::string message) {
    if (error) *error = std::move(message);
    return false;
  };
  if (!(tolerance > 0.0 && tolerance < 0.1))
    return fail(fmt::format("hinf.tolerance: expected 0 < value < 0.1, got {}", tolerance));
  if (!(stability_margin >= 0.0 && stability_margin < 1e-2))
    return fail(fmt::format("hinf.stability_margin: expected 0 <= value < 1e-2, got {}", stability_margin));
  if (!(imaginary_tolerance > 0.0 && imaginary_tolerance < 1e-2))
    return fail(fmt::format("hinf.imaginary_tolerance: expected 0 < value < 1e-2, got {}", imaginary_tolerance));
  if (max_iterations < 1) return fail(fmt::format("hinf.max_iterations: expected >= 1, got {}", max_iterations));
  return true;
}

HinfSolver::HinfSolver(HinfOptions options) : options_(options) {
  candidates_.reserve(256);
  std::string error;
  if (!options_.IsValid(&error)) throw std::invalid_argument("HinfOptions: " + error);
}

void HinfSolver::build_hamiltonian(const StateSpace& sys, double gamma) {
  const Index n = sys.states();
  const Index m = sys.inputs();
  hamiltonian_.resize(2 * n, 2 * n);
  auto h11 = hamiltonian_.topLeftCorner(n, n);
  auto h12 = hamiltonian_.topRightCorner(n, n);
  auto h21 = hamiltonian_.bottomLeftCorner(n, n);
  auto h22 = hamiltonian_.bottomRightCorner(n, n);
  if (sys.D.isZero(0.0)) {
    h11 = sys.A;
    // The scalar in front folds into the product (no temporary).
    h12.noalias() = (1.0 / gamma) * sys.B * sys.B.transpose();
    h21.noalias() = (-1.0 / gamma) * sys.C.transpose() * sys.C;
  } else {
    // R = D^T D - gamma^2 I is negative definite for gamma > sigma_max(D).
    scratch_.noalias() = sys.D.transpose() * sys.D;
    scratch_ *= -1.0;
    scratch_.diagonal().array() += gamma * gamma;  // -R
    ldlt_.compute(scratch_);
    r_inverse_.setIdentity(m, m);
    ldlt_.solveInPlace(r_inverse_);
    r_inverse_ *= -1.0;  // R^-1
    b_rinv_.noalias() = sys.B * r_inverse_;
    product_.noalias() = sys.D.transpose() * sys.C;
    h11 = sys.A;
    h11.noalias() -= b_rinv_ * product_;
    h12.noalias() = -gamma * b_rinv_ * sys.B.transpose();
    // C^T (D D^T - gamma^2 I)^-1 C = C^T (D R^-1 D^T - I) C / gamma^2, with no p x p solve.
    product_.noalias() = sys.D * r_inverse_;
    inner_.noalias() = product_ * sys.D.transpose();
    inner_.diagonal().array() -= 1.0;
    product_.noalias() = inner_ * sys.C;
    h21.noalias() = sys.C.transpose() * product_;
    h21 /= gamma;
  }
  h22 = -h11.transpose();
}

bool HinfSolver::imaginary_axis_frequencies(const StateSpace& sys, double gamma, std::vector<double>& out) {
  build_hamiltonian(sys, gamma);
  hamiltonian_solver_.compute(hamiltonian_, false);
  if (hamiltonian_solver_.info() != Eigen::Success) return false;
  const double scale = hamiltonian_.cwiseAbs().rowwise().sum().maxCoeff();
  const double floor = 100.0 * kEps * scale;
  // w = 0 always bounds the first interval: sigma can exceed gamma on [0, w_1) with one crossing.
  out.assign(1, 0.0);
  hamiltonian_has_zero_candidate_ = false;
  const auto& ev = hamiltonian_solver_.eigenvalues();
  for (Index i = 0; i < ev.size(); ++i) {
    const double re = ev[i].real(), im = ev[i].imag();
    if (im < 0.0) continue;  // eigenvalues come in conjugate pairs
    if (std::abs(re) <= options_.imaginary_tolerance * std::abs(ev[i]) + floor) {
      out.push_back(im);
      if (im == 0.0) hamiltonian_has_zero_candidate_ = true;
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return true;
}

double HinfSolver::best_over_candidates(const std::vector<double>& c, double* best_frequency) {
  double best = -kInf;
  auto consider = [&](double w) {
    const double g = response_.max_singular_value(w);
    if (g > best) {
      best = g;
      *best_frequency = w;
    }
  };
  for (std::size_t i = 0; i < c.size(); ++i) {
    consider(c[i]);
    if (i + 1 < c.size()) {
      const double lo = c[i], hi = c[i + 1];
      consider(lo > 0.0 ? std::sqrt(lo * hi) : 0.5 * hi);
    }
  }
  return best;
}

HinfSummary HinfSolver::norm(const StateSpace& sys) {
  sys.validate();
  HinfSummary summary;
  summary.options = options_;
  if (sys.states() == 0) {
    summary.status = HinfStatus::kStable;
    summary.value = max_singular_value(ConstMatrixRef(sys.D));
    summary.peak_frequency = kInf;
    summary.spectral_abscissa = -kInf;
    return summary;
  }
  pole_solver_.compute(sys.A, false);
  if (pole_solver_.info() != Eigen::Success) {
    summary.status = HinfStatus::kFailed;
    return summary;
  }
  summary.spectral_abscissa = pole_solver_.eigenvalues().real().maxCoeff();
  if (!(summary.spectral_abscissa < -options_.stability_margin * sys.A.norm())) {
    summary.status = HinfStatus::kUnstable;
    summary.value = kInf;
    return summary;
  }
  return norm_of_stable(sys, pole_solver_.eigenvalues());
}

HinfSummary HinfSolver::norm_of_stable(const StateSpace& sys, const Eigen::Ref<const ComplexVector>& poles) {
  HinfSummary summary;
  summary.options = options_;
  summary.spectral_abscissa = poles.size() ? poles.real().maxCoeff() : -kInf;
  response_.reset(sys);

  // Start: the gain at infinity, at zero, and at every pole's natural and damped frequency.
  double gamma_lb = response_.gain_at_infinity();
  double peak = kInf;
  auto consider = [&](double w) {
    const double g = response_.max_singular_value(w);
    if (g > gamma_lb) {
      gamma_lb = g;
      peak = w;
    }
  };
  consider(0.0);
  for (Index i = 0; i < poles.size(); ++i) {
    if (poles[i].imag() < 0.0) continue;
    consider(std::abs(poles[i]));
    if (poles[i].imag() > 0.0) consider(poles[i].imag());
  }
  if (gamma_lb == 0.0) {
    // sigma_max vanished at every start frequency: a zero transfer matrix unless B or C hides it.
    if (sys.B.isZero(0.0) || sys.C.isZero(0.0)) {
      summary.status = HinfStatus::kStable;
      summary.value = 0.0;
      summary.peak_frequency = 0.0;
      return summary;
    }
    gamma_lb = std::numeric_limits<double>::min();
  }

  for (int iteration = 1; iteration <= options_.max_iterations; ++iteration) {
    summary.iterations = iteration;
    const double gamma = (1.0 + 2.0 * options_.tolerance) * gamma_lb;
    if (!imaginary_axis_frequencies(sys, gamma, candidates_)) {
      summary.status = HinfStatus::kFailed;
      summary.value = gamma_lb;
      summary.peak_frequency = peak;
      return summary;
    }
    double frequency = peak;
    const double best = candidates_.size() <= 1 ? -kInf : best_over_candidates(candidates_, &frequency);
    if (!(best > gamma)) {
      summary.status = HinfStatus::kStable;
      summary.value = gamma_lb;
      summary.peak_frequency = peak;
      return summary;
    }
    gamma_lb = best;
    peak = frequency;
  }
  summary.status = HinfStatus::kFailed;
  summary.value = gamma_lb;
  summary.peak_frequency = peak;
  return summary;
}

bool HinfSolver::certify_below(const StateSpace& sys, double gamma) {
  if (!(gamma > 0.0)) return false;
  if (!sys.D.isZero(0.0) && !(max_singular_value(ConstMatrixRef(sys.D)) < gamma)) return false;
  build_hamiltonian(sys, gamma);
  if (!square_reduced_.compute(hamiltonian_)) return false;
  // mu = lambda^2 carries an absolute error ~ eps ||H^2||: any mu that small is a candidate.
  const double mu_floor = 1e3 * kEps * square_reduced_.squared_scale();
  for (const Complex& mu : square_reduced_.squared_eigenvalues()) {
    if (std::abs(mu) <= mu_floor) return false;
    const Complex lambda = std::sqrt(mu);
    if (std::abs(lambda.real()) <= options_.imaginary_tolerance * std::abs(lambda)) return false;
  }
  return true;
}

bool HinfSolver::exceeds(const StateSpace& sys, double gamma) {
  sys.validate();
  if (sys.states() > 0 && !is_hurwitz(sys.A, options_.stability_margin)) return true;
  response_.reset(sys);
  if (gamma < response_.gain_at_infinity()) return true;
  if (sys.states() == 0) return false;
  if (!(gamma > 0.0)) return !(sys.B.isZero(0.0) || sys.C.isZero(0.0)) || response_.gain_at_infinity() > 0.0;
  if (!imaginary_axis_frequencies(sys, gamma, candidates_)) return true;  // cannot certify
  if (candidates_.size() <= 1 && response_.max_singular_value(0.0) <= gamma) return false;
  double frequency = 0.0;
  return best_over_candidates(candidates_, &frequency) > gamma;
}

HinfSummary hinf_norm(const StateSpace& sys, const HinfOptions& options) {
  HinfSolver solver(options);
  return solver.norm(sys);
}

bool exceeds(const StateSpace& sys, double gamma, const HinfOptions& options) {
  HinfSolver solver(options);
  return solver.exceeds(sys, gamma);
}

}  // namespace dyra
