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
#include "dyra/io/analysis_requests.hpp"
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

// A config with the sampling keywords of a call (samples, seed, threads, reference,
// stop_at_first_unstable) applied, and the request bound in `more` filled from the rest.
Config sampled(const Config& config, const std::vector<BoundOption>& more, const py::args& args,
               const py::kwargs& kwargs, const char* function) {
  SamplingRequest sampling;
  set_from_arguments(with_sampling_options(sampling, more), args, kwargs, function);
  return with_sampling(config, sampling, {}, OptionSpelling::kKeyword);
}

py::dict margin(const Config& config, const py::args& args, const py::kwargs& kwargs) {
  MarginRequest request;
  set_from_arguments(bind_margin_request(request), args, kwargs, "margin");
  const ParameterKey key = margin_axis(request, OptionSpelling::kKeyword);
  SamplingRequest sampling;
  sampling.seed = request.seed;
  const Config base = with_sampling(config, sampling, {}, OptionSpelling::kKeyword);
  MarginSummary m;
  {
    py::gil_scoped_release release;
    m = find_config_margin(base, key, request.options);
  }
  py::dict d = provenance(base);
  merge(d, py::dict(to_python(margin_report(base, key, m, ""))));
  return d;
}

}  // namespace

void bind_analyses(py::module_& m) {
  SamplingRequest sampling;  // the defaults, for the docstrings
  RefineRequest refine_defaults;
  ControllerRequest controller_defaults;
  // Each analysis takes a Config (its bounds and sampling options, as the CLI) or a Model.
  m.def(
      "gamma",
      [](const Config& config, const py::kwargs& kwargs) {
        const Config c = sampled(config, {}, py::args(), kwargs, "gamma");
        const DualYoulaModel model = c.make_model();
        const MonteCarloSummary s = run_gamma(model, c.bounds, c.monte_carlo);
        py::dict d = provenance(c);
        merge(d, py::dict(to_python(gamma_report(s, 1))));
        d["worst_delta"] = py::cast(s.worst_delta);
        return d;
      },
      py::arg("config"),
      request_doc(bind_options(sampling, sampling_request_options()), "gamma", {"config"},
                  "Algorithm 1: gamma_hat and the sampled worst Delta, as dyra gamma")
          .c_str());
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
      [](const Config& config, const py::kwargs& kwargs) {
        RefineRequest request;
        const Config c = sampled(config, bind_refine_request(request), py::args(), kwargs, "refine");
        RefineOptions options = request.options;
        options.threads = c.monte_carlo.threads;
        if (std::string error; !options.IsValid(&error))
          throw ConfigError(fmt::format("starts/random_starts: {}", error));
        const DualYoulaModel model = c.make_model();
        RefineSummary r;
        {
          py::gil_scoped_release release;
          r = refine_worst_case(model, c.bounds, c.monte_carlo, options);
        }
        py::dict d = provenance(c);
        merge(d, py::dict(to_python(refine_report(r, options, ""))));
        d["delta"] = py::cast(r.delta);
        return d;
      },
      py::arg("config"),
      request_doc(with_sampling_options(sampling, bind_refine_request(refine_defaults)), "refine", {"config"},
                  "Worst-case refinement: gamma_lower and its witness Delta, as dyra refine")
          .c_str());

  m.def(
      "bracket",
      [](const Config& config, const py::kwargs& kwargs) {
        const Config c = sampled(config, {}, py::args(), kwargs, "bracket");
        const DualYoulaModel model = c.make_model();
        BracketOptions options;
        options.monte_carlo = c.monte_carlo;
        options.refine.threads = c.monte_carlo.threads;
        BracketSummary b;
        {
          py::gil_scoped_release release;
          b = bracket_gamma(model, c.bounds, options);
        }
        py::dict d = provenance(c);
        merge(d, bracket_dict(model.uncertainty(), b));
        return d;
      },
      py::arg("config"),
      request_doc(bind_options(sampling, sampling_request_options()), "bracket", {"config"},
                  "gamma_lower <= gamma_S <= gamma_upper, with gamma_hat and the Q bound each admits, as dyra gamma "
                  "--bracket")
          .c_str());
  {
    MarginRequest defaults;
    m.def("margin", &margin, py::arg("config"),
          request_doc(bind_margin_request(defaults), "margin", {"config"},
                      "The robust stability margin along one config key, with its destabilizing witness, as dyra "
                      "margin")
              .c_str());
  }

  m.def(
      "eval",
      [](const Config& c, const Matrix& delta) {
        DeltaEvaluation e;
        {
          const DualYoulaModel model = c.make_model();
          py::gil_scoped_release release;
          e = evaluate_delta(model, c.bounds, delta, c.monte_carlo.hinf);
        }
        py::dict d;
        d["config"] = c.path;
        d["config_hash"] = c.hash;
        merge(d, py::dict(to_python(eval_report(e, ""))));
        return d;
      },
      py::arg("config"), py::arg("delta"), "||S(Delta)||_inf and stability for one Delta");
  m.def(
      "eval",
      [](const PlantModel& p, const Matrix& delta) { return eval_dict(p.model, p.bounds, delta, HinfOptions{}); },
      py::arg("model"), py::arg("delta"));

  m.def(
      "controller",
      [](const Config& config, const py::args& args, const py::kwargs& kwargs) {
        ControllerRequest request;
        const Config c = sampled(config, bind_controller_request(request), args, kwargs, "controller");
        const DualYoulaModel model = c.make_model();
        ControllerCheck check;
        {
          py::gil_scoped_release release;
          check = check_controller(c, model, request, OptionSpelling::kKeyword);
        }
        py::dict d = provenance(c);
        merge(d, py::dict(to_python(controller_report(check))));
        return d;
      },
      py::arg("config"),
      request_doc(with_sampling_options(sampling, bind_controller_request(controller_defaults)), "controller",
                  {"config"},
                  "K(Q) from a config and a Q file, ||Q||_inf, and whether K(Q) is in the certified set K_R and in "
                  "the probabilistic one, as dyra controller")
          .c_str());
}

}  // namespace dyra::python
