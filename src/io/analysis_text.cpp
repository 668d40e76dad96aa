#include "dyra/io/analysis_text.hpp"

#include <fmt/format.h>

#include <iterator>

#include "dyra/io/csv.hpp"
#include "dyra/robot/bounds.hpp"

namespace dyra {

namespace {

void certificate_text(std::string& text, const UncertaintyStructure& blocks, const CertifySummary& s) {
  const auto out = std::back_inserter(text);
  if (s.status == CertifyStatus::kCertified) {
    fmt::format_to(out,
                   "  gamma_upper   {:.10g}: ||S(Delta)||_inf < gamma_upper for every Delta in the bounds, constant\n",
                   s.gamma_upper);
    fmt::format_to(out, "                or time-varying (scaled small gain on T_Delta; deterministic)\n");
    if (s.scalings.size() == blocks.size()) {
      std::string d;
      for (std::size_t k = 0; k < blocks.size(); ++k)
        d += fmt::format("{}d_{} = {:.6g}", k ? ", " : "", blocks.blocks[k].name, s.scalings[k]);
      fmt::format_to(out, "  certificate   {}: ||D T D^-1||_inf = {:.10g} < 1 at gamma_upper\n", d, s.hinf_scaled);
    }
  } else {
    fmt::format_to(out,
                   "  gamma_upper   inf: no scaled small-gain certificate exists, not even for robust stability\n");
    fmt::format_to(out,
                   "                (min_d ||D A T11 D^-1||_inf = {:.6g} >= 1). This does not prove that a constant\n",
                   s.robust_stability_value);
    fmt::format_to(out, "                Delta destabilizes; dyra refine searches for one.\n");
  }
}

}  // namespace

std::string certify_text(const Config& config, const UncertaintyStructure& blocks, const CertifySummary& s) {
  std::string text;
  const auto out = std::back_inserter(text);
  fmt::format_to(out, "dyra certify  {}\n", config_label(config));
  fmt::format_to(out, "  bounds        {}\n", describe_bounds(blocks, config.bounds));
  fmt::format_to(out, "  radii         {}{}\n", config.radii_provenance(),
                 config.radii_source == "proven"
                     ? ""
                     : ": the certificate holds for these radii, not for the robot unless they bound it");
  certificate_text(text, blocks, s);
  if (s.status == CertifyStatus::kCertified)
    fmt::format_to(out,
                   "  ||Q||_inf <   {:.6g} makes every K(Q) robustly stabilizing (Theorem 3 with gamma_upper; {})\n",
                   s.q_bound, config.radii_source == "proven" ? "certain, end to end" : "certain for these radii");
  else
    fmt::format_to(out, "  ||Q||_inf     no admissible bound is certified\n");
  fmt::format_to(out, "  cost          {} H-infinity norms, {} bisection steps, {:.3f} s\n", s.evaluations,
                 s.bisection_steps, s.seconds);
  return text;
}

std::string bracket_text(const Config& config, const UncertaintyStructure& blocks, const BracketSummary& b) {
  std::string text;
  const auto out = std::back_inserter(text);
  const RefineSummary& r = b.refine;
  const CertifySummary& c = b.certify;
  const MonteCarloSummary& mc = r.monte_carlo;
  fmt::format_to(out, "dyra gamma --bracket  {}\n", config_label(config));
  fmt::format_to(out, "  bounds        {}\n", describe_bounds(blocks, config.bounds));
  fmt::format_to(out, "  radii         {}{}\n", config.radii_provenance(),
                 config.radii_source == "proven"
                     ? ""
                     : ": the certificate holds for these radii, not for the robot unless they bound it");
  if (r.destabilizing) {
    fmt::format_to(
        out,
        "  gamma_lower   inf: a destabilizing Delta inside the bounds exists (witness found{}), so gamma_S = inf\n",
        mc.status == MonteCarloStatus::kUnstable ? " by sampling" : " by refinement; sampling missed it");
  } else {
    fmt::format_to(out, "  gamma_lower   {:.10g}: gamma_S >= gamma_lower for certain (a witness Delta attains it)\n",
                   r.gamma_lower);
  }
  if (mc.status == MonteCarloStatus::kUnstable) {
    fmt::format_to(out, "  gamma_hat     inf: {} of {} samples destabilize\n", mc.unstable, mc.samples);
  } else {
    fmt::format_to(
        out, "  gamma_hat     {:.10g}: Algorithm 1 with {} samples; with confidence 1 - {} the probability that\n",
        mc.gamma_hat, mc.samples, mc.options.delta);
    fmt::format_to(out, "                a uniform Delta has ||S(Delta)||_inf <= gamma_hat is at least {}\n",
                   mc.options.p);
  }
  if (c.status == CertifyStatus::kCertified) {
    fmt::format_to(
        out, "  gamma_upper   {:.10g}: ||S(Delta)||_inf < gamma_upper for every Delta, constant or time-varying\n",
        c.gamma_upper);
  } else {
    fmt::format_to(out, "  gamma_upper   inf: no scaled small-gain certificate exists for these bounds\n");
  }
  fmt::format_to(
      out, "  unstable      {} of {} samples: fraction {:.4g}, 95% Clopper-Pearson interval [{:.3g}, {:.3g}]\n",
      b.unstable, b.samples_checked, b.unstable_fraction, b.unstable_fraction_ci95[0], b.unstable_fraction_ci95[1]);
  fmt::format_to(out, "  admissible ||Q||_inf (Theorem 3):\n");
  if (c.status == CertifyStatus::kCertified)
    fmt::format_to(out, "    certified       < {:.6g} (1/gamma_upper): every such K(Q) is robustly stabilizing{}\n",
                   c.q_bound,
                   config.radii_source == "proven" ? "" : " (for these radii, which are " + config.radii_source + ")");
  else
    fmt::format_to(out, "    certified       none\n");
  if (mc.status == MonteCarloStatus::kFinite)
    fmt::format_to(out, "    probabilistic   < {:.6g} (1/gamma_hat): holds only in the (p, delta) sense above\n",
                   mc.q_bound);
  else
    fmt::format_to(out, "    probabilistic   none (a sample destabilizes)\n");
  if (r.destabilizing)
    fmt::format_to(out, "    limit           none: with a destabilizing Delta no Q is robustly stabilizing\n");
  else
    fmt::format_to(out, "    limit           {:.6g} (1/gamma_lower): Theorem 3 can never certify more than this\n",
                   b.q_bound_limit);
  if (config.model_type == ModelType::kManipulator && config.bounds.alpha_M() >= 1.0)
    fmt::format_to(out, "  note          {}\n", mass_bound_note(config.bounds.alpha_M()));
  if (b.sampling_underestimates)
    fmt::format_to(out, "  note          the probabilistic bound exceeds the limit: sampling underestimated gamma_S\n");
  fmt::format_to(out, "  time          refine {:.3f} s, certify {:.3f} s\n", r.seconds, c.seconds);
  return text;
}

std::string refine_text(const Config& config, const UncertaintyStructure& blocks, const RefineSummary& r,
                        const std::string& delta_file) {
  std::string text;
  const auto out = std::back_inserter(text);
  const MonteCarloSummary& mc = r.monte_carlo;
  fmt::format_to(out, "dyra refine  {}\n", config_label(config));
  fmt::format_to(out, "  bounds        {}\n", describe_bounds(blocks, config.bounds));
  if (mc.status == MonteCarloStatus::kUnstable) {
    fmt::format_to(out, "  sampling      gamma_hat = inf: {} of {} samples destabilize (seed {})\n", mc.unstable,
                   mc.samples, mc.options.seed);
  } else {
    fmt::format_to(out, "  sampling      gamma_hat = {:.10g} from {} samples (seed {})\n", r.gamma_mc, mc.samples,
                   mc.options.seed);
  }
  fmt::format_to(out, "  searches      {} L-BFGS ascents from the best samples, {} evaluations\n", r.local_searches,
                 r.evaluations);
  if (r.destabilizing) {
    fmt::format_to(out, "  result        a destabilizing Delta inside the bounds{}: gamma_S = inf, no Q is robustly\n",
                   mc.status == MonteCarloStatus::kUnstable ? " (already sampled)" : ", which sampling missed");
    fmt::format_to(out, "                stabilizing for these bounds\n");
  } else {
    fmt::format_to(out, "  gamma_lower   {:.10g} at {:.6g} rad/s{}: gamma_S >= gamma_lower for certain (the witness\n",
                   r.gamma_lower, r.peak_frequency, r.improved ? "" : " (the best sample; no search improved it)");
    fmt::format_to(out, "                attains it), so ||Q||_inf < {:.6g} is necessary for this guarantee\n",
                   1.0 / r.gamma_lower);
  }
  fmt::format_to(out, "  max Re(eig)   {:.6g} (largest spectral abscissa of A_bar found; > 0 is unstable)\n",
                 r.max_real_part);
  if (!delta_file.empty()) {
    fmt::format_to(out, "  witness       {} (check: dyra eval --config {} --delta {})\n", delta_file, config.path,
                   delta_file);
  } else {
    fmt::format_to(out, "  witness       pass --out-delta FILE to save it for dyra eval\n");
  }
  fmt::format_to(out, "  time          {:.3f} s\n", r.seconds);
  return text;
}

std::string margin_text(const Config& base, const std::string& axis, const MarginSummary& m,
                        const std::string& delta_file, const std::string& sets) {
  std::string text;
  const auto out = std::back_inserter(text);
  fmt::format_to(out, "dyra margin  {} along {}\n", config_label(base), axis);
  switch (m.status) {
    case MarginStatus::kBracketed:
      fmt::format_to(out, "  margin        {} in [{:.10g}, {:.10g}] (relative width {:.1e})\n", axis, m.lower, m.upper,
                     (m.upper - m.lower) / m.upper);
      fmt::format_to(out, "  upper end     a destabilizing Delta exists at {:.10g} (witness abscissa {:.3e})\n",
                     m.upper, m.witness_abscissa);
      if (m.lower_certified)
        fmt::format_to(
            out,
            "  lower end     robustly stable at {:.10g}, proven: scaled small gain {:.6g} < 1 (time-varying\n"
            "                Delta too), so the margin lies in the bracket for certain\n",
            m.lower, m.lower_certificate_value);
      else
        fmt::format_to(out,
                       "  lower end     no destabilizing Delta found at {:.10g} (a search result, not a proof: the\n"
                       "                scaled small-gain test gives {:.6g} >= 1)\n",
                       m.lower, m.lower_certificate_value);
      break;
    case MarginStatus::kUnstableAtFrom:
      fmt::format_to(out, "  margin        <= {:.10g}: a destabilizing Delta exists already at --from\n", m.upper);
      break;
    case MarginStatus::kNotFound:
      fmt::format_to(out, "  margin        none found up to {:.10g}: no destabilizing Delta turned up{}\n", m.lower,
                     m.lower_certified ? "; robust stability there is proven (scaled small gain)"
                                       : " (a search result, not a proof of robust stability)");
      break;
    case MarginStatus::kNotRun:
      break;
  }
  if (m.witness.size() > 0 && !delta_file.empty()) {
    fmt::format_to(out, "  witness       {} (check: dyra eval --config {}{} --delta {})\n", delta_file, base.path, sets,
                   delta_file);
  }
  fmt::format_to(out, "  searches      {} parameter values, {} abscissa evaluations\n", m.searches, m.evaluations);
  fmt::format_to(out, "  time          {:.3f} s\n", m.seconds);
  return text;
}

std::string controller_text(const Config& config, const DualYoulaModel& model, const ControllerCheck& check) {
  std::string text;
  const auto out = std::back_inserter(text);
  const QFile& qf = check.q;
  const YoulaParameter& q = qf.q;
  const StateSpace &continuous = check.continuous, &discrete = check.discrete;
  const CertifySummary& cert = check.certificate;
  const MonteCarloSummary& mc = check.monte_carlo;
  const double q_norm = check.q_norm, ts = check.ts, loop_upper = check.loop_norm_upper, loop_hat = check.loop_norm_hat;
  const bool certified = check.certified, certified_for_radii = check.certified_for_radii,
             probabilistic = check.in_probabilistic_set;
  fmt::format_to(out, "dyra controller  {}  Q from {}\n", config_label(config), qf.path);
  const char* norm = check.network ? "gamma_Q" : "||Q||_inf";
  if (check.network)
    fmt::format_to(out,
                   "  Q             a network: a filter bank of {} states and {} layers, continuous; gain bound "
                   "gamma_Q = {:.10g} (the weights give {:.10g} = Lipschitz bound {:.6g} x ||F||_inf {:.6g})\n",
                   check.network->q.states(), check.network->q.layers.size(), q_norm, check.network->bound.gain,
                   check.network->bound.lipschitz, check.network->bound.filter_norm);
  else
    fmt::format_to(out, "  Q             order {}, {}, ||Q||_inf = {:.10g}\n", q.order(),
                   q.is_discrete() ? fmt::format("discrete at ts = {} s", q.ts) : std::string("continuous"), q_norm);
  if (check.network)
    fmt::format_to(out, "  K(Q)          J and the network in continuous time (dyra simulate --q runs them)\n");
  else if (!q.is_discrete())
    fmt::format_to(out, "  K(Q)          {} states (x_a {}, K0 {}, Q {}); inputs y ({}), outputs u ({})\n",
                   continuous.states(), model.plant().states(), model.controller().states(), q.order(),
                   continuous.inputs(), continuous.outputs());
  if (ts > 0.0)
    fmt::format_to(out, "  discrete K(Q) {} states at ts = {} s (J on the ZOH-sampled double integrator)\n",
                   discrete.states(), ts);
  if (cert.status == CertifyStatus::kCertified)
    fmt::format_to(
        out, "  certified     {} gamma_upper = {:.6g} (gamma_upper = {:.10g}): {}\n", norm, loop_upper,
        cert.gamma_upper,
        certified ? std::string("K(Q) is in K_R, robustly stabilizing for certain")
        : certified_for_radii
            ? fmt::format("K(Q) is in K_R for these radii, which are {}: certified only if they bound the "
                          "robot's uncertainty (dyra bounds --proven on proves them)",
                          config.radii_source)
            : std::string(q.is_discrete() ? "a discrete Q is outside Theorem 3 (continuous time); not certified"
                                          : "not in the certified set"));
  else
    fmt::format_to(out, "  certified     no certificate for these bounds (gamma_upper = inf)\n");
  fmt::format_to(out, "  radii         alpha_M, alpha_Psi {}\n", config.radii_provenance());
  if (mc.status == MonteCarloStatus::kFinite)
    fmt::format_to(out, "  probabilistic {} gamma_hat = {:.6g} (gamma_hat = {:.10g}, {} samples): {}\n", norm, loop_hat,
                   mc.gamma_hat, mc.samples, probabilistic ? "< 1" : ">= 1");
  else
    fmt::format_to(out, "  probabilistic gamma_hat = inf: a sample destabilizes the loop\n");
  if (!check.network) fmt::format_to(out, "  realization   dyra controller --json prints A, B, C, D\n");
  return text;
}

}  // namespace dyra
