// The dyra Python module: configs and models (from a TOML file or from numpy arrays), and the
// analyses as one call each, returning dicts whose keys and values are the CLI's JSON ones (the
// same field tables write both). The GIL is released while a run computes; errors become Python
// exceptions with the CLI's messages (ConfigError for a bad config, ValueError for a bad argument).

#include <fmt/format.h>
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <exception>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "dyra/core/delta_evaluation.hpp"
#include "dyra/core/dual_youla.hpp"
#include "dyra/core/fields.hpp"
#include "dyra/core/montecarlo.hpp"
#include "dyra/core/report.hpp"
#include "dyra/core/trajectory.hpp"
#include "dyra/core/version.hpp"
#include "dyra/io/bounds_setup.hpp"
#include "dyra/io/config.hpp"
#include "dyra/io/config_margin.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/design_setup.hpp"
#include "dyra/io/estimate_spec.hpp"
#include "dyra/io/robot_file.hpp"
#include "dyra/io/scenario_file.hpp"
#include "dyra/io/simulation_setup.hpp"
#include "dyra/io/study_setup.hpp"
#include "dyra/search/bracket.hpp"
#include "dyra/search/certify.hpp"
#include "dyra/search/margin.hpp"
#include "dyra/search/refine.hpp"

namespace py = pybind11;

namespace dyra {
namespace {

// Runs `work` on its own thread while this one, holding the GIL between waits, checks for Python
// signals every 50 ms: Ctrl-C (KeyboardInterrupt) sets `cancel`, waits for the run to stop at its
// next sample or evaluation, and raises. The work's own exception is rethrown here.
void run_interruptibly(std::atomic<bool>& cancel, const std::function<void()>& work) {
  std::exception_ptr failure;
  std::atomic<bool> done{false};
  std::thread worker([&] {
    try {
      work();
    } catch (...) {
      failure = std::current_exception();
    }
    done.store(true);
  });
  std::optional<py::error_already_set> interrupt;
  while (!done.load()) {
    {
      py::gil_scoped_release release;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (!interrupt && PyErr_CheckSignals() != 0) {
      interrupt.emplace();  // takes the pending KeyboardInterrupt
      cancel.store(true);
    }
  }
  worker.join();
  if (interrupt) throw *interrupt;
  if (failure) std::rethrow_exception(failure);
}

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
py::object to_python(const ReportValue& v) {
  using K = ReportValue::Kind;
  switch (v.kind) {
    case K::kNull:
      return py::none();
    case K::kBool:
      return py::bool_(v.boolean);
    case K::kInteger:
      return py::int_(v.integer);
    case K::kUnsigned:
      return py::int_(v.unsigned_integer);
    case K::kNumber:
      return py::float_(v.number);
    case K::kString:
      return py::str(v.text);
    case K::kList: {
      py::list list;
      for (const ReportValue& each : v.items) list.append(to_python(each));
      return list;
    }
    case K::kObject: {
      py::dict d;
      for (std::size_t k = 0; k < v.keys.size(); ++k) d[py::str(v.keys[k])] = to_python(v.items[k]);
      return d;
    }
    case K::kMatrix:
      return py::cast(v.matrix);
  }
  return py::none();
}

template <class S>
py::dict reported_fields(const S& s) {
  return to_python(report_of(s));
}

template <class T>
py::object to_python(const T& value) {
  return to_python(report_value(value));
}

// What every result starts with, as the CLI's provenance_json.
py::dict provenance(const Config& c) { return to_python(c.provenance()); }

void merge(py::dict& into, const py::dict& from) {
  for (auto item : from) into[item.first] = item.second;
}

// The sampling options a call may change, as the CLI's --samples, --seed, --threads, --reference.
// samples = 0 is the library's "from p and delta": as a keyword it must be None, as --samples is absent.
void check_samples_keyword(std::optional<std::uint64_t> samples) {
  if (samples && (*samples < 1 || *samples > kMaxSamples))
    throw std::invalid_argument(fmt::format(
        "samples={}: expected 1 to 2^40 = {}, or None for the count from p and delta", *samples, kMaxSamples));
}

Config with_sampling(Config c, std::optional<std::uint64_t> samples, std::optional<std::uint64_t> seed, int threads,
                     bool reference) {
  check_samples_keyword(samples);
  if (samples) c.monte_carlo.samples = *samples;
  if (seed) c.monte_carlo.seed = *seed;
  c.monte_carlo.threads = threads;
  if (reference) c.monte_carlo.method = MonteCarloMethod::kReference;
  return c;
}

// A model built from arrays in Python, with its bounds: what a config holds, without a file.
struct PlantModel {
  DualYoulaModel model;
  UncertaintyBounds bounds;
};

PlantModel make_plant_model(const Matrix& A11, const Matrix& B11, const Matrix& B13, const Matrix& C11,
                            const Matrix& C31, const std::vector<std::tuple<std::string, Index, Index, double>>& blocks,
                            const Matrix& K_D, std::optional<Matrix> D11, std::optional<Matrix> D13,
                            std::optional<Matrix> D31, std::optional<Matrix> K_A, std::optional<Matrix> K_B,
                            std::optional<Matrix> K_C) {
  GeneralizedPlant p;
  std::vector<double> radii;
  for (const auto& [name, rows, cols, radius] : blocks) {
    p.uncertainty.blocks.push_back({name, rows, cols});
    radii.push_back(radius);
  }
  check_structure(p.uncertainty);  // the config reader's rules for blocks
  const Index nw = p.uncertainty.rows(), nz = p.uncertainty.cols();
  p.A11 = A11, p.B11 = B11, p.B13 = B13, p.C11 = C11, p.C31 = C31;
  p.D11 = D11.value_or(Matrix::Zero(nz, nw));
  p.D13 = D13.value_or(Matrix::Zero(nz, B13.cols()));
  p.D31 = D31.value_or(Matrix::Zero(C31.rows(), nw));
  p.validate();
  Controller k;
  const Index nk = K_A ? K_A->rows() : 0;
  k.A = K_A.value_or(Matrix(0, 0));
  k.B = K_B.value_or(Matrix(nk, C31.rows()));
  k.C = K_C.value_or(Matrix(B13.cols(), nk));
  k.D = K_D;
  UncertaintyBounds bounds(std::move(radii));
  DualYoulaModel model(std::move(p), std::move(k));
  check_bounds(model.uncertainty(), bounds);
  check_well_posed(model, bounds);  // as a config's [[uncertainty.block]]
  return {std::move(model), std::move(bounds)};
}

MonteCarloOptions sampling_options(std::optional<std::uint64_t> samples, double p, double delta, std::uint64_t seed,
                                   int threads, bool reference) {
  check_samples_keyword(samples);
  MonteCarloOptions o;
  if (samples) o.samples = *samples;
  o.p = p;
  o.delta = delta;
  o.seed = seed;
  o.threads = threads;
  if (reference) o.method = MonteCarloMethod::kReference;
  return o;
}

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

// The certificate's fields, with its scalings named by block as in the CLI ({"d_M": ..., ...}).
py::dict certificate_fields(const UncertaintyStructure& blocks, const CertifySummary& s) {
  py::dict d = reported_fields(s);
  for (const char* key : {"scalings", "robust_stability_scalings"}) {
    const std::vector<double>& v = std::string(key) == "scalings" ? s.scalings : s.robust_stability_scalings;
    if (v.size() != blocks.size()) {
      d[key] = py::none();
      continue;
    }
    py::dict named;
    for (std::size_t k = 0; k < v.size(); ++k) named[py::str("d_" + blocks.blocks[k].name)] = v[k];
    d[key] = named;
  }
  return d;
}

py::dict certify_dict(const UncertaintyStructure& blocks, const CertifySummary& s) {
  py::dict d = certificate_fields(blocks, s);
  d["version"] = version();
  return d;
}

py::dict refine_dict(const RefineSummary& r) {
  py::dict d = reported_fields(r);
  d["delta"] = py::cast(r.delta);
  d["version"] = version();
  return d;
}

py::dict bracket_dict(const UncertaintyStructure& blocks, const BracketSummary& b) {
  py::dict d = reported_fields(b);
  const MonteCarloSummary& mc = b.refine.monte_carlo;
  d["p"] = mc.options.p;
  d["delta"] = mc.options.delta;
  d["samples"] = mc.samples;
  d["seed"] = mc.options.seed;
  d["certify"] = certificate_fields(blocks, b.certify);
  d["version"] = version();
  return d;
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

// What the model file holds that is not read literally (RobotFile::warnings), as the CLI's JSON.
py::list model_warnings(const RobotFile& robot) {
  py::list out;
  for (const ModelWarning& w : robot.warnings) out.append(w.message);
  return out;
}

// dyra bounds --json's keys for the bounds themselves.
py::dict bounds_dict(const RobotFile& robot, const Estimate& estimate, const BoundsSummary& s) {
  py::dict d;
  d["model"] = robot.path;
  d["model_hash"] = robot.hash;
  d["model_warnings"] = model_warnings(robot);
  d["robot"] = robot.robot.name;
  d["estimate"] = estimate.spec;
  d["inner_loop"] = to_string(estimate.loop);
  d["v_max"] = s.options.v_max;
  d["structure"] = to_string(s.options.structure);
  d["psi_method"] = to_string(s.options.psi_method);
  merge(d, reported_fields(s));
  d["version"] = version();
  return d;
}

py::dict bounds(const std::string& model, const std::string& estimate_spec, std::optional<double> v_max,
                const std::string& structure, const std::string& psi_method, const std::vector<int>& psi_joints,
                const std::vector<int>& psi_velocities, int points, int starts, const std::string& trajectory,
                const std::string& root, const std::string& tip, const std::map<std::string, double>& freeze,
                const std::string& proven, double gap, long proven_boxes, double proven_seconds, int threads) {
  BoundsRequest request;
  request.model = model;
  request.estimate = estimate_spec;
  request.trajectory = trajectory;
  request.chain = UrdfChain{root, tip, freeze};
  request.v_max = v_max;  // resolved as dyra bounds resolves --vmax
  request.structure = structure;
  request.psi_method = psi_method;
  request.psi_joints = psi_joints;  // 1-based, as the CLI and configs
  request.psi_velocities = psi_velocities;
  request.points = points;
  request.starts = starts;
  const PreparedBounds prepared = prepare_bounds(request, kBoundsKeywordNames);
  const bool want_proven = proven_bounds_wanted(prepared, proven, "proven");
  ProvenBoundsOptions po;
  po.gap_tolerance = gap;
  po.max_boxes = proven_boxes;
  po.max_seconds = proven_seconds;
  po.threads = threads;
  BoundsSummary s;
  ProvenBoundsSummary p;
  std::atomic<bool> cancel{false};
  po.cancel = &cancel;  // Ctrl-C stops the proof between batches, then raises KeyboardInterrupt
  run_interruptibly(cancel, [&] {
    s = compute_bounds(prepared);
    if (want_proven) p = prove_bounds(prepared, s, po);
  });
  py::dict d = bounds_dict(prepared.robot, prepared.estimate, s);
  d["proven_run"] = p.run;
  d["radii_source"] = p.run ? "proven" : "searched";
  if (p.run) d["proven"] = reported_fields(p);
  return d;
}

py::dict margin(const Config& base, const std::string& axis, std::optional<double> from, std::optional<double> to,
                double tolerance, int threads) {
  ParameterKey key{};
  if (!from_string(axis, &key))
    throw ConfigError("axis '" + axis + "': expected a numeric config key, one of " + name_list(ParameterKey{}));
  ConfigMarginOptions options;
  options.from = from;
  options.to = to;
  options.search.relative_tolerance = tolerance;
  options.search.threads = threads;
  MarginSummary m;
  {
    py::gil_scoped_release release;
    m = find_config_margin(base, key, options);
  }
  py::dict d = provenance(base);
  d["axis"] = axis;
  d["status"] = to_string(m.status);
  d["lower"] = m.lower;
  d["upper"] = m.upper;
  d["lower_certified"] = m.lower_certified;
  d["witness"] = py::cast(m.witness);
  d["witness_bounds"] = m.witness_bounds.radius;
  d["evaluations"] = m.evaluations;
  d["seconds"] = m.seconds;
  d["version"] = version();
  return d;
}

// dyra simulate --json's keys, and the time series: one row per sampling instant, columns t, q, q',
// q_d, e = q_d - q, tau (n each).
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
  py::dict d = reported_fields(design_report_header(prepared));
  py::list designs;
  for (const QDesignSummary& s : sweep.designs) {
    py::dict e = reported_fields(reported_design(prepared, s));
    e["certified_for_gamma"] = s.certified;
    e["certificate"] = design_certificate(prepared, s);
    designs.append(e);
  }
  d["designs"] = designs;
  d["chosen"] = sweep.chosen ? py::object(py::int_(*sweep.chosen)) : py::object(py::none());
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

py::dict simulate_scenario(const Config& config, const std::string& model_file, const std::string& estimate,
                           const std::string& trajectory, const std::string& q_file, std::optional<double> payload,
                           std::optional<Vector> q0, double ts, std::optional<double> duration, bool continuous,
                           double rtol, double atol, double speed_limit, bool joint_limits, double coulomb_smoothing,
                           const std::string& root, const std::string& tip,
                           const std::map<std::string, double>& freeze) {
  const DualYoulaModel model = config.make_model();
  SimulationRequest request;
  request.scenario.model = model_file;
  request.scenario.chain = UrdfChain{root, tip, freeze};
  request.scenario.estimate = estimate;
  request.scenario.trajectory = trajectory;
  request.scenario.payload = payload;
  request.scenario.q0 = q0;
  request.scenario.coulomb_smoothing = coulomb_smoothing;
  request.q_file = q_file;
  request.options.ts = ts;
  request.options.continuous_controller = continuous;
  request.options.speed_limit = speed_limit;
  request.options.check_joint_limits = joint_limits;
  request.options.integrator.relative_tolerance = rtol;
  request.options.integrator.absolute_tolerance = atol;
  request.duration = duration;
  const PreparedSimulation run = prepare_simulation(config, model, request);
  SimulationSummary s;
  {
    py::gil_scoped_release release;
    SimulationWorkspace workspace;
    s = simulate_robot(run.loaded.scenario, run.controller.controller, run.options, workspace);
  }
  py::dict d = to_python(config.provenance(/*with_radii=*/false));  // as dyra simulate: radii unused
  merge(d, reported_fields(simulation_report(request, run, s)));
  merge(d, reported_fields(s));
  d["model_warnings"] = model_warnings(run.loaded.robot);
  d["series"] = py::cast(s.series);
  return d;
}

}  // namespace
}  // namespace dyra

PYBIND11_MODULE(dyra, m) {
  using namespace dyra;
  m.doc() = "dyra, the double-Youla robustness analyzer: gamma_S of S(Delta) and the Q it admits";
  m.attr("__version__") = version();
  py::register_exception<ConfigError>(m, "ConfigError", PyExc_ValueError);

  py::class_<Config>(m, "Config", "A run configuration read from TOML, with its overrides applied")
      .def_readonly("path", &Config::path)
      .def_readonly("name", &Config::name)
      .def_readonly("hash", &Config::hash)
      .def_readonly("canonical", &Config::canonical)
      .def_property_readonly("model_type", [](const Config& c) { return std::string(to_string(c.model_type)); })
      .def_property_readonly("bounds", [](const Config& c) { return c.bounds.radius; })
      .def_property_readonly("block_names",
                             [](const Config& c) {
                               std::vector<std::string> names;
                               for (const UncertaintyBlock& b : c.uncertainty().blocks) names.push_back(b.name);
                               return names;
                             })
      .def(
          "with_value",
          [](const Config& c, const std::string& key, double value) {
            ParameterKey k{};
            if (!from_string(key, &k))
              throw ConfigError("key '" + key + "': expected a numeric config key, one of " +
                                name_list(ParameterKey{}));
            return c.with(k, value);
          },
          py::arg("key"), py::arg("value"), "This config with one parameter changed in memory (as --set would)");

  m.def("load_config", &load_config, py::arg("path"), py::arg("overrides") = std::vector<std::string>{},
        "Reads a TOML config; overrides are TABLE.KEY=VALUE strings, as --set");

  py::class_<PlantModel>(m, "Model", "A generalized plant, its blocks with radii, and K0 in state space")
      .def(py::init(&make_plant_model), py::arg("A11"), py::arg("B11"), py::arg("B13"), py::arg("C11"), py::arg("C31"),
           py::arg("blocks"), py::arg("K_D"), py::arg("D11") = py::none(), py::arg("D13") = py::none(),
           py::arg("D31") = py::none(), py::arg("K_A") = py::none(), py::arg("K_B") = py::none(),
           py::arg("K_C") = py::none(),
           "blocks: a list of (name, rows, cols, radius); K0 is u = K_D y + K_C x_K, x_K' = K_A x_K + K_B y")
      .def_static(
          "from_config",
          [](const Config& c) {
            return PlantModel{c.make_model(), c.bounds};
          },
          py::arg("config"))
      .def_property_readonly("bounds", [](const PlantModel& p) { return p.bounds.radius; })
      .def_property_readonly("states", [](const PlantModel& p) { return p.model.states(); })
      .def_property_readonly("inputs", [](const PlantModel& p) { return p.model.inputs(); })
      .def_property_readonly("outputs", [](const PlantModel& p) { return p.model.outputs(); });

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

  m.def("bounds", &bounds, py::arg("model"), py::arg("estimate"), py::kw_only(), py::arg("v_max") = py::none(),
        py::arg("structure") = "revolute", py::arg("psi_method") = "tightest-minv",
        py::arg("psi_joints") = std::vector<int>{}, py::arg("psi_velocities") = std::vector<int>{},
        py::arg("points") = 1 << 14, py::arg("starts") = 8, py::arg("trajectory") = "", py::arg("root") = "",
        py::arg("tip") = "", py::arg("freeze") = std::map<std::string, double>{}, py::arg("proven") = "off",
        py::arg("gap") = 0.01, py::arg("proven_boxes") = 4000000L, py::arg("proven_seconds") = 900.0,
        py::arg("threads") = 0,
        "alpha_M and alpha_Psi from a robot model file and the controller's estimate (as dyra bounds); "
        "proven='on' adds the proven upper bounds (interval branch-and-bound)");
  m.def("margin", &margin, py::arg("config"), py::arg("axis"), py::kw_only(), py::arg("from_") = py::none(),
        py::arg("to") = py::none(), py::arg("tolerance") = 1e-4, py::arg("threads") = 0,
        "The robust stability margin along one config key, with its destabilizing witness (as dyra margin)");

  m.def("simulate", &simulate_scenario, py::arg("config"), py::arg("model"), py::arg("estimate"), py::arg("trajectory"),
        py::kw_only(), py::arg("q") = "", py::arg("payload") = py::none(), py::arg("q0") = py::none(),
        py::arg("ts") = 0.005, py::arg("duration") = py::none(), py::arg("continuous") = false, py::arg("rtol") = 1e-6,
        py::arg("atol") = 1e-8, py::arg("speed_limit") = 50.0, py::arg("joint_limits") = true,
        py::arg("coulomb_smoothing") = 1e-3, py::arg("root") = "", py::arg("tip") = "",
        py::arg("freeze") = std::map<std::string, double>{},
        "The true robot under its inner loop and K(Q) (K0 without a Q file), as dyra simulate");

  m.def("study", &study, py::arg("path"), py::kw_only(), py::arg("threads") = 0, py::arg("progress") = py::none(),
        "Random stable Q over loop-norm thresholds in nonlinear simulation (Figure 9), as dyra qstudy; "
        "progress(done, total) is called as runs complete, and Ctrl-C stops the study");
  m.def("design", &design, py::arg("path"), py::kw_only(), py::arg("order") = py::none(),
        py::arg("budget") = py::none(), py::arg("rho") = py::none(), py::arg("method") = "", py::arg("threads") = 0,
        py::arg("progress") = py::none(),
        "The best certified Q of a design file for the nonlinear loop's tracking error, as dyra design; "
        "progress(rho_index, evaluations, budget, best) is called as the search goes, and Ctrl-C stops it");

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
}
