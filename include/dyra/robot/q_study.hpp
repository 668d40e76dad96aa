#pragma once
// The paper's Figure 9 study: closed-loop simulations of K(Q) with random stable Youla parameters Q
// whose loop norm ||Q||_inf gamma spreads over increasing thresholds, each run with a random payload.
// It shows in the nonlinear loop what Theorem 3 promises (every K(Q) with ||Q||_inf gamma < 1
// stabilizes) and what lies beyond it.
//
// Run i (group g = i / runs_per_threshold) draws, from counter-based streams of (seed, i) only:
// the order uniform in [order_min, order_max], Q = random_stable_system on the feedback part r_fb
// (Q_ff = 0), the loop norm log-uniform in (T_{g-1}, T_g] (T_{-1} = T_0 / 2), Q scaled to
// ||Q||_inf = loop_norm / gamma, and the payload uniform in [payload_min, payload_max]. It simulates
// K(Q) and, at the same payload, K0 (Q = 0), so each run carries its own reference error. The
// results do not depend on the thread count.

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "dyra/core/dual_youla.hpp"
#include "dyra/core/fields.hpp"
#include "dyra/core/youla_controller.hpp"
#include "dyra/robot/robot_simulation.hpp"

namespace dyra {

struct QStudyRun;

struct QStudyOptions {
  std::vector<double> thresholds;  // increasing loop-norm thresholds ||Q||_inf gamma
  int runs_per_threshold = 50;
  int order_min = 1, order_max = 10;
  double payload_min = 0.5, payload_max = 1.5;  // kg
  double gamma = 0.0;                           // the gamma of the loop norm (> 0)
  double v_max = 10.0;                          // the bounds' speed limit: runs whose ||q'|| exceeds it are flagged
  std::uint64_t seed = 1;
  int threads = 0;  // 0: every hardware thread
  SimulationOptions simulation;
  const std::atomic<bool>* cancel = nullptr;
  std::function<void(std::size_t done, std::size_t total)> progress;  // serialized; from worker threads
  std::function<void(const QStudyRun& run)> on_run;                   // each new run as it finishes (serialized)

  bool IsValid(std::string* error) const;
  std::size_t runs() const { return thresholds.size() * static_cast<std::size_t>(runs_per_threshold); }
};

struct QStudyRun {
  std::size_t run = 0;
  int group = 0;
  double threshold = 0.0;
  int order = 0;
  double payload = 0.0;
  double q_norm = 0.0, loop_norm = 0.0;
  SimulationVerdict verdict = SimulationVerdict::kStable;
  double error_l2 = 0.0, error_peak = 0.0, end_time = 0.0, max_speed = 0.0;
  SimulationVerdict verdict_q0 = SimulationVerdict::kStable;
  double error_l2_q0 = 0.0;  // K0 at the same payload

  bool inside() const { return loop_norm < 1.0; }  // K(Q) in K_R
  bool stable() const { return verdict == SimulationVerdict::kStable; }
  double improvement() const { return 1.0 - error_l2 / error_l2_q0; }  // > 0: better than Q = 0
};

// The paper's facts, counted.
struct QStudyFacts {
  std::size_t inside = 0, inside_unstable = 0, inside_worse = 0;
  double inside_worst_increase = 0.0;  // max relative error increase over Q = 0 inside K_R
  double inside_best_improvement = 0.0;
  std::size_t best_inside_run = 0;
  std::size_t outside = 0, outside_unstable = 0, outside_better = 0;
  double first_unstable_loop_norm = 0.0;  // the smallest loop norm of an unstable run (inf: none)
  std::size_t inside_above_v_max = 0;     // stable inside runs whose ||q'|| exceeded v_max
};

template <>
struct FieldTable<QStudyFacts> {
  using S = QStudyFacts;
  static constexpr auto fields = std::make_tuple(
      field("inside", &S::inside, kReported), field("inside_unstable", &S::inside_unstable, kReported),
      field("inside_worse", &S::inside_worse, kReported),
      field("inside_worst_increase", &S::inside_worst_increase, kReported),
      field("inside_best_improvement", &S::inside_best_improvement, kReported),
      field("best_inside_run", &S::best_inside_run, kReported),
      field("inside_above_v_max", &S::inside_above_v_max, kReported), field("outside", &S::outside, kReported),
      field("outside_unstable", &S::outside_unstable, kReported),
      field("outside_better", &S::outside_better, kReported),
      field("first_unstable_loop_norm", &S::first_unstable_loop_norm, kReported));
};

struct QStudySummary {
  std::vector<QStudyRun> runs;
  QStudyFacts facts;
  double nominal_error_l2 = 0.0;  // K0 at the nominal payload (the estimate's, or the range's middle)
  double nominal_payload = 0.0;
  bool complete = true;  // false when cancelled
  double seconds = 0.0;
  int threads = 0;
};

// The Q of run `run` (for writing a run's parameter as a file).
YoulaParameter study_parameter(const DualYoulaModel& model, const QStudyOptions& options, std::size_t run,
                               double* loop_norm = nullptr);

// What run `run` draws before it simulates: run, group, threshold, Q's order, q_norm, loop_norm and
// the payload (the rest of the run left at its defaults); its Q into `q` when given.
QStudyRun study_draw(const DualYoulaModel& model, const QStudyOptions& options, std::size_t run,
                     YoulaParameter* q = nullptr);

// Which drawn field of `completed` differs from what this study draws for its run ("order 3, where
// the study draws 4"); empty when none does, or the run is out of range.
std::string completed_run_mismatch(const DualYoulaModel& model, const QStudyOptions& options,
                                   const QStudyRun& completed);

// `model` gives K0 and the sizes; `scenario` the robot, the estimate and the task (its payload is
// replaced per run). `completed` are runs of an interrupted study with the same inputs: they are kept
// as they are and not simulated again (a resumed study equals an uninterrupted one). A completed run
// out of range, repeated, or whose drawn fields are not this study's (completed_run_mismatch) is a
// std::invalid_argument.
QStudySummary run_q_study(const DualYoulaModel& model, const RobotScenario& scenario, const QStudyOptions& options,
                          const std::vector<QStudyRun>& completed = {});

QStudyFacts count_facts(const std::vector<QStudyRun>& runs, double v_max);

}  // namespace dyra
