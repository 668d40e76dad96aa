#include "dyra/io/simulation_setup.hpp"

#include <fmt/format.h>

#include <numbers>

#include "dyra/core/version.hpp"
#include "dyra/io/csv.hpp"
#include "dyra/io/input_error.hpp"
#include "dyra/io/urdf_file.hpp"
#include "dyra/robot/bounds.hpp"
#include "dyra/robot/robot_mjcf.hpp"

namespace dyra {

namespace {

// Where SID's and DS's M_hat diagonal comes from, for the report (empty for other loops).
std::string diagonal_source(const Estimate& e) {
  if (e.loop != InnerLoop::kSID && e.loop != InnerLoop::kDS) return {};
  if (e.diagonal.size() > 0) return "given by the estimate (diag=)";
  return fmt::format("the mean of diag M(q) over {} Sobol points of the joint ranges (no diag= given)",
                     BoundsOptions{}.sobol_points);
}

// What the error norms are computed on (the report's error_grid and the CSV header).
std::string error_grid_text(double ts) {
  return fmt::format("the {} s sampling grid (trapezoidal rule; the peak over its instants)", format_number(ts));
}

const RequestOptions<SimulationRequest>& request_options() {
  using R = SimulationRequest;
  static const RequestOptions<R> options = {
      {{.flag = "--q",
        .keyword = "q",
        .help = "Q file, linear ([q]) or a network ([network]; J and Q then run in continuous time) (default: Q = 0, "
                "the nominal K0)"},
       &R::q_file},
      {{.flag = "--duration", .keyword = "duration", .help = "simulated time T (s, default: the trajectory's)"},
       &R::duration},
      {{.flag = "--q0-deg",
        .keyword = "q0_deg",
        .help = "the initial joint positions in degrees (revolute joints)",
        .excludes = "--q0"},
       &R::q0_deg},
      {{.flag = "--qdot0-deg",
        .keyword = "qdot0_deg",
        .help = "the initial joint velocities in degrees/s (revolute joints)",
        .excludes = "--qdot0"},
       &R::qdot0_deg},
      {{.flag = "--out", .keyword = "out", .help = "tidy CSV time series (t, joint, q, qdot, q_d, error, tau)"},
       &R::out},
      {{.flag = "--plot", .keyword = "plot", .help = "PNG of the errors and torques"}, &R::plot},
      {{.flag = "--force", .keyword = "force", .help = "replace existing output files"}, &R::force},
      {{.flag = "--engine",
        .keyword = "engine",
        .help = "what integrates the robot: dyra (KDL, adaptive Bogacki-Shampine) or mujoco (MuJoCo's dynamics "
                "and RK4; a discrete controller)",
        .choices = {"dyra", "mujoco"}},
       &R::engine},
      {{.flag = "--tank-gain",
        .keyword = "tank_gain",
        .help = "run J in continuous time and Q at the sampling instants behind a gain tank: int ||s||^2 <= "
                "gamma_Q^2 int ||r||^2 + budget at every instant (gamma_Q; certified when gamma_Q gamma_upper < 1)",
        .min = 0.0},
       &R::tank_gain},
      {{.flag = "--tank-budget",
        .keyword = "tank_budget",
        .help = "--tank-gain: the tank's initial energy beta",
        .min = 0.0},
       &R::tank_budget},
      {{.flag = "--tank-out",
        .keyword = "tank_out",
        .help = "--tank-gain: the tank per instant as tidy CSV (t, scale, level, s_norm, energies)"},
       &R::tank_out},
      {{.flag = "--learner",
        .keyword = "learner",
        .help = "Q is an online learner (fxlms: a feedforward on the references, a normalized filtered-regressor "
                "LMS step on the tracking error every --learner-period samples), J in continuous time; behind "
                "the tank with --tank-gain",
        .choices = {"fxlms"}},
       &R::learner},
      {{.flag = "--learner-rate",
        .keyword = "learner_rate",
        .help = "--learner: the normalized step, in (0, 2)",
        .min = 1e-12,
        .max = 1.999999},
       &R::learner_rate},
      {{.flag = "--learner-period",
        .keyword = "learner_period",
        .help = "--learner: samples per update",
        .min = 1,
        .max = 1000000},
       &R::learner_period},
      {{.flag = "--mujoco-timestep",
        .keyword = "mujoco_timestep",
        .help = "--engine mujoco: MuJoCo's largest step (s; whole steps per sampling period)",
        .min = 1e-7,
        .max = 1.0},
       &R::mujoco_timestep},
  };
  return options;
}

const RequestOptions<ScenarioSpec>& scenario_options() {
  using R = ScenarioSpec;
  static const RequestOptions<R> options = {
      {{.flag = "--model",
        .keyword = "model",
        .help = "the true robot: DH table in TOML, URDF, MJCF (.xml), or an overlay on a URDF or MJCF",
        .required = true},
       &R::model},
      {{.flag = "--estimate",
        .keyword = "estimate",
        .help = "the inner loop: PFL | SID[:diag=..] | DS[:diag=..] | GC | NID | [AID:]FILE | payload:...",
        .required = true},
       &R::estimate},
      {{.flag = "--trajectory",
        .keyword = "trajectory",
        .help = "reference trajectory (TOML [trajectory])",
        .required = true},
       &R::trajectory},
      {{.flag = "--payload", .keyword = "payload", .help = "true payload mass in kg (default: the estimate's nominal)"},
       &R::payload},
      {{.flag = "--q0",
        .keyword = "q0",
        .help = "initial joint positions q1,q2,.. in rad (m) (default: the "
                "trajectory's q0)"},
       &R::q0},
      {{.flag = "--qdot0", .keyword = "qdot0", .help = "initial joint velocities in rad/s (m/s) (default: at rest)"},
       &R::qdot0},
      {{.flag = "--coulomb-smoothing",
        .keyword = "coulomb_smoothing",
        .help = "Coulomb friction as tanh(|q'|/v) with this v in rad/s (0: discontinuous)"},
       &R::coulomb_smoothing},
  };
  return options;
}

const RequestOptions<SimulationOptions>& simulation_options() {
  using R = SimulationOptions;
  static const RequestOptions<R> options = {
      {{.flag = "--ts", .keyword = "ts", .help = "sampling time of the controller and of the output (s)"}, &R::ts},
      {{.flag = "--continuous-controller",
        .keyword = "continuous",
        .help = "integrate K(Q) with the robot instead of sampling it (Theorem 3's continuous setting)"},
       &R::continuous_controller},
      {{.flag = "--speed-limit", .keyword = "speed_limit", .help = "|q'_i| above this is divergence (rad/s)"},
       &R::speed_limit},
      {{.flag = "--no-joint-limits",
        .keyword = "joint_limits",
        .help = "do not stop when a joint leaves its range (keyword: joint_limits=False)"},
       &R::check_joint_limits},
  };
  return options;
}

const RequestOptions<IntegratorOptions>& integrator_options() {
  using R = IntegratorOptions;
  static const RequestOptions<R> options = {
      {{.flag = "--rtol", .keyword = "rtol", .help = "integrator relative tolerance"}, &R::relative_tolerance},
      {{.flag = "--atol", .keyword = "atol", .help = "integrator absolute tolerance"}, &R::absolute_tolerance},
  };
  return options;
}

// A list of per-joint values given in degrees, in radians; a ConfigError naming the option otherwise.
std::optional<Vector> checked_state(const std::optional<Vector>& value, const std::string& name, int dof,
                                    const char* unit, double scale) {
  if (!value) return value;
  if (value->size() != dof)
    throw ConfigError(fmt::format("{} '{}': {} values; expected {} (one per joint, {})", name,
                                  option_value_text(const_cast<std::optional<Vector>*>(&value)), value->size(), dof,
                                  unit));
  return *value * scale;
}

}  // namespace

std::vector<BoundOption> bind_simulation_request(SimulationRequest& request) {
  std::vector<BoundOption> bound = bind_options(request.scenario, scenario_options());
  const auto append = [&](const std::vector<BoundOption>& more) {
    bound.insert(bound.end(), more.begin(), more.end());
  };
  append(bind_options(request.scenario.chain, urdf_chain_options()));
  append(bind_options(request, request_options()));
  append(bind_options(request.options, simulation_options()));
  append(bind_options(request.options.integrator, integrator_options()));
  return bound;
}

std::vector<std::string> simulation_inputs(const std::string& config_path, const SimulationRequest& request) {
  std::vector<std::string> inputs = {config_path, request.scenario.model, request.scenario.trajectory, request.q_file};
  if (request.scenario.estimate.rfind("AID:", 0) == 0) inputs.push_back(request.scenario.estimate.substr(4));
  return inputs;
}

PreparedSimulation prepare_simulation(const Config& config, const DualYoulaModel& model,
                                      const SimulationRequest& request, OptionSpelling spelling) {
  config.require_manipulator("a robot simulation (the robot closes the loop)");
  SimulationRequest named = request;
  const std::vector<BoundOption> bound = bind_simulation_request(named);
  check_options(bound, spelling);
  ScenarioSpec scenario = request.scenario;
  const auto exclusive = [&](const auto& rad, const auto& deg, const std::string& rad_name,
                             const std::string& deg_name) {
    if (rad && deg) throw ConfigError(fmt::format("{} and {}: give one", rad_name, deg_name));
  };
  const int dof = config.plant.dof;
  constexpr double kRadPerDegree = std::numbers::pi / 180.0;
  const std::string q0 = option_name(bound, &named.scenario.q0, spelling),
                    qdot0 = option_name(bound, &named.scenario.qdot0, spelling),
                    q0_deg = option_name(bound, &named.q0_deg, spelling),
                    qdot0_deg = option_name(bound, &named.qdot0_deg, spelling);
  exclusive(scenario.q0, request.q0_deg, q0, q0_deg);
  exclusive(scenario.qdot0, request.qdot0_deg, qdot0, qdot0_deg);
  scenario.q0 = checked_state(scenario.q0, q0, dof, "rad", 1.0);
  scenario.qdot0 = checked_state(scenario.qdot0, qdot0, dof, "rad/s", 1.0);
  if (request.q0_deg) scenario.q0 = checked_state(request.q0_deg, q0_deg, dof, "degrees", kRadPerDegree);
  if (request.qdot0_deg) scenario.qdot0 = checked_state(request.qdot0_deg, qdot0_deg, dof, "degrees/s", kRadPerDegree);
  PreparedSimulation run;
  run.loaded = load_scenario(config, scenario);
  run.options = request.options;
  run.options.duration = request.duration.value_or(run.loaded.scenario.reference.duration);
  std::string error;
  if (!run.options.IsValid(&error)) throw ConfigError(error);
  run.controller = load_controller(config, model, request.q_file, run.options);
  from_string(request.engine, &run.engine.engine);  // checked against its choices above
  if (run.controller.network) {
    SimulationRequest named = request;
    const std::vector<BoundOption> names = bind_simulation_request(named);
    if (request.tank_gain)
      throw ConfigError(
          fmt::format("{} with the network Q file {}: the network carries its own gain bound; a tank "
                      "runs a linear Q file's Q at the sampling instants",
                      option_name(names, &named.tank_gain, spelling), request.q_file));
    if (run.engine.engine == RobotEngine::kMujoco)
      throw ConfigError(
          fmt::format("{} mujoco with the network Q file {}: J and the network run in continuous time "
                      "with the robot, which needs dyra's integrator",
                      option_name(names, &named.engine, spelling), request.q_file));
    run.options.continuous_controller = true;  // J and the network run in continuous time
  }
  run.engine.mujoco_timestep = request.mujoco_timestep;
  if (request.tank_gain && run.engine.engine == RobotEngine::kMujoco) {
    SimulationRequest named = request;
    const std::vector<BoundOption> names = bind_simulation_request(named);
    throw ConfigError(
        fmt::format("{} with {} mujoco: the tank's J runs in continuous time with the robot, which "
                    "needs dyra's integrator",
                    option_name(names, &named.tank_gain, spelling), option_name(names, &named.engine, spelling)));
  }
  if (!request.learner.empty()) {
    SimulationRequest named = request;
    const std::vector<BoundOption> names = bind_simulation_request(named);
    if (!request.q_file.empty())
      throw ConfigError(fmt::format("{} and {}: the learner is the Q; give one",
                                    option_name(names, &named.learner, spelling),
                                    option_name(names, &named.q_file, spelling)));
    if (run.engine.engine == RobotEngine::kMujoco)
      throw ConfigError(
          fmt::format("{} with {} mujoco: J runs in continuous time with the robot, which needs dyra's "
                      "integrator",
                      option_name(names, &named.learner, spelling), option_name(names, &named.engine, spelling)));
  }
  if (request.tank_gain || !request.learner.empty())
    run.options.continuous_controller = true;  // J runs in continuous time
  if (!request.tank_gain && !request.tank_out.empty()) {
    SimulationRequest named = request;
    const std::vector<BoundOption> names = bind_simulation_request(named);
    throw ConfigError(fmt::format("{} needs {}", option_name(names, &named.tank_out, spelling),
                                  option_name(names, &named.tank_gain, spelling)));
  }
  if (run.engine.engine == RobotEngine::kMujoco)
    for (const std::string& change : balance_inertias_for_mujoco(run.loaded.scenario.unloaded))
      run.loaded.robot.warnings.push_back({ModelWarning::kEngine, "", "--engine mujoco: " + change});
  if (run.engine.engine == RobotEngine::kMujoco && run.options.continuous_controller) {
    SimulationRequest named = request;
    const std::vector<BoundOption> names = bind_simulation_request(named);
    throw ConfigError(fmt::format(
        "{} mujoco with {}: MuJoCo integrates the robot only, not a continuous controller's states; expected a "
        "discrete controller (without {})",
        option_name(names, &named.engine, spelling), option_name(names, &named.options.continuous_controller, spelling),
        option_name(names, &named.options.continuous_controller, spelling)));
  }
  return run;
}

std::string tank_csv(const Config& config, const SimulationRequest& request, const SimulationRun& run,
                     const std::string& timestamp) {
  std::string csv = fmt::format("# dyra {} simulate --tank-gain, written {}\n", version(), timestamp);
  csv += fmt::format("# config {} (hash {}), model {} (fnv1a {}), Q {} (fnv1a {}), ts {} s\n", config.path, config.hash,
                     request.scenario.model, run.prepared.loaded.robot.hash,
                     request.q_file.empty() ? "none (K0)" : request.q_file, run.prepared.controller.q_hash,
                     format_number(run.prepared.options.ts));
  csv += fmt::format(
      "# gain tank: gamma_Q {}, budget {}; level = budget + gamma_Q^2 input_energy - (output energy before t); s held "
      "over [t, t + ts) is scale times the candidate\n",
      format_number(request.tank_gain.value_or(0.0)), format_number(request.tank_budget));
  csv += "t,scale,level,s_norm,input_energy,output_energy\n";
  for (const GainTankRecord& r : run.tank_records)
    csv += fmt::format("{},{},{},{},{},{}\n", format_number(r.t), format_number(r.scale), format_number(r.level),
                       format_number(r.output_norm), format_number(r.input_energy), format_number(r.output_energy));
  return csv;
}

std::string simulation_csv(const Config& config, const SimulationRequest& request, const PreparedSimulation& run,
                           const SimulationSummary& s, const std::string& timestamp) {
  const SimulationOptions& o = run.options;
  const IntegratorOptions& integrator = o.integrator;
  std::string csv = fmt::format("# dyra {} simulate, written {}\n", version(), timestamp);
  csv += fmt::format("# config {} (hash {}), model {} (fnv1a {}), estimate '{}', trajectory {} (fnv1a {})\n",
                     config.path, config.hash, request.scenario.model, run.loaded.robot.hash,
                     run.loaded.scenario.estimate.spec, request.scenario.trajectory, run.loaded.trajectory_hash);
  csv +=
      fmt::format("# Q {} (fnv1a {}), {} {}, payload {} kg, ts {} s, T {} s, {} controller, rtol {}, atol {}\n",
                  request.q_file.empty() ? "none (K0)" : request.q_file, run.controller.q_hash,
                  run.controller.network ? "network, gain bound gamma_Q" : "||Q||_inf",
                  format_number(run.controller.q_norm), format_number(run.loaded.scenario.payload), format_number(o.ts),
                  format_number(o.duration), o.continuous_controller ? "continuous" : "discrete (ZOH)",
                  format_number(integrator.relative_tolerance), format_number(integrator.absolute_tolerance));
  {
    const Vector& x0 = run.loaded.scenario.x0;
    const Index n = x0.size() / 2;
    std::string q0, qdot0;
    for (Index i = 0; i < n; ++i) {
      q0 += fmt::format("{}{}", i ? "," : "", format_number(x0(i)));
      qdot0 += fmt::format("{}{}", i ? "," : "", format_number(x0(n + i)));
    }
    csv += fmt::format("# initial state: q0 = [{}] rad, qdot0 = [{}] rad/s\n", q0, qdot0);
  }
  csv += fmt::format("# error_l2 and error_peak on {}\n", error_grid_text(o.ts));
  if (run.engine.engine == RobotEngine::kMujoco)
    csv += fmt::format("# robot integrated by MuJoCo {} (RK4, at most {} s per step)\n", mujoco_version(),
                       format_number(run.engine.mujoco_timestep));
  if (const Vector& d = run.loaded.scenario.diagonal; d.size() > 0) {
    std::string values;
    for (Index i = 0; i < d.size(); ++i) values += fmt::format("{}{}", i ? "," : "", format_number(d(i)));
    csv += fmt::format("# inner loop: M_hat = diag({}), {}\n", values, diagonal_source(run.loaded.scenario.estimate));
  }
  csv += fmt::format("# verdict {}{}, error_l2 {}, error_peak {}\n", to_string(s.verdict),
                     s.reason.empty() ? "" : " (" + s.reason + ")", format_number(s.error_l2),
                     format_number(s.error_peak));
  csv += "# t in s; q, q_d, error = q_d - q in rad (m); qdot in rad/s; tau: the inner loop's torque (N m)\n";
  csv += "t,joint,q,qdot,q_d,error,tau\n";
  const int n = run.loaded.robot.robot.dof();
  for (Index i = 0; i < s.series.rows(); ++i) {
    const auto row = s.series.row(i);
    for (int j = 0; j < n; ++j)
      csv += fmt::format("{},{},{},{},{},{},{}\n", format_number(row(0)), j + 1, format_number(row(1 + j)),
                         format_number(row(1 + n + j)), format_number(row(1 + 2 * n + j)),
                         format_number(row(1 + 3 * n + j)), format_number(row(1 + 4 * n + j)));
  }
  return csv;
}

SimulationReport simulation_report(const SimulationRequest& request, const PreparedSimulation& run,
                                   const SimulationSummary& summary) {
  SimulationReport r;
  r.model = request.scenario.model;
  r.model_hash = run.loaded.robot.hash;
  r.estimate = run.loaded.scenario.estimate.spec;
  r.trajectory = request.scenario.trajectory;
  r.trajectory_hash = run.loaded.trajectory_hash;
  r.q_file = request.q_file;
  r.q_hash = run.controller.q_hash;
  r.q_norm = run.controller.q_norm;
  r.payload = run.loaded.scenario.payload;
  const Index n = run.loaded.scenario.x0.size() / 2;
  r.q0 = run.loaded.scenario.x0.head(n);
  r.qdot0 = run.loaded.scenario.x0.tail(n);
  r.ts = run.options.ts;
  r.duration = run.options.duration;
  r.controller_mode = !request.learner.empty()
                          ? (request.tank_gain ? "J continuous, an online learner sampled behind a gain tank"
                                               : "J continuous, an online learner sampled (no tank: not certified)")
                      : request.tank_gain                 ? "J continuous, Q sampled behind a gain tank"
                      : run.controller.network            ? "J and the network Q in continuous time"
                      : run.options.continuous_controller ? "continuous"
                                                          : "discrete";
  r.engine = run.engine.engine == RobotEngine::kMujoco
                 ? fmt::format("mujoco {}, RK4 at most {} s per step", mujoco_version(), run.engine.mujoco_timestep)
                 : std::string("dyra");
  r.error_grid = error_grid_text(run.options.ts);
  r.inner_loop_diagonal = run.loaded.scenario.diagonal;
  r.diagonal_source = diagonal_source(run.loaded.scenario.estimate);
  r.stable = summary.stable();
  r.version = version();
  return r;
}

}  // namespace dyra
