#include "dyra/search/margin.hpp"

#include <fmt/format.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "dyra/search/certify.hpp"
#include "search/worst_case_search.hpp"

namespace dyra {

using detail::best_result;
using detail::clip_to_bounds;
using detail::resolved_threads;
using detail::sample_delta;
using detail::search_all;

namespace {
constexpr double kInfinity = std::numeric_limits<double>::infinity();
}  // namespace

bool MarginOptions::IsValid(std::string* error) const {
  auto fail = [&](std::string message) {
    if (error) *error = std::move(message);
    return false;
  };
  if (!std::isfinite(from)) return fail(fmt::format("from: expected a finite number, got {}", from));
  if (to && !(*to > from && std::isfinite(*to)))
    return fail(fmt::format("to: expected a finite number > from = {}, got {}", from, *to));
  if (!(relative_tolerance > 0.0 && relative_tolerance < 1.0))
    return fail(fmt::format("relative_tolerance: expected in (0, 1), got {}", relative_tolerance));
  if (screening_samples < 0) return fail(fmt::format("screening_samples: expected >= 0, got {}", screening_samples));
  if (starts < 1) return fail(fmt::format("starts: expected >= 1, got {}", starts));
  if (max_doublings < 1) return fail(fmt::format("max_doublings: expected >= 1, got {}", max_doublings));
  if (threads < 0 || threads > kMaxThreads)
    return fail(fmt::format("threads: expected 0 (every hardware thread) to {}, got {}", kMaxThreads, threads));
  if (initial && !std::isfinite(*initial))
    return fail(fmt::format("initial: expected a finite number, got {}", *initial));
  return local.IsValid(error);
}

namespace {
struct DestabilizationSearch {
  bool destabilizing = false;
  double abscissa = -kInfinity;
  Matrix delta;
  std::uint64_t evaluations = 0;
};

// Rescales each block of a witness found at `from` bounds to `to` bounds (same relative place).
Matrix rescale(const UncertaintyStructure& s, Matrix delta, const UncertaintyBounds& from,
               const UncertaintyBounds& to) {
  auto scale = [](auto block, double a, double b) {
    if (block.size() > 0) block *= a > 0.0 ? b / a : 0.0;
  };
  for (std::size_t k = 0; k < s.size(); ++k)
    scale(delta.block(s.row_offset(k), s.col_offset(k), s.blocks[k].rows, s.blocks[k].cols), from.radius[k],
          to.radius[k]);
  clip_to_bounds(s, to, delta);
  return delta;
}

// Is there a destabilizing Delta in the balls? The warm witness first, then the screening samples,
// then local searches from the warm witness and the largest screened abscissae.
DestabilizationSearch search_destabilizing(const DualYoulaModel& model, const UncertaintyBounds& bounds,
                                           const std::vector<Matrix>& warm, const MarginOptions& options, int threads) {
  DestabilizationSearch out;
  const UncertaintyStructure& st = model.uncertainty();
  SampleWorkspace ws(model, {});
  std::vector<Matrix> starts;
  for (const Matrix& w : warm) {
    ++out.evaluations;
    const SampleEvaluation e = check_sample(model, w, ws);
    if (!e.stable) {
      out.destabilizing = true;
      out.abscissa = e.hinf.spectral_abscissa;
      out.delta = w;
      return out;
    }
    starts.push_back(w);
  }
  // Screening: the same unit samples at every parameter value (common random numbers).
  const DeltaSampler sampler(st, options.seed);
  const std::size_t n = static_cast<std::size_t>(options.screening_samples);
  std::vector<double> abscissae(n);
  tbb::enumerable_thread_specific<SampleWorkspace> workspaces([&] { return SampleWorkspace(model, {}); });
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
      SampleWorkspace& w = workspaces.local();
      sampler.sample(i, bounds, w.sampler, w.delta);
      const SampleEvaluation e = check_sample(model, w.delta, w);
      abscissae[i] = e.stable ? e.hinf.spectral_abscissa : kInfinity;
    });
  });
  out.evaluations += n;
  RankedList ranked(static_cast<std::size_t>(options.starts));
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isnan(abscissae[i])) ranked.add({i, abscissae[i], 0.0});
  if (!ranked.empty() && std::isinf(ranked.front().value)) {
    out.destabilizing = true;
    out.delta = sample_delta(sampler, ranked.front().index, bounds);
    out.abscissa = check_sample(model, out.delta, ws).hinf.spectral_abscissa;
    return out;
  }
  for (const RankedSample& r : ranked.items()) starts.push_back(sample_delta(sampler, r.index, bounds));
  if (starts.empty()) starts.push_back(Matrix::Zero(st.rows(), st.cols()));
  LocalSearchOptions local = options.local;
  local.stop_when_destabilized = true;
  const std::vector<LocalSearchResult> results =
      search_all(model, bounds, RefineObjective::kSpectralAbscissa, starts, {}, local, threads);
  for (const LocalSearchResult& r : results) out.evaluations += r.evaluations;
  const LocalSearchResult& best = results[best_result(results)];
  out.destabilizing = best.destabilizing;
  out.abscissa = best.value;
  out.delta = best.delta;
  return out;
}
}  // namespace

MarginSummary find_stability_margin(const MarginProblemBuilder& build, const MarginOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("MarginOptions: " + error);
  const auto start_time = std::chrono::steady_clock::now();
  MarginSummary summary;
  summary.options = options;
  const int threads = resolved_threads(options.threads);
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism,
                                  std::max<std::size_t>(threads, tbb::info::default_concurrency()));

  // Every destabilizing Delta found, with the bounds it was found at. Each later value tries them
  // all (rescaled) before searching, and starts its local searches from them.
  struct Witness {
    Matrix delta;
    UncertaintyBounds bounds;
    double abscissa;
  };
  std::vector<Witness> witnesses;
  const Witness* upper_witness = nullptr;
  constexpr std::size_t kWarmWitnesses = 8;
  auto rescaled = [&](const AnalysisPoint& point, std::size_t limit) {
    std::vector<Matrix> warm;
    for (std::size_t k = witnesses.size(); k-- > 0 && warm.size() < limit;)
      warm.push_back(rescale(point.model.uncertainty(), witnesses[k].delta, witnesses[k].bounds, point.bounds));
    return warm;
  };
  auto record = [&](const DestabilizationSearch& r, const AnalysisPoint& point) {
    witnesses.push_back({r.delta, point.bounds, r.abscissa});
    upper_witness = &witnesses.back();
  };
  auto examine = [&](double value) {
    const AnalysisPoint point = build(value);
    const DestabilizationSearch r =
        search_destabilizing(point.model, point.bounds, rescaled(point, kWarmWitnesses), options, threads);
    ++summary.searches;
    summary.evaluations += r.evaluations;
    if (r.destabilizing) record(r, point);
    return r.destabilizing;
  };
  // Whether any witness found so far, rescaled, destabilizes at `value` (no search).
  auto refuted_by_witnesses = [&](double value) {
    const AnalysisPoint point = build(value);
    SampleWorkspace ws(point.model, {});
    for (const Matrix& w : rescaled(point, witnesses.size())) {
      ++summary.evaluations;
      const SampleEvaluation e = check_sample(point.model, w, ws);
      if (!e.stable) {
        DestabilizationSearch r;
        r.delta = w;
        r.abscissa = e.hinf.spectral_abscissa;
        record(r, point);
        return true;
      }
    }
    return false;
  };

  std::vector<double> safe;  // values where no destabilizing Delta was found, ascending
  double lower = options.from;
  if (examine(lower)) {
    summary.status = MarginStatus::kUnstableAtFrom;
    summary.upper = lower;
  } else {
    safe.push_back(lower);
    double upper = std::numeric_limits<double>::quiet_NaN();
    if (options.to) {
      if (examine(*options.to)) {
        upper = *options.to;
      } else {
        lower = *options.to;
      }
    } else {
      double guess = options.initial && *options.initial > lower ? *options.initial : (lower > 0.0 ? 2.0 * lower : 1.0);
      for (int k = 0; k < options.max_doublings; ++k, guess *= 2.0) {
        if (examine(guess)) {
          upper = guess;
          break;
        }
        lower = guess;
        safe.push_back(lower);
      }
    }
    if (std::isnan(upper)) {
      summary.status = MarginStatus::kNotFound;  // `lower` is the largest value searched
    } else {
      summary.status = MarginStatus::kBracketed;
      for (;;) {
        while (upper - lower > options.relative_tolerance * std::abs(upper)) {
          const double middle = 0.5 * (lower + upper);
          if (examine(middle)) {
            upper = middle;
          } else {
            lower = middle;
            safe.push_back(lower);
          }
        }
        // A witness found late can refute an earlier "none found" (the searches are local): then
        // the bracket moves down to the largest value no witness refutes, and bisection resumes.
        if (!refuted_by_witnesses(lower)) break;
        upper = lower;
        while (!safe.empty() && safe.back() >= upper) safe.pop_back();
        while (!safe.empty() && refuted_by_witnesses(safe.back())) {
          upper = safe.back();
          safe.pop_back();
        }
        if (safe.empty()) {
          summary.status = MarginStatus::kUnstableAtFrom;
          break;
        }
        lower = safe.back();
      }
      summary.upper = upper;
    }
  }
  summary.lower = summary.status == MarginStatus::kUnstableAtFrom ? std::numeric_limits<double>::quiet_NaN() : lower;
  if (options.certify_lower && std::isfinite(summary.lower)) {
    const AnalysisPoint point = build(summary.lower);
    CertifyOptions certify;
    certify.robust_stability_only = true;
    const CertifySummary c = certify_upper_bound(point.model, point.bounds, certify);
    summary.lower_certificate_value = c.robust_stability_value;
    summary.lower_certified = c.robust_stability_value < 1.0 - certify.certificate_margin;
  }
  if (summary.status != MarginStatus::kNotFound && upper_witness) {
    summary.witness = upper_witness->delta;
    summary.witness_bounds = upper_witness->bounds;
    summary.witness_abscissa = upper_witness->abscissa;
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return summary;
}

}  // namespace dyra
