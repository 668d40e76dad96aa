#pragma once
// Designing Q inside the certified set (dyra design): the best K(Q) found for the nonlinear closed
// loop's tracking error, searched only over Q that are stable (q_parameterization.hpp) and scaled
// onto ||Q||_inf gamma <= rho, so every candidate is a certified robustly stabilizing K(Q) when
// rho < 1 and gamma is a certified upper bound of gamma_S.
//
// The objective of theta is the mean over the training cases c (payloads, and trajectories) of
// error_l2(K(Q), c) / error_l2(K0, c): 1 is K0, below 1 is better. A run that does not end stable scores
// kUnstablePenalty. The search is NLopt's, derivative-free (the objective is a simulation):
//   multistart: BOBYQA (Powell's bound-constrained quadratic models) from `starts` points, the
//     first Q = 0 (theta's gains 0, poles mid-range), then the warm start if given, the rest uniform
//     in the box from (seed, start) streams; the budget is split evenly.
//   global: CRS2 with local mutation (Kaelo and Ali) on half the budget, seeded from `seed`, then
//     BOBYQA from its best point on the rest.
// Afterwards the design, K0 and an optional comparison Q are simulated on the test cases, which the
// search never sees. Evaluations are counted, not timed, so the same options give the same Q
// for any thread count (threads only share the payloads of one evaluation).

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dyra/core/dual_youla.hpp"
#include "dyra/core/fields.hpp"
#include "dyra/core/network_family.hpp"
#include "dyra/core/q_parameterization.hpp"
#include "dyra/robot/robot_simulation.hpp"

namespace dyra {

enum class DesignMethod { kMultistart, kGlobal };
const char* to_string(DesignMethod method);
bool from_string(std::string_view text, DesignMethod* method);  // false for an unknown name
std::string name_list(DesignMethod);

// What the search runs over: a linear Q of `parameterization` (K(Q) discrete or continuous per the
// simulation options), or a network Q of `network` (network_family.hpp; J and the network run in
// continuous time, and so do K0 and the comparison Q, so that every error is of the same loop).
enum class DesignFamily { kLinear, kNetwork };
const char* to_string(DesignFamily family);
bool from_string(std::string_view text, DesignFamily* family);
std::string name_list(DesignFamily);

inline constexpr double kUnstablePenalty = 1e3;

// One objective evaluation of a search, as a checkpoint records it.
struct RecordedEvaluation {
  std::vector<double> theta;  // the point the search asked for (before the projection)
  double value = 0.0;         // the training objective there
};

struct QDesignOptions {
  DesignFamily family = DesignFamily::kLinear;
  QParameterization parameterization;  // dof is set from the scenario; gain 0: 2 rho / gamma
  // kNetwork: hidden, filter_pole and feedback_only; design_q sets dof, row_scale (each row's RMS under
  // K0 over the training cases) and output_gain ((rho / gamma) / ||F||_inf).
  NetworkFamily network;
  double gamma = 0.0;  // the gamma of the loop norm (> 0): gamma_upper for a certified design
  double rho = 0.95;   // the loop norm allowed; >= 1 only with allow_uncertified
  bool allow_uncertified = false;
  double v_max = 10.0;  // the bounds' speed limit (rad/s): held-out design runs above it are counted
  // The cases: every payload (kg) with every trajectory. No trajectories: the scenario's own (and its
  // x0); given ones start at their q0 at rest. A test case must differ from every training case.
  std::vector<double> train_payloads, test_payloads;
  std::vector<SinusoidTrajectory> train_trajectories, test_trajectories;
  DesignMethod method = DesignMethod::kMultistart;
  int budget = 1000;  // objective evaluations in all (each simulates every training payload)
  int starts = 4;     // multistart
  std::uint64_t seed = 1;
  int threads = 0;  // 0: every hardware thread
  SimulationOptions simulation;
  std::optional<YoulaParameter> compare;  // e.g. the best random Q of a Figure 9 study, run as it is
  // A further start (a point of this parameterization's box, its gain resolved), after Q = 0: a
  // Pareto sweep starts each rho from the design of the rho before (see warm_start_for).
  std::vector<double> warm_start;
  const std::atomic<bool>* cancel = nullptr;
  // Serialized, from the search's thread: the evaluation count and the best objective so far.
  std::function<void(int evaluations, int budget, double best)> progress;
  // Every candidate the search evaluates, after the projection (tests check stability and norm).
  std::function<void(const YoulaParameter& q, double loop_norm)> on_candidate;
  // Every evaluation computed (not replayed) as it completes, with its 1-based number; serialized,
  // in evaluation order: a checkpoint's row.
  std::function<void(int evaluation, const RecordedEvaluation& recorded)> on_evaluation;
  // An interrupted search's evaluations, in order: evaluation k takes replay[k].value instead of
  // simulating. The search is deterministic, so it asks for replay[k].theta again, bit for bit; when
  // it does not (another build, or another file's rows), design_q throws std::invalid_argument.
  const std::vector<RecordedEvaluation>* replay = nullptr;

  bool IsValid(std::string* error) const;
};

// One held-out case: errors of K0, of the design and of the comparison Q (NaN without one).
struct DesignTestRun {
  double payload = 0.0;
  int trajectory = 0;  // index into test_trajectories (0 without them)
  double error_q0 = 0.0, error_design = 0.0, error_compare = 0.0;
  double max_speed_design = 0.0;  // max ||q'|| of the design's run
  SimulationVerdict verdict_q0 = SimulationVerdict::kStable, verdict_design = SimulationVerdict::kStable,
                    verdict_compare = SimulationVerdict::kStable;
};

struct QDesignSummary {
  YoulaParameter q;                         // the design, scaled onto the certified set (zero for a network)
  std::optional<NetworkParameter> network;  // a network design, scaled onto the certified set
  NetworkGainBound network_bound;           // its gain bound: q_norm is network_bound.gain
  std::vector<double> theta;                // its point in the box (before the projection's scale)
  double gain = 0.0, scale = 1.0;           // the box's gain, and the projection's scale of the design
  double gamma = 0.0, rho = 0.0;
  double q_norm = 0.0, loop_norm = 0.0;  // ||Q||_inf and gamma ||Q||_inf of the design
  bool certified = false;                // loop_norm < 1
  double train_objective = 1.0;          // mean relative training error (K0: 1)
  double max_candidate_loop_norm = 0.0;  // over every candidate evaluated
  int evaluations = 0, dimension = 0;
  std::vector<DesignTestRun> test;
  double test_error_q0 = 0.0, test_error_design = 0.0, test_error_compare = 0.0;  // means over test cases
  int test_unstable = 0;             // held-out design runs that did not end stable
  double test_max_speed = 0.0;       // max ||q'|| over the held-out design runs
  int test_above_v_max = 0;          // held-out design runs faster than v_max (outside the bounds' region)
  double improvement = 0.0;          // 1 - test_error_design / test_error_q0 (> 0: better than K0)
  double compare_improvement = 0.0;  // the same for the comparison Q (NaN without one)
  double compare_loop_norm = 0.0;    // gamma ||Q_compare||_inf (NaN without one)
  bool complete = true;              // false when cancelled (then the best so far)
  double seconds = 0.0;
  int threads = 0;
};

template <>
struct FieldTable<QDesignSummary> {
  using S = QDesignSummary;
  static constexpr auto fields = std::make_tuple(
      field("gamma", &S::gamma, kReported), field("rho", &S::rho, kReported), field("q_norm", &S::q_norm, kReported),
      field("loop_norm", &S::loop_norm, kReported), field("certified", &S::certified, kReported),
      field("train_objective", &S::train_objective, kReported),
      field("max_candidate_loop_norm", &S::max_candidate_loop_norm, kReported),
      field("evaluations", &S::evaluations, kReported), field("dimension", &S::dimension, kReported),
      field("test_error_q0", &S::test_error_q0, kReported),
      field("test_error_design", &S::test_error_design, kReported),
      field("test_error_compare", &S::test_error_compare, kReported),
      field("test_unstable", &S::test_unstable, kReported), field("test_max_speed", &S::test_max_speed, kReported),
      field("test_above_v_max", &S::test_above_v_max, kReported), field("improvement", &S::improvement, kReported),
      field("compare_improvement", &S::compare_improvement, kReported),
      field("compare_loop_norm", &S::compare_loop_norm, kReported), field("complete", &S::complete, kReported),
      field("seconds", &S::seconds, kReported), field("threads", &S::threads, kReported));
};

// The point of `options`' box whose Q is `previous`'s design (its projection included), for a warm
// start at another rho: the gains rescaled to the other box (poles kept). Same parameterization.
std::vector<double> warm_start_for(const QDesignSummary& previous, const QDesignOptions& options);

// `model` gives J and the sizes, `scenario` the robot, estimate and task (its payload is replaced).
// Throws std::invalid_argument for invalid options or payloads the scenario does not allow.
QDesignSummary design_q(const DualYoulaModel& model, const RobotScenario& scenario, const QDesignOptions& options);

// A Pareto sweep: one design per loop norm rho, each rho after a smaller one warm-started from the
// design before it (so the training objective never gets worse as the set grows).
struct QDesignSweepOptions {
  QDesignOptions design;  // every design's options; rho is set per design, warm_start to the last design when rho grows
  std::vector<double> rho;  // at least one; each must be valid in `design`
  // Serialized: the rho's index, then design_q's progress.
  std::function<void(std::size_t rho_index, int evaluations, int budget, double best)> progress;
  // As QDesignOptions' on_evaluation and replay, per rho index (replay may hold fewer rho than given).
  std::function<void(std::size_t rho_index, int evaluation, const RecordedEvaluation& recorded)> on_evaluation;
  const std::vector<std::vector<RecordedEvaluation>>* replay = nullptr;

  bool IsValid(std::string* error) const;
};

struct QDesignSweepSummary {
  std::vector<QDesignSummary> designs;  // in rho order; ends at the one a cancel interrupted
  // The certified design with the lowest training objective (the held-out cases stay out of every
  // choice); empty when none is certified.
  std::optional<std::size_t> chosen;
  bool complete = true;  // false when cancelled
};

// Throws std::invalid_argument for invalid options, as design_q does.
QDesignSweepSummary design_q_sweep(const DualYoulaModel& model, const RobotScenario& scenario,
                                   const QDesignSweepOptions& options);

}  // namespace dyra
