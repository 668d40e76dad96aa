#pragma once
// One robot simulation made ready to run, as dyra simulate and the Python module run it (the
// scenario, K(Q) or K0, and the validated options), and the text of its outputs: the tidy time
// series CSV and the report's fields.

#include <optional>
#include <string>
#include <vector>

#include "dyra/core/dual_youla.hpp"
#include "dyra/core/fields.hpp"
#include "dyra/core/online_learner.hpp"
#include "dyra/core/sampled_parameter.hpp"
#include "dyra/io/config.hpp"
#include "dyra/io/request_options.hpp"
#include "dyra/io/scenario_file.hpp"
#include "dyra/robot/robot_simulation.hpp"

namespace dyra {

// What the caller asks dyra simulate for; every option is listed once (bind_simulation_request), the
// initializers being the defaults.
struct SimulationRequest {
  ScenarioSpec scenario;
  std::string q_file;              // empty: K0
  SimulationOptions options;       // its duration is replaced by `duration`
  std::optional<double> duration;  // unset: the trajectory's
  // The initial state in degrees and degrees/s (revolute joints), instead of scenario.q0 and qdot0.
  std::optional<Vector> q0_deg, qdot0_deg;
  std::string out, plot;                                   // the tidy CSV time series and its PNG
  bool force = false;                                      // replace existing output files
  std::string engine = to_string(EngineOptions{}.engine);  // what integrates the robot (RobotEngine's names)
  // Set: J runs in continuous time, Q at the sampling instants behind a gain tank of this gain
  // gamma_Q and budget beta (sampled_parameter.hpp).
  std::optional<double> tank_gain;
  double tank_budget = 0.0;
  std::string tank_out;  // the tank's record per instant, tidy CSV
  // Set ("fxlms"): Q is the online learner of online_learner.hpp instead of a Q file's, at the
  // sampling instants with J in continuous time (behind the tank when tank_gain is set).
  std::string learner;
  double learner_rate = OnlineLearnerOptions{}.rate;
  int learner_period = OnlineLearnerOptions{}.period;
  double mujoco_timestep = EngineOptions{}.mujoco_timestep;
};
// Every option of the request (its scenario's, chain's, simulation's and integrator's members
// included), bound to `request`, as a front end fills them.
std::vector<BoundOption> bind_simulation_request(SimulationRequest& request);

struct PreparedSimulation {
  LoadedScenario loaded;
  LoadedController controller;
  SimulationOptions options;  // valid, with the duration resolved
  EngineOptions engine;
};

// Every file the simulation reads, for the output-path checks before anything runs.
std::vector<std::string> simulation_inputs(const std::string& config_path, const SimulationRequest& request);

// Loads the scenario and the controller; `config` must be a manipulator config (model.dof = the
// robot's joints). Throws ConfigError naming the file, the flag or keyword (as `spelling` spells it)
// or the value, and what was expected.
PreparedSimulation prepare_simulation(const Config& config, const DualYoulaModel& model,
                                      const SimulationRequest& request,
                                      OptionSpelling spelling = OptionSpelling::kFlag);

// The tidy time series: a commented header (version, `timestamp`, provenance, verdict and error
// norms, units), the column line, one row per sample time and joint.
std::string simulation_csv(const Config& config, const SimulationRequest& request, const PreparedSimulation& run,
                           const SimulationSummary& summary, const std::string& timestamp);

// What a simulation's report holds besides the config's provenance and the summary's own fields
// (dyra simulate --json, dyra.simulate in Python), from one field table.
struct SimulationReport {
  std::string model, model_hash, estimate, trajectory, trajectory_hash, q_file, q_hash;
  double q_norm = 0.0, payload = 0.0, ts = 0.0, duration = 0.0;
  Vector q0, qdot0;             // the initial state (rad, rad/s)
  std::string controller_mode;  // "continuous" or "discrete"
  std::string engine;           // "dyra" or "mujoco MuJoCo-version, RK4 at most DT s per step"
  // What error_l2 and error_peak are computed on: the ts grid in either mode (a continuous controller
  // is integrated with the robot, but the norms are still read at the sampling instants).
  std::string error_grid;
  // SID and DS: M_hat's diagonal the inner loop used, and where it came from ("diag=" of the
  // estimate, or the workspace mean); empty for the other loops.
  Vector inner_loop_diagonal;
  std::string diagonal_source;
  bool stable = false;
  std::string version;
};
SimulationReport simulation_report(const SimulationRequest& request, const PreparedSimulation& run,
                                   const SimulationSummary& summary);

// dyra simulate whole, as both front ends run it: the output paths checked before anything runs
// (against `config.path` and every input), the run, and the --out CSV and --plot PNG written.
// What the gain tank did over a run (--tank-gain).
struct TankReport {
  double gain = 0.0, budget = 0.0;
  long samples = 0, scaled_samples = 0;
  double min_scale = 1.0;
  double input_energy = 0.0, output_energy = 0.0;  // int ||r||^2 and sum ||s_k||^2 h at the end
  double final_level = 0.0;                        // E at the last instant
  // max over the instants of sum ||s||^2 h - (gamma_Q^2 int ||r||^2 + beta), relative to the right side:
  // <= 0 up to rounding.
  double worst_excess = 0.0;
};
template <>
struct FieldTable<TankReport> {
  using S = TankReport;
  static constexpr auto fields = std::make_tuple(
      field("gain", &S::gain, kReported), field("budget", &S::budget, kReported),
      field("samples", &S::samples, kReported), field("scaled_samples", &S::scaled_samples, kReported),
      field("min_scale", &S::min_scale, kReported), field("input_energy", &S::input_energy, kReported),
      field("output_energy", &S::output_energy, kReported), field("final_level", &S::final_level, kReported),
      field("worst_excess", &S::worst_excess, kReported));
};

// What a network Q did over a run (a [network] Q file): its bound and its signals' energies.
struct NetworkReport {
  double gain_bound = 0.0;     // the file's gamma_Q (what certification uses)
  double computed_gain = 0.0;  // Lipschitz bound x ||F||_inf from the weights, <= gain_bound
  double lipschitz = 0.0, filter_norm = 0.0;
  double input_energy = 0.0, output_energy = 0.0;  // int ||r||^2, int ||s||^2 (trapezoidal, ts grid)
  double measured_gain = 0.0;                      // sqrt(output / input): <= computed_gain
};
template <>
struct FieldTable<NetworkReport> {
  using S = NetworkReport;
  static constexpr auto fields = std::make_tuple(
      field("gain_bound", &S::gain_bound, kReported), field("computed_gain", &S::computed_gain, kReported),
      field("lipschitz", &S::lipschitz, kReported), field("filter_norm", &S::filter_norm, kReported),
      field("input_energy", &S::input_energy, kReported), field("output_energy", &S::output_energy, kReported),
      field("measured_gain", &S::measured_gain, kReported));
};

struct SimulationRun {
  PreparedSimulation prepared;
  SimulationSummary summary;
  double seconds = 0.0;  // the integration's wall-clock time
  std::optional<TankReport> tank;
  std::vector<GainTankRecord> tank_records;  // one per sampling instant
  std::optional<NetworkReport> network;
};

// The tank's records as tidy CSV (t, scale, level, s_norm, input_energy, output_energy) under a
// commented header with the version, `timestamp`, the config, model, Q and the tank's gain and budget.
std::string tank_csv(const Config& config, const SimulationRequest& request, const SimulationRun& run,
                     const std::string& timestamp);
SimulationRun run_simulation_request(const Config& config, const DualYoulaModel& model,
                                     const SimulationRequest& request, OptionSpelling spelling);

// dyra simulate --json and the Python dict (which adds the time series): the config's provenance
// without its radii (the estimate is used, not them), the report, the summary and the run's facts.
ReportValue simulation_json(const Config& config, const SimulationRequest& request, const SimulationRun& run);
// The report as dyra simulate prints it for a reader.
std::string simulation_text(const Config& config, const SimulationRequest& request, const SimulationRun& run);

template <>
struct FieldTable<SimulationReport> {
  using S = SimulationReport;
  static constexpr auto fields = std::make_tuple(
      field("model", &S::model, kReported), field("model_hash", &S::model_hash, kReported),
      field("estimate", &S::estimate, kReported), field("trajectory", &S::trajectory, kReported),
      field("trajectory_hash", &S::trajectory_hash, kReported), field("q_file", &S::q_file, kReported),
      field("q_hash", &S::q_hash, kReported), field("q_norm", &S::q_norm, kReported),
      field("payload", &S::payload, kReported), field("q0", &S::q0, kReported), field("qdot0", &S::qdot0, kReported),
      field("ts", &S::ts, kReported), field("duration", &S::duration, kReported),
      field("controller_mode", &S::controller_mode, kReported), field("engine", &S::engine, kReported),
      field("error_grid", &S::error_grid, kReported), field("inner_loop_diagonal", &S::inner_loop_diagonal, kReported),
      field("diagonal_source", &S::diagonal_source, kReported), field("stable", &S::stable, kReported),
      field("version", &S::version, kReported));
};

}  // namespace dyra
