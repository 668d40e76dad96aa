#pragma once
// The planar elbow closed loop the step-5 tests share (Q studies and Q designs): K0 at gains (43)
// on the manipulator plant, and the AID scenario of models/elbow*.toml from its trajectory's start.

#include <string>

#include "dyra/core/dual_youla.hpp"
#include "dyra/core/youla_controller.hpp"
#include "dyra/io/robot_file.hpp"
#include "dyra/robot/inner_loop.hpp"
#include "dyra/robot/robot_plant.hpp"
#include "dyra/robot/robot_simulation.hpp"

namespace dyra::testing {

inline std::string source_file(const char* path) { return std::string(DYRA_SOURCE_DIR) + "/" + path; }

inline DualYoulaModel elbow_model() {
  return DualYoulaModel(make_manipulator_plant({}),
                        make_pd({Vector::Constant(2, 1000.0), Vector::Constant(2, 63.3), Vector::Zero(2)}));
}

inline RobotScenario elbow_scenario() {
  RobotScenario s;
  s.unloaded = load_robot_file(source_file("models/elbow.toml")).robot;
  s.estimate.loop = InnerLoop::kAID;
  s.estimate.model = load_robot_file(source_file("models/elbow_aid_estimate.toml")).robot;
  s.reference = load_trajectory_toml(source_file("models/elbow_trajectory.toml"), 2);
  s.x0 = Vector::Zero(4);
  s.x0.head(2) = s.reference.q0;
  return s;
}

// The elbow's AID loop closed through J (3 s, tight tolerances): K(Q) in continuous time, J with a Q
// at the sampling instants, or J with a continuous Q. The plant is built from `scenario` at each run,
// so a test may change the scenario first.
struct ElbowLoop {
  RobotScenario scenario = elbow_scenario();
  DualYoulaModel model = elbow_model();
  SimulationOptions options;
  SimulationWorkspace ws;
  ElbowLoop() {
    options.duration = 3.0;
    options.integrator.relative_tolerance = 1e-9;
    options.integrator.absolute_tolerance = 1e-11;
  }
  template <class F>
  SimulationSummary with_plant(F&& f) {
    const RobotModel truth(scenario.truth());
    const InverseDynamicsLaw law(truth.description(), scenario.unloaded, scenario.estimate, scenario.diagonal,
                                 scenario.coulomb_smoothing);
    RobotPlant plant(truth, law, scenario.coulomb_smoothing);
    return f(plant);
  }
  SimulationSummary continuous(const YoulaParameter& q) {
    SimulationOptions o = options;
    o.continuous_controller = true;
    return with_plant([&](RobotPlant& p) {
      return simulate(p, augmented_controller(model, q), scenario.reference, scenario.x0, o, ws);
    });
  }
  SimulationSummary sampled(SampledParameter& q) {
    return with_plant([&](RobotPlant& p) {
      return simulate_sampled_q(p, central_system(model), q, scenario.reference, scenario.x0, options, ws);
    });
  }
  SimulationSummary continuous_q(ContinuousParameter& q, ParameterEnergies* energies = nullptr) {
    return with_plant([&](RobotPlant& p) {
      return simulate_continuous_q(p, central_system(model), q, scenario.reference, scenario.x0, options, ws, energies);
    });
  }
};

}  // namespace dyra::testing
