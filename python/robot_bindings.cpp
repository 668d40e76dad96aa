// The robot commands: bounds (searched and proven), simulate, study (Figure 9) and design, each
// from the files the CLI reads, returning the CLI's JSON keys.

#include <fmt/format.h>

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "bindings.hpp"
#include "dyra/core/trajectory.hpp"
#include "dyra/core/version.hpp"
#include "dyra/io/bounds_setup.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/design_setup.hpp"
#include "dyra/io/estimate_spec.hpp"
#include "dyra/io/robot_file.hpp"
#include "dyra/io/scenario_file.hpp"
#include "dyra/io/simulation_setup.hpp"
#include "dyra/io/study_setup.hpp"

namespace dyra::python {
namespace {

// dyra bounds from its request's keywords: the CLI's report.
py::dict bounds(const py::args& args, const py::kwargs& kwargs) {
  BoundsRequest request;
  set_from_arguments(bind_bounds_request(request), args, kwargs, "bounds");
  BoundsRun run;
  std::atomic<bool> cancel{false};
  ProvenBoundsOptions hooks;
  hooks.cancel = &cancel;  // Ctrl-C stops the proof between batches, then raises KeyboardInterrupt
  run_interruptibly(cancel, [&] { run = run_bounds_request(request, OptionSpelling::kKeyword, hooks); });
  return to_python(bounds_report(request, run));
}

// dyra design's search from a design file, with its flags as keywords: the CLI's JSON keys, and the
// chosen design's Q file text (None when no design is certified) to write or pass on.
py::dict design(const std::string& path, std::optional<int> order, std::optional<int> budget, std::optional<double> rho,
                const std::string& method, int threads, const py::object& progress) {
  DesignOverrides overrides;
  overrides.order = order;
  overrides.budget = budget;
  overrides.rho = rho;
  overrides.method = method;
  overrides.threads = threads;
  std::optional<PreparedDesign> loaded;
  QDesignSweepSummary sweep;
  std::atomic<bool> cancel{false};
  run_interruptibly(cancel, [&] {  // gamma = "upper" runs dyra certify while preparing
    loaded.emplace(prepare_design(path, load_design_file(path), overrides));
    loaded->sweep.design.cancel = &cancel;
    loaded->sweep.progress = python_progress<std::size_t, int, int, double>(progress);
    sweep = design_q_sweep(loaded->model, loaded->loaded.scenario, loaded->sweep);
  });
  const PreparedDesign& prepared = *loaded;
  py::dict d = to_python(design_sweep_report(prepared, sweep));
  d["q_file_text"] = sweep.chosen ? py::object(py::str(design_q_file_text(prepared, sweep.designs[*sweep.chosen])))
                                  : py::object(py::none());
  return d;
}

// dyra qstudy from a study file (Figure 9's random Q): the CLI's JSON keys, the tidy CSV as text, and
// the best Q inside K_R as Q file text (None when no run inside K_R is stable). No checkpoint.
py::dict study(const std::string& path, int threads, const py::object& progress) {
  std::optional<PreparedStudy> prepared;
  QStudySummary s;
  std::atomic<bool> cancel{false};
  run_interruptibly(cancel, [&] {  // gamma = "upper" runs dyra certify while preparing
    prepared.emplace(prepare_study(path, load_study_file(path), threads));
    QStudyOptions& options = prepared->file.options;
    options.cancel = &cancel;
    options.progress = python_progress<std::size_t, std::size_t>(progress);
    s = run_q_study(prepared->model, prepared->scenario, options);
  });
  py::dict d = reported_fields(study_report(*prepared, s));
  d["csv"] = study_csv(*prepared, s, utc_timestamp());
  d["best_q_text"] = s.facts.inside > s.facts.inside_unstable ? py::object(py::str(study_best_q_text(*prepared, s)))
                                                              : py::object(py::none());
  return d;
}

// dyra simulate from its request's keywords: the CLI's report, and the time series (one row per
// sampling instant, columns t, q, q', q_d, e = q_d - q, tau; n each).
py::dict simulate(const Config& config, const py::args& args, const py::kwargs& kwargs) {
  const DualYoulaModel model = config.make_model();
  SimulationRequest request;
  set_from_arguments(bind_simulation_request(request), args, kwargs, "simulate");
  SimulationRun run;
  {
    py::gil_scoped_release release;
    run = run_simulation_request(config, model, request, OptionSpelling::kKeyword);
  }
  py::dict d = to_python(simulation_json(config, request, run));
  d["series"] = py::cast(run.summary.series);
  return d;
}

}  // namespace

void bind_robot(py::module_& m) {
  {
    BoundsRequest defaults;
    m.def("bounds", &bounds,
          request_doc(bind_bounds_request(defaults), "bounds", {},
                      "alpha_M and alpha_Psi from a robot model file and the controller's estimate, as dyra bounds "
                      "with the same options and report; proven='on' adds the proven upper bounds (interval "
                      "branch-and-bound)")
              .c_str());
  }

  {
    SimulationRequest defaults;
    m.def("simulate", &simulate, py::arg("config"),
          request_doc(bind_simulation_request(defaults), "simulate", {"config"},
                      "The true robot under its inner loop and K(Q) (K0 without a Q file), as dyra simulate with "
                      "the same options and report, and the time series")
              .c_str());
  }

  m.def("study", &study, py::arg("path"), py::kw_only(), py::arg("threads") = 0, py::arg("progress") = py::none(),
        "Random stable Q over loop-norm thresholds in nonlinear simulation (Figure 9), as dyra qstudy; "
        "progress(done, total) is called as runs complete, and Ctrl-C stops the study");
  m.def("design", &design, py::arg("path"), py::kw_only(), py::arg("order") = py::none(),
        py::arg("budget") = py::none(), py::arg("rho") = py::none(), py::arg("method") = "", py::arg("threads") = 0,
        py::arg("progress") = py::none(),
        "The best certified Q of a design file for the nonlinear loop's tracking error, as dyra design; "
        "progress(rho_index, evaluations, budget, best) is called as the search goes, and Ctrl-C stops it");
}

}  // namespace dyra::python
