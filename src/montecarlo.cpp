#include "dyra/montecarlo.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace dyra {

std::uint64_t required_samples(double p, double delta) {
  if (!(p > 0.0 && p < 1.0)) throw std::invalid_argument(fmt::format("p: expected 0 < p < 1, got {}", p));
  if (!(delta > 0.0 && delta < 1.0))
    throw std::invalid_argument(fmt::format("delta: expected 0 < delta < 1, got {}", delta));
  const double ratio = -std::log(delta) / -std::log1p(-(1.0 - p));
  // Guard the ceiling against ratios that are integers up to rounding.
  const double rounded = std::round(ratio);
  if (std::abs(ratio - rounded) <= 1e-12 * rounded) return static_cast<std::uint64_t>(rounded);
  return static_cast<std::uint64_t>(std::ceil(ratio));
}

const char* to_string(MonteCarloStatus status) {
  switch (status) {
    case MonteCarloStatus::kNotRun:
      return "not_run";
    case MonteCarloStatus::kFinite:
      return "finite";
    case MonteCarloStatus::kUnstable:
      return "unstable";
  }
  return "unknown";
}

bool MonteCarloOptions::IsValid(std::string* error) const {
  auto fail = [&](std::string message) {
    if (error) *error = std::move(message);
    return false;
  };
  if (samples == 0) {
    if (!(p > 0.0 && p < 1.0)) return fail(fmt::format("sampling.p: expected 0 < p < 1, got {}", p));
    if (!(delta > 0.0 && delta < 1.0))
      return fail(fmt::format("sampling.delta: expected 0 < delta < 1, got {}", delta));
  }
  if (threads < 0) return fail(fmt::format("threads: expected >= 0, got {}", threads));
  return hinf.IsValid(error);
}

SampleWorkspace::SampleWorkspace(const DualYoulaModel& model, const HinfOptions& options)
    : dual_youla(model), hinf(options), delta(model.uncertainty().rows(), model.uncertainty().cols()) {}

SampleEvaluation evaluate_sample(const DualYoulaModel& model, ConstMatrixRef delta, SampleWorkspace& ws) {
  SampleEvaluation result;
  result.hinf.options = ws.hinf.options();
  if (delta.isZero(0.0)) {
    // S(0) = 0 identically: the nominal loop has no uncertainty to pass on.
    result.stable = true;
    result.hinf.status = HinfStatus::kStable;
    result.hinf.value = 0.0;
    result.hinf.peak_frequency = 0.0;
    return result;
  }
  result.assembly = assemble_loop_block(model, delta, ws.dual_youla);
  if (result.assembly != AssemblyStatus::kOk) {
    result.hinf.status = HinfStatus::kUnstable;
    result.hinf.value = std::numeric_limits<double>::infinity();
    return result;
  }
  double abscissa = 0.0;
  if (!is_hurwitz(ws.dual_youla.loop_block, ws.hinf.options().stability_margin, &abscissa)) {
    result.hinf.status = HinfStatus::kUnstable;
    result.hinf.value = std::numeric_limits<double>::infinity();
    result.hinf.spectral_abscissa = abscissa;
    return result;
  }
  assemble_dual_youla(model, delta, ws.dual_youla);
  result.hinf = ws.hinf.norm(ws.dual_youla.system);
  result.stable = result.hinf.status != HinfStatus::kUnstable;
  return result;
}

namespace {
struct Accumulator {
  double best = -1.0;
  double best_frequency = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t best_index = std::numeric_limits<std::uint64_t>::max();
  std::uint64_t first_unstable = std::numeric_limits<std::uint64_t>::max();
  std::uint64_t unstable = 0, ill_posed = 0, failed = 0;

  // Largest norm wins; ties go to the lower index, so the result is independent of the split.
  void add_norm(std::uint64_t index, double value, double frequency) {
    if (value > best || (value == best && index < best_index)) {
      best = value;
      best_index = index;
      best_frequency = frequency;
    }
  }
  void merge(const Accumulator& o) {
    if (o.best_index != std::numeric_limits<std::uint64_t>::max()) add_norm(o.best_index, o.best, o.best_frequency);
    first_unstable = std::min(first_unstable, o.first_unstable);
    unstable += o.unstable;
    ill_posed += o.ill_posed;
    failed += o.failed;
  }
};

struct Worker {
  Worker(const DualYoulaModel& model, const HinfOptions& options) : workspace(model, options) {}
  SampleWorkspace workspace;
  Accumulator accumulator;
};
}  // namespace

MonteCarloSummary run_monte_carlo(const DualYoulaModel& model, const UncertaintyBounds& bounds,
                                  const MonteCarloOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("MonteCarloOptions: " + error);
  if (!(bounds.alpha_M >= 0.0 && std::isfinite(bounds.alpha_M)))
    throw std::invalid_argument(fmt::format("alpha_M: expected a finite value >= 0, got {}", bounds.alpha_M));
  if (!(bounds.alpha_Psi >= 0.0 && std::isfinite(bounds.alpha_Psi)))
    throw std::invalid_argument(fmt::format("alpha_Psi: expected a finite value >= 0, got {}", bounds.alpha_Psi));

  const auto start = std::chrono::steady_clock::now();
  MonteCarloSummary summary;
  summary.options = options;
  summary.bounds = bounds;
  summary.samples = options.sample_count();
  summary.threads = options.threads > 0 ? options.threads : tbb::info::default_concurrency();
  const DeltaSampler sampler(model.uncertainty(), options.seed);

  tbb::enumerable_thread_specific<Worker> workers([&] { return Worker(model, options.hinf); });
  tbb::task_arena arena(summary.threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::uint64_t>(0, summary.samples, 256),
                      [&](const tbb::blocked_range<std::uint64_t>& range) {
                        Worker& worker = workers.local();
                        SampleWorkspace& ws = worker.workspace;
                        Accumulator& acc = worker.accumulator;
                        for (std::uint64_t i = range.begin(); i != range.end(); ++i) {
                          sampler.sample(i, bounds, ws.sampler, ws.delta);
                          const SampleEvaluation e = evaluate_sample(model, ws.delta, ws);
                          if (!e.stable) {
                            ++acc.unstable;
                            if (e.assembly == AssemblyStatus::kIllPosed) ++acc.ill_posed;
                            acc.first_unstable = std::min(acc.first_unstable, i);
                            continue;
                          }
                          if (e.hinf.status == HinfStatus::kFailed) ++acc.failed;
                          acc.add_norm(i, e.hinf.value, e.hinf.peak_frequency);
                        }
                      });
  });
  Accumulator total;
  for (const Worker& w : workers) total.merge(w.accumulator);

  summary.unstable = total.unstable;
  summary.ill_posed = total.ill_posed;
  summary.failed = total.failed;
  if (total.unstable > 0) {
    summary.status = MonteCarloStatus::kUnstable;
    summary.gamma_hat = std::numeric_limits<double>::infinity();
    summary.q_bound = 0.0;
    summary.worst_index = total.first_unstable;
  } else {
    summary.status = MonteCarloStatus::kFinite;
    summary.gamma_hat = total.best;
    summary.q_bound = 1.0 / total.best;
    summary.worst_index = total.best_index;
    summary.peak_frequency = total.best_frequency;
  }
  summary.worst_delta.resize(model.uncertainty().rows(), model.uncertainty().cols());
  SamplerWorkspace scratch;
  sampler.sample(summary.worst_index, bounds, scratch, summary.worst_delta);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace dyra
