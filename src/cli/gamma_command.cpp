// dyra gamma and dyra eval: Algorithm 1, and one given Delta re-checked.

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "common.hpp"
#include "dyra/core/delta_evaluation.hpp"
#include "dyra/core/dual_youla.hpp"
#include "dyra/core/hinf.hpp"
#include "dyra/core/montecarlo.hpp"
#include "dyra/core/sample.hpp"
#include "dyra/core/version.hpp"
#include "dyra/io/analysis_reports.hpp"
#include "dyra/io/config.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/delta_file.hpp"
#include "dyra/io/input_file.hpp"
#include "dyra/mpi/distributed.hpp"

namespace dyra::cli {

int run_gamma(const CommonOptions& common, const SamplingRequest& sampling, const std::string& worst_delta) {
  dyra::check_output_path("--worst-delta", worst_delta, common.force, {common.config});
  const dyra::Config config = load(common, &sampling);
  const dyra::DualYoulaModel model = config.make_model();
  const dyra::MonteCarloSummary s = dyra::run_monte_carlo_distributed(model, config.bounds, config.monte_carlo);
  if (dyra::Cluster::rank() != 0) return 0;  // rank 0 reports the merged run
  if (!worst_delta.empty()) {
    dyra::write_delta_file(worst_delta, s.worst_delta,
                           fmt::format("dyra {} worst sample {} of {} (seed {})\nconfig {} (hash {})", dyra::version(),
                                       s.worst_index, s.samples, s.options.seed, config.path, config.hash));
  }
  if (common.json) {
    print_json(gamma_report(s, dyra::Cluster::size()), &config);
    return 0;
  }
  fmt::print("dyra gamma  {}\n", label(config));
  fmt::print("  bounds        {}\n", dyra::describe_bounds(model.uncertainty(), s.bounds));
  if (s.options.samples > 0) {
    fmt::print("  samples       {} (explicit), seed {}, {} threads\n", s.samples, s.options.seed, s.threads);
  } else {
    fmt::print("  samples       {} (p = {}, delta = {}), seed {}, {} threads\n", s.samples, s.options.p,
               s.options.delta, s.options.seed, s.threads);
  }
  if (s.status == dyra::MonteCarloStatus::kUnstable) {
    fmt::print("  gamma_hat     inf: {} of {} samples destabilize the loop{} (first: sample {})\n", s.unstable,
               s.samples,
               s.marginal ? fmt::format(", {} of them with a pole within the stability margin of the axis", s.marginal)
                          : std::string(),
               s.worst_index);
    fmt::print("  ||Q||_inf <   0 (no robustly stabilizing Q is certified)\n");
  } else {
    fmt::print("  gamma_hat     {:.10g} at {:.6g} rad/s (sample {})\n", s.gamma_hat, s.peak_frequency, s.worst_index);
    fmt::print(
        "  ||Q||_inf <   {:.6g} (Theorem 3 with gamma_hat; holds with probability >= p, confidence "
        "1 - delta)\n",
        s.q_bound);
  }
  if (s.failed > 0)
    fmt::print(
        "  warning       {} samples not fully evaluated (a norm that did not converge: its lower bound was used; "
        "or A_bar not finite: stability undecided, counted unstable)\n",
        s.failed);
  fmt::print("  time          {:.3f} s\n", s.seconds);
  return 0;
}

int run_eval(const CommonOptions& common, const std::string& delta_path) {
  const dyra::Config config = load(common, nullptr);
  const dyra::DualYoulaModel model = config.make_model();
  const dyra::Matrix delta = dyra::read_delta_file(delta_path, model.uncertainty());
  const dyra::DeltaEvaluation e = dyra::evaluate_delta(model, config.bounds, delta, config.monte_carlo.hinf);
  const dyra::UncertaintyStructure& blocks = model.uncertainty();
  if (common.json) {
    ReportValue j = ReportValue::object();
    j.set("config", report_value(config.path));
    j.set("config_hash", report_value(config.hash));
    j.merge(eval_report(e, delta_path));
    print_json(j);
  } else {
    fmt::print("dyra eval  {}  Delta from {}\n", label(config), delta_path);
    std::string text;
    for (std::size_t k = 0; k < e.block_norms.size(); ++k)
      text += fmt::format("{}||Delta_{}|| = {:.10g} (bound {})", k ? ", " : "", blocks.blocks[k].name, e.block_norms[k],
                          config.bounds.radius[k]);
    fmt::print("  block norms   {}{}\n", text, e.within_bounds ? "" : "  OUTSIDE the bounds");
    if (e.undecided()) {
      fmt::print("  S(Delta)      not evaluated: A_bar is not finite (overflow) or its eigenvalues did not converge\n");
    } else if (e.status == dyra::HinfStatus::kMarginal) {
      fmt::print(
          "  S(Delta)      marginal: a pole within the stability margin of the axis (spectral abscissa {}); not "
          "robustly stable, not proven unstable\n",
          format_number(e.spectral_abscissa));
    } else if (!e.stable) {
      fmt::print("  S(Delta)      unstable{} (spectral abscissa {})\n", e.well_posed ? "" : ", loop not well posed",
                 format_number(e.spectral_abscissa));
    } else {
      fmt::print("  ||S||_inf     {:.10g} at {:.6g} rad/s\n", e.hinf, e.peak_frequency);
    }
  }
  if (!e.within_bounds)
    std::fprintf(stderr, "dyra eval: warning: %s lies outside the configured bounds\n", delta_path.c_str());
  if (e.undecided()) {
    std::fprintf(stderr, "dyra eval: error: S(Delta) could not be evaluated for %s\n", delta_path.c_str());
    return 1;
  }
  return 0;
}

}  // namespace dyra::cli
