#pragma once
// Closed-loop simulation of a plant under an outer-loop controller u = K y, y = col(q, q', q_d,
// q'_d, q''_d), tracking a reference trajectory. The plant is the true robot under its inner loop
// (robot_plant.hpp) or a linear one (LinearUncertainPlant, the oracle the robot must match).
//
// Discrete controller (the default, as the paper's Figure 9): at t_k = k ts the controller samples
// y, updates its state and the plant's actuation (the inner loop's torque) is held until t_k+1 (ZOH).
// Continuous controller: the controller's states are integrated with the plant's and the actuation
// is evaluated at every stage (Theorem 3's setting). Either way the plant is integrated by the
// Bogacki-Shampine 3(2) pair between the sampling instants, which also form the output grid.
//
// Verdict (checked at every sampling instant; the run stops at the first failure):
//   diverged            the state or the actuation is not finite
//   above_speed_limit   some |q'_i| exceeds speed_limit
//   left_joint_limits   some q_i left the model's joint range [lower_i, upper_i] (a continuous joint
//                       has none: the plant's limits are infinite there, and q_i is never wrapped)
//   integration_failed  the integrator's step fell below its minimum (the error test cannot be met)

#include <string>
#include <string_view>

#include "dyra/core/continuous_parameter.hpp"
#include "dyra/core/fields.hpp"
#include "dyra/core/integrator.hpp"
#include "dyra/core/plant.hpp"
#include "dyra/core/sampled_parameter.hpp"
#include "dyra/core/state_space.hpp"
#include "dyra/core/trajectory.hpp"

namespace dyra {

class SimulatedPlant {
 public:
  virtual ~SimulatedPlant() = default;
  virtual int dof() const = 0;
  // The actuation held over a control period for the outer-loop command u at state x = (q, q').
  virtual void actuate(ConstVectorRef x, ConstVectorRef u, VectorRef held) = 0;
  // x' = f(x, held).
  virtual void derivative(ConstVectorRef x, ConstVectorRef held, VectorRef xdot) = 0;
  // Joint ranges checked for the verdict; empty vectors: none.
  virtual const Vector& lower_limits() const { return no_limits_; }
  virtual const Vector& upper_limits() const { return no_limits_; }
  // A plant simulated by another engine integrates itself between sampling instants: advance moves
  // x from t0 to t1 with `held` applied (a discrete controller only). The default, dyra's own
  // integrator, calls derivative.
  virtual bool integrates_itself() const { return false; }
  virtual IntegrationStatus advance(double /*t0*/, double /*t1*/, VectorRef /*x*/, ConstVectorRef /*held*/,
                                    IntegratorStatistics& /*statistics*/) {
    return IntegrationStatus::kOk;
  }

 private:
  Vector no_limits_;
};

// The uncertain double integrator F_u(G, Delta) of plant.hpp for a fixed Delta: x' = A11 x + B11 w +
// B13 u, w = (I - Delta D11)^-1 Delta (C11 x + D13 u). Needs D31 = 0 (y = C31 x + references).
class LinearUncertainPlant final : public SimulatedPlant {
 public:
  LinearUncertainPlant(const GeneralizedPlant& plant, ConstMatrixRef delta);
  int dof() const override { return plant_.dof; }
  void actuate(ConstVectorRef x, ConstVectorRef u, VectorRef held) override;
  void derivative(ConstVectorRef x, ConstVectorRef held, VectorRef xdot) override;
  // x' = A x + B u, the plant as one linear system (for the closed-form oracle).
  const Matrix& a() const { return a_; }
  const Matrix& b() const { return b_; }

 private:
  GeneralizedPlant plant_;
  Matrix a_, b_;
};

enum class SimulationVerdict { kStable, kDiverged, kAboveSpeedLimit, kLeftJointLimits, kIntegrationFailed };
const char* to_string(SimulationVerdict verdict);
bool from_string(std::string_view text, SimulationVerdict* verdict);
std::string name_list(SimulationVerdict);

struct SimulationOptions {
  double duration = 10.0;  // T (s)
  double ts = 0.005;       // sampling time (s): the controller's period and the output grid
  bool continuous_controller = false;
  IntegratorOptions integrator;
  double speed_limit = 50.0;  // rad/s (m/s): |q'_i| above it ends the run (above_speed_limit)
  bool check_joint_limits = true;
  bool record = true;  // keep the time series

  bool IsValid(std::string* error) const;
};

struct SimulationSummary {
  SimulationVerdict verdict = SimulationVerdict::kStable;
  std::string reason;     // for a failure: what left the region, where and when
  double end_time = 0.0;  // T, or the sampling instant of the failure
  // e = q_d - q on the sampling grid: error_l2 = sqrt(int_0^end ||e||^2 dt) (trapezoidal rule),
  // error_peak = max |e_i|.
  double error_l2 = 0.0, error_peak = 0.0;
  double max_speed = 0.0;   // max ||q'||_2 over the samples
  double max_torque = 0.0;  // max |actuation_i|
  IntegratorStatistics integrator;
  // One row per sampling instant: t, q (n), q' (n), q_d (n), e (n), actuation (n).
  Matrix series;

  bool stable() const { return verdict == SimulationVerdict::kStable; }
};

template <>
struct FieldTable<IntegratorStatistics> {
  using S = IntegratorStatistics;
  static constexpr auto fields =
      std::make_tuple(field("steps", &S::steps, kReported), field("rejected_steps", &S::rejected, kReported),
                      field("evaluations", &S::evaluations, kReported));
};

// The run's outcome as dyra simulate --json and the Python module report it (series goes to CSV).
template <>
struct FieldTable<SimulationSummary> {
  using S = SimulationSummary;
  static constexpr auto fields = std::make_tuple(
      field("verdict", &S::verdict, kReported), field("reason", &S::reason, kReported),
      field("end_time", &S::end_time, kReported), field("error_l2", &S::error_l2, kReported),
      field("error_peak", &S::error_peak, kReported), field("max_speed", &S::max_speed, kReported),
      field("max_torque", &S::max_torque, kReported), field("integrator", &S::integrator, kReported | kInlined));
};

// Scratch of one thread; sized on first use, then reused.
struct SimulationWorkspace {
  BogackiShampine stepper;
  Vector z, xc, xc_next, y, u, held, ref_q, ref_qd, ref_qdd, xdot;
  Vector s, ext, jout;  // simulate_sampled_q: s held, (y, s), (u, r)
  Vector r_previous;    // simulate_continuous_q's energies: r at the instant before
};

// Simulates `plant` from x0 = (q0, q'0) under `controller` (continuous, or discrete at options.ts
// per options.continuous_controller; inputs y = 5n, outputs u = n), its state starting at 0.
// Throws std::invalid_argument for sizes that do not fit or invalid options.
SimulationSummary simulate(SimulatedPlant& plant, const StateSpace& controller, const SinusoidTrajectory& reference,
                           ConstVectorRef x0, const SimulationOptions& options, SimulationWorkspace& workspace);

// K(Q) with J in continuous time and Q at the sampling instants (the setting of the certificate for a
// nonlinear or learning Q, docs/learning-inside-the-certified-set.md): `central` is J (inputs (y, s),
// outputs (u, r); central_system in youla_controller.hpp), integrated with the plant together with
// int_0^t ||r||^2; at each t_k, s_k = q(r_k) is held to t_k+1 (options.continuous_controller is
// implied). Throws std::invalid_argument for sizes that do not fit or a plant that integrates itself.
SimulationSummary simulate_sampled_q(SimulatedPlant& plant, const StateSpace& central, SampledParameter& q,
                                     const SinusoidTrajectory& reference, ConstVectorRef x0,
                                     const SimulationOptions& options, SimulationWorkspace& workspace);

// Q's input and output energies over a run, int ||r||^2 and int ||s||^2, by the trapezoidal rule on the
// sampling grid (simulate_continuous_q).
struct ParameterEnergies {
  double input = 0.0, output = 0.0;
  Vector input_rows;  // int r_j^2 per row of r (their sum is `input`)
};

// K(Q) with J and Q both in continuous time, integrated with the plant (the certificate's setting for
// a nonlinear Q with a gain bound, network_parameter.hpp): `central` is J, `q` a ContinuousParameter
// whose states follow J's in the integrated state. With a linear strictly proper Q
// (network_from_linear) it is simulate with augmented_controller and a continuous controller.
// `energies` (optional) receives Q's signal energies. Throws as simulate_sampled_q.
SimulationSummary simulate_continuous_q(SimulatedPlant& plant, const StateSpace& central, ContinuousParameter& q,
                                        const SinusoidTrajectory& reference, ConstVectorRef x0,
                                        const SimulationOptions& options, SimulationWorkspace& workspace,
                                        ParameterEnergies* energies = nullptr);

}  // namespace dyra
