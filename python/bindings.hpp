#pragma once
// What the dyra Python module's files share (python/*.cpp): running a call interruptibly, progress
// callables, reports as Python objects, a config's sampling keywords, and the array-built Model.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "dyra/core/dual_youla.hpp"
#include "dyra/core/montecarlo.hpp"
#include "dyra/core/report.hpp"
#include "dyra/io/analysis_requests.hpp"
#include "dyra/io/config.hpp"
#include "dyra/io/request_options.hpp"

namespace dyra::python {

namespace py = pybind11;

// Runs `work` on its own thread while this one, holding the GIL between waits, checks for Python
// signals every 50 ms: Ctrl-C (KeyboardInterrupt) sets `cancel`, waits for the run to stop at its
// next sample or evaluation, and raises. The work's own exception is rethrown here.
void run_interruptibly(std::atomic<bool>& cancel, const std::function<void()>& work);

// A Python progress callable (None: none), called from the run's threads with the GIL taken. The
// function holds a pointer, not a reference count: copies of it are made without the GIL, and
// `callback` outlives the run.
template <class... Args>
std::function<void(Args...)> python_progress(const py::object& callback) {
  if (callback.is_none()) return {};
  const py::object* function = &callback;
  return [function](Args... args) {
    py::gil_scoped_acquire acquire;
    (*function)(args...);
  };
}

// A report as Python sees it: numbers stay floats (inf and nan included), matrices numpy arrays,
// objects dicts in the walk's order.
py::object to_python(const ReportValue& v);

template <class S>
py::dict reported_fields(const S& s) {
  return to_python(report_of(s));
}

template <class T>
py::object to_python(const T& value) {
  return to_python(report_value(value));
}

// What every result starts with, as the CLI's provenance_json.
py::dict provenance(const Config& c);
void merge(py::dict& into, const py::dict& from);

// The sampling options a call may change, as the CLI's --samples, --seed, --threads, --reference.
// samples = 0 is the library's "from p and delta": as a keyword it must be None, as --samples is absent.
void check_samples_keyword(std::optional<std::uint64_t> samples);
Config with_sampling(Config c, std::optional<std::uint64_t> samples, std::optional<std::uint64_t> seed, int threads,
                     bool reference);
MonteCarloOptions sampling_options(std::optional<std::uint64_t> samples, double p, double delta, std::uint64_t seed,
                                   int threads, bool reference);

// A request filled from a call: the positional arguments fill its required options in order, the
// keywords the rest by their keyword names; then the ranges and choices are checked as the CLI checks
// them (a ConfigError naming the keyword). An unknown keyword is a TypeError listing the known ones.
void set_from_arguments(const std::vector<BoundOption>& options, const py::args& args, const py::kwargs& kwargs,
                        const char* function);
// "bounds(model, estimate, *, v_max=None, ...)" (after `leading`, the arguments outside the
// request) and one line per keyword with its help: the docstring.
std::string request_doc(const std::vector<BoundOption>& options, const char* function,
                        const std::vector<std::string>& leading, const char* summary);
// The sampling request's options and `more`, for a docstring.
inline std::vector<BoundOption> with_sampling_options(SamplingRequest& sampling, std::vector<BoundOption> more) {
  std::vector<BoundOption> all = bind_options(sampling, sampling_request_options());
  all.insert(all.end(), more.begin(), more.end());
  return all;
}

// A model built from arrays in Python, with its bounds: what a config holds, without a file.
struct PlantModel {
  DualYoulaModel model;
  UncertaintyBounds bounds;
};

// The module's parts: configs and models; the analyses of a config or model (gamma, eval,
// certify, refine, bracket, margin); the robot commands (bounds, simulate, study, design).
void bind_configs(py::module_& m);
void bind_analyses(py::module_& m);
void bind_robot(py::module_& m);

}  // namespace dyra::python
