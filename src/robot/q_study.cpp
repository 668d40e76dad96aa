#include "dyra/robot/q_study.hpp"

#include <fmt/format.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "dyra/core/random_system.hpp"
#include "dyra/core/sampling.hpp"

namespace dyra {

namespace {
constexpr std::uint32_t kParameterStream = 0x51;  // Q of run i: order, loop norm, system
constexpr std::uint32_t kPayloadStream = 0x52;
}  // namespace

bool QStudyOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (threads < 0 || threads > kMaxThreads)
    return fail(fmt::format("threads: expected 0 (every hardware thread) to {}, got {}", kMaxThreads, threads));
  if (thresholds.empty()) return fail("thresholds: expected at least one loop-norm threshold");
  for (std::size_t i = 0; i < thresholds.size(); ++i) {
    if (!(std::isfinite(thresholds[i]) && thresholds[i] > 0.0))
      return fail(fmt::format("thresholds[{}] = {}: expected a number > 0", i + 1, thresholds[i]));
    if (i > 0 && !(thresholds[i] > thresholds[i - 1]))
      return fail(fmt::format("thresholds: {} after {}: expected increasing values", thresholds[i], thresholds[i - 1]));
  }
  if (runs_per_threshold < 1) return fail(fmt::format("runs_per_threshold = {}: expected >= 1", runs_per_threshold));
  if (order_min < 1 || order_max < order_min || order_max > 100)
    return fail(fmt::format("order [{}, {}]: expected 1 <= min <= max <= 100", order_min, order_max));
  if (!(std::isfinite(payload_min) && std::isfinite(payload_max) && payload_min >= 0.0 && payload_min <= payload_max))
    return fail(fmt::format("payload [{}, {}] kg: expected 0 <= min <= max", payload_min, payload_max));
  if (!(std::isfinite(gamma) && gamma > 0.0))
    return fail(fmt::format("gamma = {}: expected a finite number > 0 (a robustly stable K0)", gamma));
  if (!(v_max > 0.0)) return fail(fmt::format("v_max = {}: expected > 0", v_max));
  return simulation.IsValid(error);
}

YoulaParameter study_parameter(const DualYoulaModel& model, const QStudyOptions& options, std::size_t run,
                               double* loop_norm) {
  const Index n = model.inputs(), ny = model.outputs(), nfb = model.plant().states();
  const int group = static_cast<int>(run / static_cast<std::size_t>(options.runs_per_threshold));
  const double hi = options.thresholds.at(static_cast<std::size_t>(group));
  const double lo = group > 0 ? options.thresholds[static_cast<std::size_t>(group) - 1] : hi / 2;
  for (std::uint32_t attempt = 0;; ++attempt) {
    RandomStream stream(options.seed, run, kParameterStream + (attempt << 8));
    const int span = options.order_max - options.order_min + 1;
    const int order = options.order_min + std::min(span - 1, static_cast<int>(stream.uniform() * span));
    const double target = lo * std::pow(hi / lo, stream.uniform());
    const StateSpace fb = random_stable_system(stream, order, nfb, n);
    YoulaParameter q;
    q.system = StateSpace(fb.A, Matrix::Zero(order, ny), fb.C, Matrix::Zero(n, ny));
    q.system.B.leftCols(nfb) = fb.B;
    q.system.D.leftCols(nfb) = fb.D;
    const double norm = parameter_norm(q);
    if (!(norm > 0.0 && std::isfinite(norm))) continue;  // an all-zero draw: draw again
    const double scale = target / options.gamma / norm;
    q.system.C *= scale;
    q.system.D *= scale;
    if (loop_norm) *loop_norm = target;
    return q;
  }
}

QStudyRun study_draw(const DualYoulaModel& model, const QStudyOptions& options, std::size_t run, YoulaParameter* q) {
  QStudyRun r;
  r.run = run;
  r.group = static_cast<int>(run / static_cast<std::size_t>(options.runs_per_threshold));
  r.threshold = options.thresholds[static_cast<std::size_t>(r.group)];
  const YoulaParameter drawn = study_parameter(model, options, run, &r.loop_norm);
  r.order = static_cast<int>(drawn.order());
  r.q_norm = r.loop_norm / options.gamma;
  RandomStream payload_stream(options.seed, run, kPayloadStream);
  r.payload = options.payload_min + (options.payload_max - options.payload_min) * payload_stream.uniform();
  if (q) *q = drawn;
  return r;
}

std::string completed_run_mismatch(const DualYoulaModel& model, const QStudyOptions& options,
                                   const QStudyRun& completed) {
  if (completed.run >= options.runs()) return "";
  const QStudyRun d = study_draw(model, options, completed.run);
  auto differs = [](double a, double b) { return !(a == b) && !(std::isnan(a) && std::isnan(b)); };
  auto text = [](double v) { return fmt::format("{}", v); };
  if (completed.group != d.group)
    return fmt::format("group {}, where the study draws {}", completed.group + 1, d.group + 1);
  if (differs(completed.threshold, d.threshold))
    return fmt::format("threshold {}, where the study draws {}", text(completed.threshold), text(d.threshold));
  if (completed.order != d.order) return fmt::format("order {}, where the study draws {}", completed.order, d.order);
  if (differs(completed.payload, d.payload))
    return fmt::format("payload {}, where the study draws {}", text(completed.payload), text(d.payload));
  if (differs(completed.q_norm, d.q_norm))
    return fmt::format("q_norm {}, where the study draws {}", text(completed.q_norm), text(d.q_norm));
  if (differs(completed.loop_norm, d.loop_norm))
    return fmt::format("loop_norm {}, where the study draws {}", text(completed.loop_norm), text(d.loop_norm));
  return "";
}

QStudyFacts count_facts(const std::vector<QStudyRun>& runs, double v_max) {
  QStudyFacts f;
  f.first_unstable_loop_norm = std::numeric_limits<double>::infinity();
  f.inside_best_improvement = -std::numeric_limits<double>::infinity();
  for (const QStudyRun& r : runs) {
    if (!r.stable()) f.first_unstable_loop_norm = std::min(f.first_unstable_loop_norm, r.loop_norm);
    if (r.inside()) {
      ++f.inside;
      if (!r.stable()) {
        ++f.inside_unstable;
        continue;
      }
      if (r.error_l2 > r.error_l2_q0) ++f.inside_worse;
      f.inside_worst_increase = std::max(f.inside_worst_increase, r.error_l2 / r.error_l2_q0 - 1.0);
      if (r.improvement() > f.inside_best_improvement) {
        f.inside_best_improvement = r.improvement();
        f.best_inside_run = r.run;
      }
      if (r.max_speed > v_max) ++f.inside_above_v_max;
    } else {
      ++f.outside;
      if (!r.stable())
        ++f.outside_unstable;
      else if (r.error_l2 < r.error_l2_q0)
        ++f.outside_better;
    }
  }
  if (f.inside == f.inside_unstable) f.inside_best_improvement = std::numeric_limits<double>::quiet_NaN();
  return f;
}

QStudySummary run_q_study(const DualYoulaModel& model, const RobotScenario& scenario, const QStudyOptions& options,
                          const std::vector<QStudyRun>& completed) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("study: " + error);
  for (double p : {options.payload_min, options.payload_max}) {
    RobotScenario check = scenario;
    check.payload = p;
    if (!check.IsValid(&error)) throw std::invalid_argument("study: " + error);
  }
  const auto start = std::chrono::steady_clock::now();
  SimulationOptions sim = options.simulation;
  sim.record = false;
  const bool continuous = sim.continuous_controller;
  const StateSpace k0 = implemented_controller(model, zero_parameter(model), continuous, sim.ts);

  QStudySummary summary;
  summary.nominal_payload = scenario.estimate.payload ? scenario.estimate.payload->nominal
                                                      : 0.5 * (options.payload_min + options.payload_max);
  {
    RobotScenario nominal = scenario;
    nominal.payload = summary.nominal_payload;
    SimulationWorkspace ws;
    summary.nominal_error_l2 = simulate_robot(nominal, k0, sim, ws).error_l2;
  }

  const std::size_t total = options.runs();
  summary.runs.resize(total);
  std::vector<char> done(total, 0);
  for (const QStudyRun& r : completed) {
    if (r.run >= total || done[r.run])
      throw std::invalid_argument(fmt::format("study: completed run {} is out of range or repeated", r.run));
    if (const std::string why = completed_run_mismatch(model, options, r); !why.empty())
      throw std::invalid_argument(fmt::format("study: completed run {} has {}", r.run, why));
    summary.runs[r.run] = r;
    done[r.run] = 1;
  }
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < total; ++i)
    if (!done[i]) todo.push_back(i);
  std::atomic<std::size_t> finished{completed.size()};
  std::mutex progress_mutex;
  const int threads = options.threads > 0 ? options.threads : tbb::this_task_arena::max_concurrency();
  summary.threads = threads;
  tbb::task_arena arena(threads);
  tbb::enumerable_thread_specific<SimulationWorkspace> workspaces;
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, todo.size(), 1),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        for (std::size_t k = range.begin(); k != range.end(); ++k) {
                          const std::size_t i = todo[k];
                          if (options.cancel && options.cancel->load()) return;
                          QStudyRun& r = summary.runs[i];
                          YoulaParameter q;
                          r = study_draw(model, options, i, &q);
                          RobotScenario run = scenario;
                          run.payload = r.payload;
                          SimulationWorkspace& ws = workspaces.local();
                          const SimulationSummary with_q =
                              simulate_robot(run, implemented_controller(model, q, continuous, sim.ts), sim, ws);
                          r.verdict = with_q.verdict;
                          r.error_l2 = with_q.error_l2;
                          r.error_peak = with_q.error_peak;
                          r.end_time = with_q.end_time;
                          r.max_speed = with_q.max_speed;
                          const SimulationSummary without = simulate_robot(run, k0, sim, ws);
                          r.verdict_q0 = without.verdict;
                          r.error_l2_q0 = without.error_l2;
                          done[i] = 1;
                          const std::size_t count = ++finished;
                          std::lock_guard<std::mutex> lock(progress_mutex);
                          if (options.on_run) options.on_run(r);
                          if (options.progress) options.progress(count, total);
                        }
                      });
  });
  std::size_t kept = 0;
  for (std::size_t i = 0; i < total; ++i)
    if (done[i]) summary.runs[kept++] = summary.runs[i];
  summary.complete = kept == total;
  summary.runs.resize(kept);
  summary.facts = count_facts(summary.runs, options.v_max);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace dyra
