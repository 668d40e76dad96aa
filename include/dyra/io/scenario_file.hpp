#pragma once
// A robot run as dyra simulate and the Python module read it: the scenario from a model file, an
// estimate and a trajectory file, and the outer loop K(Q) from a Q file (K0 without one).

#include <optional>
#include <string>

#include "dyra/core/youla_controller.hpp"
#include "dyra/io/config.hpp"
#include "dyra/io/network_file.hpp"
#include "dyra/io/robot_file.hpp"
#include "dyra/robot/robot_simulation.hpp"

namespace dyra {

struct ScenarioSpec {
  std::string model, estimate, trajectory;  // files, and the --estimate text
  UrdfChain chain;                          // of a URDF model
  std::optional<double> payload;            // unset: a payload estimate's nominal, else the file's payload
  // The initial state, SI units as everywhere in dyra (rad and rad/s, m and m/s; every front end
  // also takes degrees under a _deg name): q0 unset is the trajectory's start, qdot0 unset rest.
  std::optional<Vector> q0, qdot0;
  double coulomb_smoothing = 1e-3;
};

struct LoadedScenario {
  RobotFile robot;
  RobotScenario scenario;  // valid, with its M_hat diagonal resolved
  std::string trajectory_hash;
};

// `config` must be a manipulator config with the robot's joint count. Throws ConfigError naming the
// file, the flag or the value, and what was expected.
LoadedScenario load_scenario(const Config& config, const ScenarioSpec& spec);

struct LoadedController {
  StateSpace controller;  // K(Q) as implemented (continuous, or discrete at options.ts); J for a network
  YoulaParameter q;       // the Q it closes (zero for K0 and for a network)
  std::string q_hash = "none";
  double q_norm = 0.0;                 // ||Q||_inf, or a network's recorded gain bound gamma_Q
  std::optional<NetworkFile> network;  // a network Q file: J and the network run in continuous time
};

// K(Q) for the Q file at `q_path` (a linear [q] file or a [network] one), or K0 when it is empty.
// Throws ConfigError.
LoadedController load_controller(const Config& config, const DualYoulaModel& model, const std::string& q_path,
                                 const SimulationOptions& options);

}  // namespace dyra
