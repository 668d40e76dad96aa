// The analyses of a config or a model: gamma, eval, certify, refine, bracket and margin, as the
// CLI's commands of those names (the same field tables give the dicts' keys).

#include <fmt/format.h>

#include <optional>
#include <string>

#include "bindings.hpp"
#include "dyra/core/delta_evaluation.hpp"
#include "dyra/core/fields.hpp"
#include "dyra/core/version.hpp"
#include "dyra/io/analysis_reports.hpp"
#include "dyra/io/config_margin.hpp"
#include "dyra/io/controller_check.hpp"
#include "dyra/search/bracket.hpp"
#include "dyra/search/certify.hpp"
#include "dyra/search/margin.hpp"
#include "dyra/search/refine.hpp"

namespace dyra::python {
namespace {

py::dict gamma_dict(const MonteCarloSummary& s) {
  py::dict d = reported_fields(s);
  d["p"] = s.options.p;
  d["delta"] = s.options.delta;
  d["seed"] = s.options.seed;
  d["method"] = to_string(s.options.method);
  d["worst_delta"] = py::cast(s.worst_delta);
  d["version"] = version();
  return d;
}

MonteCarloSummary run_gamma(const DualYoulaModel& model, const UncertaintyBounds& bounds, MonteCarloOptions options) {
  std::atomic<bool> cancel{false};
  options.cancel = &cancel;
  MonteCarloSummary s;
  run_interruptibly(cancel, [&] { s = run_monte_carlo(model, bounds, options); });
  return s;
}

py::dict certify_dict(const UncertaintyStructure& blocks, const CertifySummary& s) {
  return py::dict(to_python(certify_report(blocks, s)));
}

py::dict refine_dict(const RefineSummary& r) {
  py::dict d = reported_fields(r);
  d["delta"] = py::cast(r.delta);
  d["version"] = version();
  return d;
}

py::dict bracket_dict(const UncertaintyStructure& blocks, const BracketSummary& b) {
  return py::dict(to_python(bracket_report(blocks, b)));
}

// dyra eval --json's keys (the file's path and the version aside).
py::dict eval_dict(const DualYoulaModel& model, const UncertaintyBounds& bounds, const Matrix& delta,
                   const HinfOptions& hinf) {
  DeltaEvaluation e;
  {
    py::gil_scoped_release release;
    e = evaluate_delta(model, bounds, delta, hinf);
  }
  return reported_fields(e);
}

py::dict margin(const Config& base, const std::string& axis, std::optional<double> from, std::optional<double> to,
                double tolerance, int screening_samples, int starts, int threads) {
  ParameterKey key{};
  if (!from_string(axis, &key))
    throw ConfigError("axis '" + axis + "': expected a numeric config key, one of " + name_list(ParameterKey{}));
  ConfigMarginOptions options;
  options.from = from;
  options.to = to;
  options.search.relative_tolerance = tolerance;
  options.search.screening_samples = screening_samples;
  options.search.starts = starts;
  options.search.threads = threads;
  MarginSummary m;
  {
    py::gil_scoped_release release;
    m = find_config_margin(base, key, options);
  }
  py::dict d = provenance(base);
  merge(d, py::dict(to_python(margin_report(base, key, m, ""))));
  return d;
}

}  // namespace

void bind_analyses(py::module_& m) {
  // Each analysis takes a Config (its bounds and sampling options, as the CLI) or a Model.
  m.def(
      "gamma",
      [](const Config& config, std::optional<std::uint64_t> samples, std::optional<std::uint64_t> seed, int threads,
         bool reference) {
        const Config c = with_sampling(config, samples, seed, threads, reference);
        const DualYoulaModel model = c.make_model();
        py::dict d = provenance(c);
        merge(d, gamma_dict(run_gamma(model, c.bounds, c.monte_carlo)));
        return d;
      },
      py::arg("config"), py::kw_only(), py::arg("samples") = py::none(), py::arg("seed") = py::none(),
      py::arg("threads") = 0, py::arg("reference") = false, "Algorithm 1: gamma_hat and the sampled worst Delta");
  m.def(
      "gamma",
      [](const PlantModel& p, std::optional<std::uint64_t> samples, double prob, double delta, std::uint64_t seed,
         int threads, bool reference) {
        return gamma_dict(
            run_gamma(p.model, p.bounds, sampling_options(samples, prob, delta, seed, threads, reference)));
      },
      py::arg("model"), py::kw_only(), py::arg("samples") = py::none(), py::arg("p") = 0.9999, py::arg("delta") = 1e-4,
      py::arg("seed") = 1, py::arg("threads") = 0, py::arg("reference") = false);

  m.def(
      "certify",
      [](const Config& c) {
        const DualYoulaModel model = c.make_model();
        CertifySummary s;
        {
          py::gil_scoped_release release;
          s = certify_upper_bound(model, c.bounds);
        }
        py::dict d = provenance(c);
        merge(d, certify_dict(model.uncertainty(), s));
        return d;
      },
      py::arg("config"), "The certified upper bound gamma_upper (scaled small gain)");
  m.def(
      "certify",
      [](const PlantModel& p) {
        py::gil_scoped_release release;
        CertifySummary s = certify_upper_bound(p.model, p.bounds);
        py::gil_scoped_acquire acquire;
        return certify_dict(p.model.uncertainty(), s);
      },
      py::arg("model"));

  m.def(
      "refine",
      [](const Config& config, std::optional<std::uint64_t> samples, std::optional<std::uint64_t> seed, int threads) {
        const Config c = with_sampling(config, samples, seed, 0, false);
        const DualYoulaModel model = c.make_model();
        RefineOptions options;
        options.threads = threads;
        RefineSummary r;
        {
          py::gil_scoped_release release;
          r = refine_worst_case(model, c.bounds, c.monte_carlo, options);
        }
        py::dict d = provenance(c);
        merge(d, refine_dict(r));
        return d;
      },
      py::arg("config"), py::kw_only(), py::arg("samples") = py::none(), py::arg("seed") = py::none(),
      py::arg("threads") = 0, "Worst-case refinement: gamma_lower and its witness Delta");

  m.def(
      "bracket",
      [](const Config& config, std::optional<std::uint64_t> samples, std::optional<std::uint64_t> seed, int threads) {
        const Config c = with_sampling(config, samples, seed, threads, false);
        const DualYoulaModel model = c.make_model();
        BracketOptions options;
        options.monte_carlo = c.monte_carlo;
        options.refine.threads = threads;
        BracketSummary b;
        {
          py::gil_scoped_release release;
          b = bracket_gamma(model, c.bounds, options);
        }
        py::dict d = provenance(c);
        merge(d, bracket_dict(model.uncertainty(), b));
        return d;
      },
      py::arg("config"), py::kw_only(), py::arg("samples") = py::none(), py::arg("seed") = py::none(),
      py::arg("threads") = 0, "gamma_lower <= gamma_S <= gamma_upper, with gamma_hat and the Q bound each admits");
  m.def("margin", &margin, py::arg("config"), py::arg("axis"), py::kw_only(), py::arg("from_") = py::none(),
        py::arg("to") = py::none(), py::arg("tolerance") = MarginOptions{}.relative_tolerance,
        py::arg("screening_samples") = MarginOptions{}.screening_samples, py::arg("starts") = MarginOptions{}.starts,
        py::arg("threads") = 0,
        "The robust stability margin along one config key, with its destabilizing witness (as dyra margin)");

  m.def(
      "eval",
      [](const Config& c, const Matrix& delta) {
        py::dict d = eval_dict(c.make_model(), c.bounds, delta, c.monte_carlo.hinf);
        d["config"] = c.path;
        d["config_hash"] = c.hash;
        return d;
      },
      py::arg("config"), py::arg("delta"), "||S(Delta)||_inf and stability for one Delta");
  m.def(
      "eval",
      [](const PlantModel& p, const Matrix& delta) { return eval_dict(p.model, p.bounds, delta, HinfOptions{}); },
      py::arg("model"), py::arg("delta"));

  m.def(
      "controller",
      [](const Config& c, const std::string& q, std::optional<double> ts) {
        const DualYoulaModel model = c.make_model();
        ControllerCheck check;
        {
          py::gil_scoped_release release;
          check = check_controller(c, model, ControllerRequest{q, ts, "ts"});
        }
        py::dict d = provenance(c);
        merge(d, py::dict(to_python(controller_report(check))));
        return d;
      },
      py::arg("config"), py::arg("q"), py::kw_only(), py::arg("ts") = py::none(),
      "K(Q) from a config and a Q file, ||Q||_inf, and whether K(Q) is in the certified set K_R and in the "
      "probabilistic one (as dyra controller)");
}

}  // namespace dyra::python
