#include "dyra/core/montecarlo.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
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
  if (threads < 0 || threads > kMaxThreads)
    return fail(fmt::format("threads: expected 0 (every hardware thread) to {}, got {}", kMaxThreads, threads));
  if (samples > kMaxSamples)
    return fail(fmt::format("samples: expected at most 2^40 = {}, got {}", kMaxSamples, samples));
  if (range_end < range_begin || (range_end > 0 && range_end > sample_count()))
    return fail(fmt::format("range: expected 0 <= begin <= end <= {} samples, got [{}, {})", sample_count(),
                            range_begin, range_end));
  if (keep_best < 1 || keep_best > 1000) return fail(fmt::format("keep_best: expected 1..1000, got {}", keep_best));
  return hinf.IsValid(error);
}

namespace {
constexpr std::uint64_t kNoIndex = std::numeric_limits<std::uint64_t>::max();

struct Accumulator {
  explicit Accumulator(std::size_t keep = 1) : norms(keep), abscissae(keep) {}
  RankedList norms, abscissae;
  std::uint64_t first_unstable = kNoIndex;
  std::uint64_t unstable = 0, ill_posed = 0, failed = 0, marginal = 0, checked = 0;
  std::uint64_t norms_computed = 0, certified = 0;

  void add_norm(std::uint64_t index, double value, double frequency) {
    if (norms.admits(value)) norms.add({index, value, frequency});
  }
  void add_abscissa(std::uint64_t index, double value) {
    if (!std::isnan(value) && abscissae.admits(value)) abscissae.add({index, value, 0.0});
  }
  void merge(const Accumulator& o) {
    for (const RankedSample& r : o.norms.items()) norms.add(r);
    for (const RankedSample& r : o.abscissae.items()) abscissae.add(r);
    first_unstable = std::min(first_unstable, o.first_unstable);
    unstable += o.unstable;
    ill_posed += o.ill_posed;
    failed += o.failed;
    marginal += o.marginal;
    checked += o.checked;
    norms_computed += o.norms_computed;
    certified += o.certified;
  }
};

// The threshold every thread certifies against: the keep_best-th largest norm computed so far (the
// running maximum for keep_best = 1). Any value below the final one is a valid threshold, so its
// timing never changes a result.
struct SharedState {
  explicit SharedState(std::size_t keep) : top(keep) {}
  std::atomic<double> gamma{-1.0};
  std::atomic<bool> any_unstable{false};
  std::atomic<std::uint64_t> first_unstable{kNoIndex};
  std::mutex mutex;
  RankedList top;  // guarded by mutex

  void offer(std::uint64_t index, double value) {
    if (!(value > gamma.load(std::memory_order_relaxed)) || !std::isfinite(value)) return;
    std::lock_guard<std::mutex> lock(mutex);
    top.add({index, value, 0.0});
    if (top.full()) gamma.store(top.back().value, std::memory_order_release);
  }
  void mark_unstable(std::uint64_t index) {
    any_unstable.store(true, std::memory_order_relaxed);
    std::uint64_t current = first_unstable.load(std::memory_order_relaxed);
    while (index < current && !first_unstable.compare_exchange_weak(current, index)) {
    }
  }
};

struct Worker {
  Worker(const DualYoulaModel& model, const HinfOptions& options, std::size_t keep)
      : workspace(model, options), accumulator(keep) {}
  SampleWorkspace workspace;
  Accumulator accumulator;
};

void process_sample(const DualYoulaModel& model, const DeltaSampler& sampler, const UncertaintyBounds& bounds,
                    const MonteCarloOptions& options, std::uint64_t i, SharedState& shared, Worker& worker) {
  SampleWorkspace& ws = worker.workspace;
  Accumulator& acc = worker.accumulator;
  if (options.stop_at_first_unstable && i > shared.first_unstable.load(std::memory_order_relaxed)) return;
  if (options.cancel && options.cancel->load(std::memory_order_relaxed)) return;
  sampler.sample(i, bounds, ws.sampler, ws.delta);
  SampleEvaluation e = check_sample(model, ws.delta, ws);
  ++acc.checked;
  acc.add_abscissa(i, e.hinf.spectral_abscissa);
  if (!e.stable) {
    if (e.hinf.status == HinfStatus::kFailed) ++acc.failed;
    if (e.hinf.status == HinfStatus::kMarginal) ++acc.marginal;
    ++acc.unstable;
    if (e.assembly == AssemblyStatus::kIllPosed) ++acc.ill_posed;
    acc.first_unstable = std::min(acc.first_unstable, i);
    shared.mark_unstable(i);
    return;
  }
  if (e.settled) {
    acc.add_norm(i, e.hinf.value, e.hinf.peak_frequency);
    return;
  }
  if (options.method == MonteCarloMethod::kCertified) {
    if (shared.any_unstable.load(std::memory_order_relaxed)) return;  // gamma_hat is inf already
    const double gamma = shared.gamma.load(std::memory_order_acquire);
    if (gamma > 0.0) {
      // The certificate alone decides (sigma_max(D) below the level and no crossing of it): a sample
      // above the maximum fails it and gets its norm.
      if (ws.hinf.certify_below(ws.dual_youla.system, gamma * (1.0 - options.certificate_margin))) {
        ++acc.certified;
        return;
      }
    }
  }
  e.hinf = ws.hinf.norm_of_stable(ws.dual_youla.system, ws.poles);
  ++acc.norms_computed;
  if (e.hinf.status == HinfStatus::kFailed) ++acc.failed;
  acc.add_norm(i, e.hinf.value, e.hinf.peak_frequency);
  if (options.method == MonteCarloMethod::kCertified) shared.offer(i, e.hinf.value);
}
}  // namespace

MonteCarloSummary run_monte_carlo(const DualYoulaModel& model, const UncertaintyBounds& bounds,
                                  const MonteCarloOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("MonteCarloOptions: " + error);
  check_bounds(model.uncertainty(), bounds);

  const auto start = std::chrono::steady_clock::now();
  MonteCarloSummary summary;
  summary.options = options;
  summary.bounds = bounds;
  summary.samples = options.sample_count();
  summary.threads = options.threads > 0 ? options.threads : tbb::info::default_concurrency();
  const DeltaSampler sampler(model.uncertainty(), options.seed);
  const std::size_t keep = static_cast<std::size_t>(options.keep_best);
  SharedState shared(keep);

  tbb::enumerable_thread_specific<Worker> workers([&] { return Worker(model, options.hinf, keep); });
  // Honour a thread count above the core count too (TBB caps workers at the cores otherwise).
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism,
                                  std::max<std::size_t>(summary.threads, tbb::info::default_concurrency()));
  // Warm start: these samples first, so the threads begin with a running maximum.
  const std::uint64_t begin = options.range_begin;
  const std::uint64_t end = options.range_end > 0 ? options.range_end : summary.samples;
  std::vector<std::uint64_t> warm;
  for (std::uint64_t i : options.warm_start_indices)
    if (i >= begin && i < end) warm.push_back(i);
  std::sort(warm.begin(), warm.end());
  warm.erase(std::unique(warm.begin(), warm.end()), warm.end());
  Accumulator warm_accumulator(keep);
  if (!warm.empty()) {
    Worker seed(model, options.hinf, keep);
    for (std::uint64_t i : warm) process_sample(model, sampler, bounds, options, i, shared, seed);
    warm_accumulator = seed.accumulator;
  }
  auto is_warm = [&](std::uint64_t i) { return !warm.empty() && std::binary_search(warm.begin(), warm.end(), i); };

  // Windows of samples in index order: a run that stops (the first unstable sample with
  // stop_at_first_unstable, or a cancel) ends after the window it is in instead of visiting every
  // remaining index. Within a window nothing changes, so the results are the same.
  constexpr std::uint64_t kWindow = 1 << 16;
  tbb::task_arena arena(summary.threads);
  for (std::uint64_t lo = begin; lo < end; lo += kWindow) {
    const std::uint64_t hi = std::min(end, lo + kWindow);
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<std::uint64_t>(lo, hi, 64),
                        [&](const tbb::blocked_range<std::uint64_t>& range) {
                          Worker& worker = workers.local();
                          for (std::uint64_t i = range.begin(); i != range.end(); ++i)
                            if (!is_warm(i)) process_sample(model, sampler, bounds, options, i, shared, worker);
                        });
    });
    if (options.stop_at_first_unstable && shared.first_unstable.load() < hi) break;
    if (options.cancel && options.cancel->load()) break;
  }
  Accumulator total = warm_accumulator;
  for (const Worker& w : workers) total.merge(w.accumulator);
  if (options.cancel && options.cancel->load()) summary.cancelled = true;

  summary.ill_posed = total.ill_posed;
  summary.failed = total.failed;
  summary.marginal = total.marginal;
  summary.norms_computed = total.norms_computed;
  summary.certified = total.certified;
  summary.samples_checked = end - begin;
  summary.unstable = total.unstable;
  summary.best_abscissae = total.abscissae.items();
  if (total.unstable == 0) summary.best_norms = total.norms.items();
  if (total.unstable > 0) {
    summary.status = MonteCarloStatus::kUnstable;
    summary.gamma_hat = std::numeric_limits<double>::infinity();
    summary.q_bound = 0.0;
    summary.worst_index = total.first_unstable;
    if (options.stop_at_first_unstable) {
      // Every sample before the first unstable one was checked; later ones may or may not have been.
      summary.samples_checked = total.first_unstable + 1 - begin;
      summary.stopped_early = summary.samples_checked < end - begin;
      summary.unstable = 1;
      summary.ill_posed = summary.marginal = 0;  // recounted below for the one sample
      summary.best_abscissae.clear();            // which samples were checked depends on timing
    }
  } else if (!total.norms.empty()) {
    summary.status = MonteCarloStatus::kFinite;
    const RankedSample& best = total.norms.front();
    summary.gamma_hat = best.value;
    summary.q_bound = 1.0 / best.value;
    summary.worst_index = best.index;
    summary.peak_frequency = best.frequency;
  }
  summary.worst_delta.resize(model.uncertainty().rows(), model.uncertainty().cols());
  SamplerWorkspace scratch;
  if (summary.status != MonteCarloStatus::kNotRun)
    sampler.sample(summary.worst_index, bounds, scratch, summary.worst_delta);
  if (options.stop_at_first_unstable && total.unstable > 0) {
    SampleWorkspace ws(model, options.hinf);
    const SampleEvaluation first = check_sample(model, summary.worst_delta, ws);
    summary.ill_posed = first.assembly == AssemblyStatus::kIllPosed;
    summary.marginal = first.hinf.status == HinfStatus::kMarginal;
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

MonteCarloSummary merge_monte_carlo(const DualYoulaModel& model, const std::vector<MonteCarloSummary>& parts) {
  if (parts.empty()) throw std::invalid_argument("merge_monte_carlo: no parts");
  MonteCarloSummary m = parts.front();
  m.options.range_begin = m.options.range_end = 0;
  const std::size_t keep = static_cast<std::size_t>(m.options.keep_best);
  RankedList norms(keep), abscissae(keep);
  std::uint64_t first_unstable = kNoIndex;
  bool any_unstable = false, have_best = false;
  RankedSample best;
  sum_counters(parts, m);
  m.seconds = 0.0;
  m.cancelled = false;
  for (const MonteCarloSummary& p : parts) {
    m.seconds = std::max(m.seconds, p.seconds);
    m.cancelled = m.cancelled || p.cancelled;
    for (const RankedSample& r : p.best_norms) norms.add(r);
    for (const RankedSample& r : p.best_abscissae) abscissae.add(r);
    if (p.status == MonteCarloStatus::kUnstable) {
      any_unstable = true;
      first_unstable = std::min(first_unstable, p.worst_index);
    } else if (p.status == MonteCarloStatus::kFinite) {
      const RankedSample candidate{p.worst_index, p.gamma_hat, p.peak_frequency};
      if (!have_best || RankedList::before(candidate, best)) best = candidate, have_best = true;
    }
  }
  m.best_abscissae = abscissae.items();
  m.best_norms.clear();
  m.stopped_early = false;
  const UncertaintyBounds bounds = m.bounds;
  const DeltaSampler sampler(model.uncertainty(), m.options.seed);
  SamplerWorkspace scratch;
  m.worst_delta.resize(model.uncertainty().rows(), model.uncertainty().cols());
  if (any_unstable) {
    m.status = MonteCarloStatus::kUnstable;
    m.gamma_hat = std::numeric_limits<double>::infinity();
    m.q_bound = 0.0;
    m.peak_frequency = std::numeric_limits<double>::quiet_NaN();
    m.worst_index = first_unstable;
    sampler.sample(m.worst_index, bounds, scratch, m.worst_delta);
    if (m.options.stop_at_first_unstable) {
      m.samples_checked = first_unstable + 1;
      m.stopped_early = m.samples_checked < m.samples;
      m.unstable = 1;
      m.best_abscissae.clear();
      SampleWorkspace ws(model, m.options.hinf);
      const SampleEvaluation first = check_sample(model, m.worst_delta, ws);
      m.ill_posed = first.assembly == AssemblyStatus::kIllPosed;
      m.marginal = first.hinf.status == HinfStatus::kMarginal;
    }
  } else if (have_best) {
    m.status = MonteCarloStatus::kFinite;
    m.best_norms = norms.items();
    m.gamma_hat = best.value;
    m.q_bound = 1.0 / best.value;
    m.worst_index = best.index;
    m.peak_frequency = best.frequency;
    sampler.sample(m.worst_index, bounds, scratch, m.worst_delta);
  } else {
    m.status = MonteCarloStatus::kNotRun;
  }
  return m;
}

}  // namespace dyra
