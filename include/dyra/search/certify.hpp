#pragma once
// A deterministic upper bound gamma_upper >= ||S(Delta)||_inf for every Delta in D_Delta, constant or
// time-varying, from the scaled small-gain theorem on the fixed LFT S = F_u(T_Delta, Delta):
//
//   with the z rows of block k scaled by alpha_k, the r rows by 1/gamma, and one positive scalar d_k
//   per uncertainty block (the performance block's fixed to 1),
//   ||D_out T_gamma D_in^-1||_inf < 1  =>  ||F_u(T_Delta, Delta)||_inf < gamma for all Delta,
//
// because D commutes with blkdiag(Delta_M / alpha_M, Delta_Psi / alpha_Psi, Delta_perf). The scaled
// norm is convex in log d, so a local minimizer is global; gamma_upper is the smallest certified gamma
// by bisection. When even gamma -> inf (the robust stability test min_d ||D A T11 D^-1|| < 1) fails,
// there is no such certificate and gamma_upper = inf.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "dyra/core/dual_youla.hpp"
#include "dyra/core/fields.hpp"
#include "dyra/core/hinf.hpp"
#include "dyra/core/sampling.hpp"

namespace dyra {

struct CertifyOptions {
  // gamma_upper is within (1 + relative_tolerance) of the smallest gamma the scalings certify.
  double relative_tolerance = 1e-7;
  // A gamma counts as certified when the scaled norm is below 1 - certificate_margin; the norm's own
  // tolerance (hinf.tolerance, 1e-10 here) is far below it, so a certified value is < 1 for certain.
  double certificate_margin = 1e-9;
  double scaling_tolerance = 1e-10;   // NLopt xtol_rel on log d
  int max_scaling_evaluations = 500;  // per gamma
  // Stop after the robust stability test (gamma -> inf); gamma_upper is then not computed.
  bool robust_stability_only = false;
  HinfOptions hinf = tight_hinf();

  bool IsValid(std::string* error) const;

 private:
  static HinfOptions tight_hinf() {
    HinfOptions o;
    o.tolerance = 1e-10;
    return o;
  }
};

enum class CertifyStatus {
  kNotRun,
  kCertified,      // gamma_upper is finite
  kNoCertificate,  // robust stability itself has no scaled small-gain certificate: gamma_upper = inf
};
const char* to_string(CertifyStatus status);

struct CertifySummary {
  CertifyStatus status = CertifyStatus::kNotRun;
  double gamma_upper = std::numeric_limits<double>::quiet_NaN();
  double q_bound = std::numeric_limits<double>::quiet_NaN();  // 1 / gamma_upper; 0 when inf
  // The largest gamma tried that the scalings could not certify (the bisection's other end).
  double gamma_uncertified = std::numeric_limits<double>::quiet_NaN();
  // min_d ||D A T11 D^-1||_inf: < 1 is the robust stability certificate (gamma -> inf).
  double robust_stability_value = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> robust_stability_scalings;
  // The certificate at gamma_upper: the scalings (d_M, d_Psi; a block with a zero bound has none and
  // reports 0) and the scaled norm they give (< 1).
  std::vector<double> scalings;
  double hinf_scaled = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t evaluations = 0;  // H-infinity norms computed
  int bisection_steps = 0;
  double seconds = 0.0;
  CertifyOptions options;
};

template <>
struct FieldTable<CertifySummary> {
  using S = CertifySummary;
  static constexpr unsigned kResult = kCompared | kPacked | kReported;
  static constexpr auto fields = std::make_tuple(
      field("status", &S::status, kResult), field("gamma_upper", &S::gamma_upper, kResult),
      field("q_bound_certified", &S::q_bound, kResult), field("gamma_uncertified", &S::gamma_uncertified, kResult),
      field("robust_stability_value", &S::robust_stability_value, kResult),
      field("robust_stability_scalings", &S::robust_stability_scalings, kResult),
      field("scalings", &S::scalings, kResult), field("hinf_scaled", &S::hinf_scaled, kResult),
      field("evaluations", &S::evaluations, kResult), field("bisection_steps", &S::bisection_steps, kResult),
      field("seconds", &S::seconds, kPacked | kReported));
};

// The scaled system D_out T_gamma D_in^-1 (gamma = inf drops the r rows and s columns: the robust
// stability test). Blocks with a zero bound are left out. `scalings` = (d_M, d_Psi); only the
// active blocks' entries are read.
StateSpace scaled_channel(const DualYoulaModel& model, const UncertaintyBounds& bounds, double gamma,
                          const std::vector<double>& scalings);

CertifySummary certify_upper_bound(const DualYoulaModel& model, const UncertaintyBounds& bounds,
                                   const CertifyOptions& options = {});

// Two-sided 95 % (or 1 - alpha) Clopper-Pearson interval for k successes in n trials.
struct ProportionInterval {
  double lower = 0.0, upper = 1.0;
};
ProportionInterval clopper_pearson(std::uint64_t k, std::uint64_t n, double alpha = 0.05);

// The regularized incomplete beta function I_x(a, b) (continued fraction), for the interval above.
double regularized_incomplete_beta(double x, double a, double b);

}  // namespace dyra
