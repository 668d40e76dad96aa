// dyra certify and dyra gamma --bracket: the deterministic upper bound, and all bounds together.

#include <fmt/format.h>

#include <cmath>
#include <iostream>

#include "common.hpp"
#include "dyra/io/analysis_reports.hpp"
#include "dyra/robot/bounds.hpp"
#include "dyra/search/bracket.hpp"
#include "dyra/search/certify.hpp"
#include "dyra/search/refine.hpp"

namespace dyra::cli {

namespace {

void print_certificate(const UncertaintyStructure& blocks, const CertifySummary& s) {
  if (s.status == CertifyStatus::kCertified) {
    fmt::print("  gamma_upper   {:.10g}: ||S(Delta)||_inf < gamma_upper for every Delta in the bounds, constant\n",
               s.gamma_upper);
    fmt::print("                or time-varying (scaled small gain on T_Delta; deterministic)\n");
    if (s.scalings.size() == blocks.size()) {
      std::string d;
      for (std::size_t k = 0; k < blocks.size(); ++k)
        d += fmt::format("{}d_{} = {:.6g}", k ? ", " : "", blocks.blocks[k].name, s.scalings[k]);
      fmt::print("  certificate   {}: ||D T D^-1||_inf = {:.10g} < 1 at gamma_upper\n", d, s.hinf_scaled);
    }
  } else {
    fmt::print("  gamma_upper   inf: no scaled small-gain certificate exists, not even for robust stability\n");
    fmt::print("                (min_d ||D A T11 D^-1||_inf = {:.6g} >= 1). This does not prove that a constant\n",
               s.robust_stability_value);
    fmt::print("                Delta destabilizes; dyra refine searches for one.\n");
  }
}

}  // namespace

int run_certify(const CommonOptions& common) {
  const Config config = load(common, nullptr);
  const DualYoulaModel model = config.make_model();
  const CertifySummary s = certify_upper_bound(model, config.bounds);
  if (common.json) {
    print_json(certify_report(model.uncertainty(), s), &config);
    return 0;
  }
  fmt::print("dyra certify  {}\n", label(config));
  fmt::print("  bounds        {}\n", describe_bounds(model.uncertainty(), config.bounds));
  fmt::print("  radii         {}{}\n", config.radii_provenance(),
             config.radii_source == "proven"
                 ? ""
                 : ": the certificate holds for these radii, not for the robot unless they bound it");
  print_certificate(model.uncertainty(), s);
  if (s.status == CertifyStatus::kCertified)
    fmt::print("  ||Q||_inf <   {:.6g} makes every K(Q) robustly stabilizing (Theorem 3 with gamma_upper; {})\n",
               s.q_bound, config.radii_source == "proven" ? "certain, end to end" : "certain for these radii");
  else
    fmt::print("  ||Q||_inf     no admissible bound is certified\n");
  fmt::print("  cost          {} H-infinity norms, {} bisection steps, {:.3f} s\n", s.evaluations, s.bisection_steps,
             s.seconds);
  return 0;
}

int run_bracket(const CommonOptions& common, const SamplingRequest& sampling) {
  const Config config = load(common, &sampling);
  const DualYoulaModel model = config.make_model();
  BracketOptions options;
  options.monte_carlo = config.monte_carlo;
  options.refine.threads = sampling.threads;
  const BracketSummary b = bracket_gamma(model, config.bounds, options);
  const RefineSummary& r = b.refine;
  const CertifySummary& c = b.certify;
  const MonteCarloSummary& mc = r.monte_carlo;
  if (common.json) {
    print_json(bracket_report(model.uncertainty(), b), &config);
    return 0;
  }
  fmt::print("dyra gamma --bracket  {}\n", label(config));
  fmt::print("  bounds        {}\n", describe_bounds(model.uncertainty(), config.bounds));
  fmt::print("  radii         {}{}\n", config.radii_provenance(),
             config.radii_source == "proven"
                 ? ""
                 : ": the certificate holds for these radii, not for the robot unless they bound it");
  if (r.destabilizing) {
    fmt::print(
        "  gamma_lower   inf: a destabilizing Delta inside the bounds exists (witness found{}), so gamma_S = inf\n",
        mc.status == MonteCarloStatus::kUnstable ? " by sampling" : " by refinement; sampling missed it");
  } else {
    fmt::print("  gamma_lower   {:.10g}: gamma_S >= gamma_lower for certain (a witness Delta attains it)\n",
               r.gamma_lower);
  }
  if (mc.status == MonteCarloStatus::kUnstable) {
    fmt::print("  gamma_hat     inf: {} of {} samples destabilize\n", mc.unstable, mc.samples);
  } else {
    fmt::print("  gamma_hat     {:.10g}: Algorithm 1 with {} samples; with confidence 1 - {} the probability that\n",
               mc.gamma_hat, mc.samples, mc.options.delta);
    fmt::print("                a uniform Delta has ||S(Delta)||_inf <= gamma_hat is at least {}\n", mc.options.p);
  }
  if (c.status == CertifyStatus::kCertified) {
    fmt::print("  gamma_upper   {:.10g}: ||S(Delta)||_inf < gamma_upper for every Delta, constant or time-varying\n",
               c.gamma_upper);
  } else {
    fmt::print("  gamma_upper   inf: no scaled small-gain certificate exists for these bounds\n");
  }
  fmt::print("  unstable      {} of {} samples: fraction {:.4g}, 95% Clopper-Pearson interval [{:.3g}, {:.3g}]\n",
             b.unstable, b.samples_checked, b.unstable_fraction, b.unstable_fraction_ci95[0],
             b.unstable_fraction_ci95[1]);
  fmt::print("  admissible ||Q||_inf (Theorem 3):\n");
  if (c.status == CertifyStatus::kCertified)
    fmt::print("    certified       < {:.6g} (1/gamma_upper): every such K(Q) is robustly stabilizing{}\n", c.q_bound,
               config.radii_source == "proven" ? "" : " (for these radii, which are " + config.radii_source + ")");
  else
    fmt::print("    certified       none\n");
  if (mc.status == MonteCarloStatus::kFinite)
    fmt::print("    probabilistic   < {:.6g} (1/gamma_hat): holds only in the (p, delta) sense above\n", mc.q_bound);
  else
    fmt::print("    probabilistic   none (a sample destabilizes)\n");
  if (r.destabilizing)
    fmt::print("    limit           none: with a destabilizing Delta no Q is robustly stabilizing\n");
  else
    fmt::print("    limit           {:.6g} (1/gamma_lower): Theorem 3 can never certify more than this\n",
               b.q_bound_limit);
  if (config.model_type == ModelType::kManipulator && config.bounds.alpha_M() >= 1.0)
    fmt::print("  note          {}\n", mass_bound_note(config.bounds.alpha_M()));
  if (b.sampling_underestimates)
    fmt::print("  note          the probabilistic bound exceeds the limit: sampling underestimated gamma_S\n");
  fmt::print("  time          refine {:.3f} s, certify {:.3f} s\n", r.seconds, c.seconds);
  return 0;
}

}  // namespace dyra::cli
