#include "dyra/montecarlo.hpp"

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
  if (threads < 0) return fail(fmt::format("threads: expected >= 0, got {}", threads));
  if (range_end < range_begin || (range_end > 0 && range_end > sample_count()))
    return fail(fmt::format("range: expected 0 <= begin <= end <= {} samples, got [{}, {})", sample_count(),
                            range_begin, range_end));
  if (keep_best < 1 || keep_best > 1000) return fail(fmt::format("keep_best: expected 1..1000, got {}", keep_best));
  return hinf.IsValid(error);
}

SampleWorkspace::SampleWorkspace(const DualYoulaModel& model, const HinfOptions& options)
    : dual_youla(model),
      hinf(options),
      delta(model.uncertainty().rows(), model.uncertainty().cols()),
      loop_eigen(model.loop_states()),
      poles(model.states()),
      factor_response(model.plant().states(), model.inputs()),
      resolvent(model.loop_states(), model.loop_states()),
      rhs(model.loop_states(), model.inputs()),
      response(model.outputs(), model.inputs()),
      resolvent_lu(model.loop_states()),
      gram_solver(model.inputs()),
      factor_matrix(model.plant().states(), model.plant().states()),
      factor_rhs(model.plant().states(), model.inputs()),
      factor_lu(model.plant().states()) {
  EigenvalueSolver factor(model.plant().states());
  if (!factor.compute(model.factor_dynamics())) throw std::runtime_error("eigenvalues of A_G did not converge");
  poles.tail(model.plant().states()) = factor.eigenvalues();
  solution.resize(model.loop_states(), model.inputs());
  rhs_real.resize(model.loop_states(), model.inputs());
  rhs_imag.resize(model.loop_states(), model.inputs());
  solution_real.resize(model.loop_states(), model.inputs());
  solution_imag.resize(model.loop_states(), model.inputs());
  response_real.resize(model.outputs(), model.inputs());
  response_imag.resize(model.outputs(), model.inputs());
  factor_real.resize(model.plant().states(), model.inputs());
  factor_imag.resize(model.plant().states(), model.inputs());
}

SampleEvaluation check_sample(const DualYoulaModel& model, ConstMatrixRef delta, SampleWorkspace& ws) {
  SampleEvaluation result;
  result.hinf.options = ws.hinf.options();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (delta.isZero(0.0)) {
    // S(0) = 0 identically: the nominal loop has no uncertainty to pass on.
    result.stable = true;
    result.settled = true;
    result.hinf.status = HinfStatus::kStable;
    result.hinf.value = 0.0;
    result.hinf.peak_frequency = 0.0;
    return result;
  }
  result.assembly = assemble_loop_block(model, delta, ws.dual_youla);
  if (result.assembly != AssemblyStatus::kOk) {
    result.settled = true;
    result.hinf.status = HinfStatus::kUnstable;
    result.hinf.value = kInf;
    return result;
  }
  const Matrix& loop = ws.dual_youla.loop_block;
  const double abscissa = loop.allFinite() && ws.loop_eigen.compute(loop)
                              ? ws.loop_eigen.eigenvalues().real().maxCoeff()
                              : std::numeric_limits<double>::quiet_NaN();
  result.hinf.spectral_abscissa = abscissa;
  if (std::isnan(abscissa)) {
    // A_bar overflowed or its eigenvalues did not converge: stability is undecided. Not stable (the
    // safe side for gamma_hat), but reported as a failure, not as a proof of instability.
    result.settled = true;
    result.hinf.status = HinfStatus::kFailed;
    result.hinf.value = std::numeric_limits<double>::quiet_NaN();
    return result;
  }
  const double margin = ws.hinf.options().stability_margin * loop.norm();
  if (!(abscissa < -margin)) {
    result.settled = true;
    result.hinf.status = std::abs(abscissa) < margin ? HinfStatus::kMarginal : HinfStatus::kUnstable;
    result.hinf.value = kInf;
    return result;
  }
  ws.poles.head(model.loop_states()) = ws.loop_eigen.eigenvalues();
  assemble_system(model, ws.dual_youla);
  result.stable = true;
  return result;
}

SampleEvaluation evaluate_sample(const DualYoulaModel& model, ConstMatrixRef delta, SampleWorkspace& ws) {
  SampleEvaluation result = check_sample(model, delta, ws);
  if (result.settled) return result;
  result.hinf = ws.hinf.norm_of_stable(ws.dual_youla.system, ws.poles);
  return result;
}

double dual_youla_gain(const DualYoulaModel& model, double omega, SampleWorkspace& ws) {
  const Index nl = model.loop_states(), nx = model.plant().states();
  const StateSpace& s = ws.dual_youla.system;
  if (omega != ws.factor_frequency) {
    // (jw I - A_G)^-1 B13 is fixed for a given w; it changes only when the running peak moves.
    ws.factor_matrix.real() = -model.factor_dynamics();
    ws.factor_matrix.imag().setZero();
    ws.factor_matrix.imag().diagonal().setConstant(omega);
    ws.factor_lu.compute(ws.factor_matrix);
    ws.factor_rhs.real() = model.plant().B13;
    ws.factor_rhs.imag().setZero();
    ws.factor_response.noalias() = ws.factor_lu.solve(ws.factor_rhs);
    ws.factor_real = ws.factor_response.real();
    ws.factor_imag = ws.factor_response.imag();
    ws.factor_frequency = omega;
  }
  // Real and imaginary parts separately: every product below is real x real, with no temporaries.
  ws.resolvent.real() = -ws.dual_youla.loop_block;
  ws.resolvent.imag().setZero();
  ws.resolvent.imag().diagonal().setConstant(omega);
  ws.rhs_real = s.B.topRows(nl);
  ws.rhs_real.noalias() += s.A.topRightCorner(nl, nx) * ws.factor_real;
  ws.rhs_imag.noalias() = s.A.topRightCorner(nl, nx) * ws.factor_imag;
  ws.rhs.real() = ws.rhs_real;
  ws.rhs.imag() = ws.rhs_imag;
  ws.resolvent_lu.compute(ws.resolvent);
  ws.solution.noalias() = ws.resolvent_lu.solve(ws.rhs);
  ws.solution_real = ws.solution.real();
  ws.solution_imag = ws.solution.imag();
  ws.response_real = s.D;
  ws.response_real.noalias() += s.C.leftCols(nl) * ws.solution_real;
  ws.response_real.noalias() += s.C.rightCols(nx) * ws.factor_real;
  ws.response_imag.noalias() = s.C.leftCols(nl) * ws.solution_imag;
  ws.response_imag.noalias() += s.C.rightCols(nx) * ws.factor_imag;
  ws.response.real() = ws.response_real;
  ws.response.imag() = ws.response_imag;
  return max_singular_value(ws.response, ws.gram, ws.gram_solver);
}

namespace {
constexpr std::uint64_t kNoIndex = std::numeric_limits<std::uint64_t>::max();

struct Accumulator {
  explicit Accumulator(std::size_t keep = 1) : norms(keep), abscissae(keep) {}
  RankedList norms, abscissae;
  std::uint64_t first_unstable = kNoIndex;
  std::uint64_t unstable = 0, ill_posed = 0, failed = 0, marginal = 0, checked = 0;
  std::uint64_t norms_computed = 0, certified = 0, peak_records = 0;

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
    peak_records += o.peak_records;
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
  RankedList top;          // guarded by mutex
  double frequency = 0.0;  // the largest norm's peak frequency; guarded by mutex

  void offer(std::uint64_t index, double value, double omega) {
    if (!(value > gamma.load(std::memory_order_relaxed)) || !std::isfinite(omega)) return;
    std::lock_guard<std::mutex> lock(mutex);
    top.add({index, value, omega});
    frequency = top.front().frequency;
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
  double known_gamma = -1.0;     // the shared maximum this worker last read
  double known_frequency = 0.0;  // and its peak frequency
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
      if (gamma != worker.known_gamma) {
        std::lock_guard<std::mutex> lock(shared.mutex);
        worker.known_gamma = shared.gamma.load(std::memory_order_relaxed);
        worker.known_frequency = shared.frequency;
      }
      if (dual_youla_gain(model, worker.known_frequency, ws) > worker.known_gamma) {
        ++acc.peak_records;
      } else if (ws.hinf.certify_below(ws.dual_youla.system, worker.known_gamma * (1.0 - options.certificate_margin))) {
        ++acc.certified;
        return;
      }
    }
  }
  e.hinf = ws.hinf.norm_of_stable(ws.dual_youla.system, ws.poles);
  ++acc.norms_computed;
  if (e.hinf.status == HinfStatus::kFailed) ++acc.failed;
  acc.add_norm(i, e.hinf.value, e.hinf.peak_frequency);
  if (options.method == MonteCarloMethod::kCertified) shared.offer(i, e.hinf.value, e.hinf.peak_frequency);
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
  summary.peak_records = total.peak_records;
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
