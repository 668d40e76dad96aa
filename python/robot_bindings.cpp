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

// Splits the progress callable off a call's keywords (it is not an option of the request).
py::object take_progress(py::kwargs& kwargs) {
  if (!kwargs.contains("progress")) return py::none();
  py::object progress = kwargs["progress"];
  PyDict_DelItemString(kwargs.ptr(), "progress");
  return progress;
}

// dyra design from a design file with its options as keywords (order, rho, budget, method, out_q,
// out, plot, resume... as the CLI's flags): the CLI's JSON keys, and the chosen design's Q file text
// (None when no design is certified) to write or pass on.
py::dict design(const py::args& args, const py::kwargs& kwargs) {
  py::kwargs rest = kwargs;
  const py::object progress = take_progress(rest);
  DesignRequest request;
  set_from_arguments(bind_design_request(request), args, rest, "design");
  const auto call = python_progress<std::size_t, int, int, double>(progress);
  DesignRun run;
  std::atomic<bool> cancel{false};
  run_interruptibly(cancel, [&] {  // gamma = "upper" runs dyra certify while preparing
    run = run_design_request(request, OptionSpelling::kKeyword,
                             call ? [&](const PreparedDesign&, std::size_t k, int done, int budget,
                                        double best) { call(k, done, budget, best); }
                                  : std::function<void(const PreparedDesign&, std::size_t, int, int, double)>(),
                             &cancel);
  });
  check_design_q_written(request, run, OptionSpelling::kKeyword);
  const PreparedDesign& prepared = *run.prepared;
  const QDesignSweepSummary& sweep = run.sweep;
  py::dict d = to_python(design_sweep_report(prepared, sweep));
  d["q_file_text"] = sweep.chosen ? py::object(py::str(design_q_file_text(prepared, sweep.designs[*sweep.chosen])))
                                  : py::object(py::none());
  return d;
}

// dyra qstudy from a study file (Figure 9's random Q) with its options as keywords (out, plot, best_q,
// resume... as the CLI's flags): the CLI's JSON keys, the tidy CSV as text, and the best Q inside K_R as
// Q file text (None when no run inside K_R is stable).
py::dict study(const py::args& args, const py::kwargs& kwargs) {
  py::kwargs rest = kwargs;
  const py::object progress = take_progress(rest);
  StudyRequest request;
  set_from_arguments(bind_study_request(request), args, rest, "study");
  StudyRun run;
  std::atomic<bool> cancel{false};
  run_interruptibly(cancel, [&] {  // gamma = "upper" runs dyra certify while preparing
    run = run_study_request(request, OptionSpelling::kKeyword, python_progress<std::size_t, std::size_t>(progress),
                            &cancel);
  });
  const PreparedStudy& prepared = *run.prepared;
  const QStudySummary& s = run.summary;
  py::dict d = reported_fields(study_report(prepared, s));
  d["csv"] = study_csv(prepared, s, utc_timestamp());
  d["best_q_text"] = s.facts.inside > s.facts.inside_unstable ? py::object(py::str(study_best_q_text(prepared, s)))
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

  {
    StudyRequest defaults;
    m.def("study", &study,
          (request_doc(bind_study_request(defaults), "study", {},
                       "Random stable Q over loop-norm thresholds in nonlinear simulation (Figure 9), as dyra qstudy "
                       "with the same options and report; progress(done, total), a keyword, is called as runs "
                       "complete, and Ctrl-C stops the study (with out, resume=True continues it)") +
           "progress: a callable, or None\n")
              .c_str());
  }
  {
    DesignRequest defaults;
    m.def("design", &design,
          (request_doc(bind_design_request(defaults), "design", {},
                       "The best certified Q of a design file for the nonlinear loop's tracking error, as dyra design "
                       "with the same options and report; progress(rho_index, evaluations, budget, best), a keyword, "
                       "is called as the search goes, and Ctrl-C stops it (with out or out_q, resume=True continues "
                       "it)") +
           "progress: a callable, or None\n")
              .c_str());
  }
}

}  // namespace dyra::python
