// The Figure 9 study: the random parameters (stable, Q_ff = 0, the loop norm they claim), the same
// runs for any thread count, and the facts counted from the runs.

#include <gtest/gtest.h>

#include "dyra/io/robot_file.hpp"
#include "dyra/robot/q_study.hpp"
#include "elbow_fixture.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

using testing::elbow_model;
using testing::elbow_scenario;
using testing::source_file;

QStudyOptions small_options() {
  QStudyOptions o;
  o.thresholds = {0.5, 1.0, 10.0, 1000.0};
  o.runs_per_threshold = 3;
  o.payload_min = o.payload_max = 0.0;
  o.gamma = 0.0071657;
  o.simulation.duration = 1.0;
  return o;
}

TEST(QStudy, ParametersAreStableFeedbackOnlyAndHaveTheirLoopNorm) {
  const DualYoulaModel model = elbow_model();
  QStudyOptions o = small_options();
  o.runs_per_threshold = 25;
  std::string error;
  for (std::size_t i = 0; i < o.runs(); ++i) {
    double loop = 0.0;
    const YoulaParameter q = study_parameter(model, o, i, &loop);
    ASSERT_TRUE(q.IsValid(model, &error)) << error;
    EXPECT_GE(q.order(), o.order_min);
    EXPECT_LE(q.order(), o.order_max);
    EXPECT_EQ(q.system.B.rightCols(6).cwiseAbs().maxCoeff(), 0.0);  // Q_ff = 0
    EXPECT_EQ(q.system.D.rightCols(6).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_TRUE(testing::RelativeNear(parameter_norm(q) * o.gamma, loop, 1e-8)) << i;
    const std::size_t g = i / 25;
    const double hi = o.thresholds[g], lo = g > 0 ? o.thresholds[g - 1] : hi / 2;
    EXPECT_GT(loop, lo);
    EXPECT_LE(loop, hi);
  }
}

TEST(QStudy, RunsDoNotDependOnTheThreadCount) {
  const DualYoulaModel model = elbow_model();
  QStudyOptions o = small_options();
  o.threads = 1;
  const QStudySummary one = run_q_study(model, elbow_scenario(), o);
  o.threads = 2;
  const QStudySummary two = run_q_study(model, elbow_scenario(), o);
  ASSERT_EQ(one.runs.size(), o.runs());
  ASSERT_EQ(two.runs.size(), o.runs());
  for (std::size_t i = 0; i < o.runs(); ++i) {
    EXPECT_EQ(one.runs[i].error_l2, two.runs[i].error_l2) << i;
    EXPECT_EQ(one.runs[i].error_l2_q0, two.runs[i].error_l2_q0) << i;
    EXPECT_EQ(one.runs[i].verdict, two.runs[i].verdict) << i;
    EXPECT_EQ(one.runs[i].loop_norm, two.runs[i].loop_norm) << i;
  }
  // Runs inside K_R (loop norm < 1) are stable; the largest loop norms destabilize the elbow.
  for (const QStudyRun& r : one.runs)
    if (r.inside()) EXPECT_TRUE(r.stable()) << r.run;
  EXPECT_GT(one.facts.outside_unstable, 0u);
  EXPECT_EQ(one.facts.inside, 6u);
}

TEST(QStudy, FactsCountTheRuns) {
  std::vector<QStudyRun> runs(5);
  auto set = [&](std::size_t i, double loop, bool stable, double e, double e0, double speed) {
    runs[i].run = i;
    runs[i].loop_norm = loop;
    runs[i].verdict = stable ? SimulationVerdict::kStable : SimulationVerdict::kDiverged;
    runs[i].error_l2 = e;
    runs[i].error_l2_q0 = e0;
    runs[i].max_speed = speed;
  };
  set(0, 0.5, true, 0.9, 1.0, 5);   // inside, 10 % better
  set(1, 0.9, true, 1.2, 1.0, 12);  // inside, worse, above v_max
  set(2, 3.0, true, 0.5, 1.0, 5);   // outside, better
  set(3, 30.0, false, 9.0, 1.0, 5);
  set(4, 20.0, false, 9.0, 1.0, 5);
  const QStudyFacts f = count_facts(runs, 10.0);
  EXPECT_EQ(f.inside, 2u);
  EXPECT_EQ(f.inside_unstable, 0u);
  EXPECT_EQ(f.inside_worse, 1u);
  EXPECT_NEAR(f.inside_worst_increase, 0.2, 1e-12);
  EXPECT_NEAR(f.inside_best_improvement, 0.1, 1e-12);
  EXPECT_EQ(f.best_inside_run, 0u);
  EXPECT_EQ(f.inside_above_v_max, 1u);
  EXPECT_EQ(f.outside, 3u);
  EXPECT_EQ(f.outside_unstable, 2u);
  EXPECT_EQ(f.outside_better, 1u);
  EXPECT_EQ(f.first_unstable_loop_norm, 20.0);
}

TEST(QStudy, BadOptionsNameTheProblem) {
  QStudyOptions o = small_options();
  std::string error;
  o.thresholds = {1.0, 0.5};
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("increasing"), std::string::npos);
  o = small_options();
  o.gamma = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("gamma"), std::string::npos);
  o = small_options();
  o.order_min = 0;
  EXPECT_FALSE(o.IsValid(&error));
}

}  // namespace
}  // namespace dyra
