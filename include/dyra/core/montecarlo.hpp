#pragma once
// Algorithm 1: gamma_hat = max over n_S uniform samples Delta of ||S(Delta)||_inf.

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "dyra/core/dual_youla.hpp"
#include "dyra/core/fields.hpp"
#include "dyra/core/hinf.hpp"
#include "dyra/core/sample.hpp"
#include "dyra/core/sampling.hpp"

namespace dyra {

// n_S = ceil(ln(1/delta) / ln(1/p)) of Proposition 5, with ln(1/p) = -log1p(-(1 - p)).
// Throws std::invalid_argument unless 0 < p < 1 and 0 < delta < 1.
std::uint64_t required_samples(double p, double delta);

enum class MonteCarloMethod {
  kCertified,  // running maximum; a full norm only for samples a certificate cannot place below it
  kReference,  // a full norm for every sample (the exactness reference)
};
const char* to_string(MonteCarloMethod method);
bool from_string(std::string_view text, MonteCarloMethod* method);  // false for an unknown name
std::string name_list(MonteCarloMethod);                            // the names, for messages

// The largest explicit sample count (2^40; the CLI's --samples and Python's samples= alike).
inline constexpr std::uint64_t kMaxSamples = std::uint64_t{1} << 40;

struct MonteCarloOptions {
  double p = 0.9999;          // probability level
  double delta = 1e-4;        // confidence 1 - delta
  std::uint64_t samples = 0;  // explicit sample count; 0 means n_S from (p, delta)
  std::uint64_t seed = 1;
  int threads = 0;  // 0 means every hardware thread
  MonteCarloMethod method = MonteCarloMethod::kCertified;
  // Off by default: every sample's stability is checked so the unstable fraction is reported.
  // On: stop at the first unstable sample in index order (gamma_hat = inf is then final).
  bool stop_at_first_unstable = false;
  // Certificates are issued at (1 - certificate_margin) times the running maximum, so a sample
  // whose norm could reach the maximum is never certified through rounding.
  double certificate_margin = 1e-6;
  // Samples evaluated first, serially, to seed the running maximum (a sweep passes its neighbour's
  // worst index). They are ordinary samples of this run, so no result depends on them.
  std::vector<std::uint64_t> warm_start_indices;
  // How many of the largest norms and of the largest spectral abscissae of A_bar to report (the
  // starts of worst-case refinement). Certificates are issued against the keep_best-th largest norm,
  // so both lists are exact; 1 is plain Algorithm 1.
  int keep_best = 1;
  // Evaluate only the samples [range_begin, range_end) of the run (both 0: all of them), for one run
  // split across processes; merge_monte_carlo combines the parts into the whole run's summary.
  std::uint64_t range_begin = 0, range_end = 0;
  // Checked between samples; when it becomes true the run stops and reports cancelled.
  const std::atomic<bool>* cancel = nullptr;
  HinfOptions hinf;

  bool IsValid(std::string* error) const;
  std::uint64_t sample_count() const { return samples > 0 ? samples : required_samples(p, delta); }
};

// A sample and its value (a norm, or a spectral abscissa), for ranked lists.
struct RankedSample {
  std::uint64_t index = 0;
  double value = 0.0;
  double frequency = 0.0;  // the norm's peak frequency; unused for abscissae
  friend bool operator==(const RankedSample&, const RankedSample&) = default;
};

template <>
struct FieldTable<RankedSample> {
  using S = RankedSample;
  static constexpr auto fields = std::make_tuple(field("index", &S::index, kCompared | kPacked | kReported),
                                                 field("value", &S::value, kCompared | kPacked | kReported),
                                                 field("frequency", &S::frequency, kCompared | kPacked | kReported));
};

// The `capacity` largest values seen, largest first; ties go to the lower index, so the list does
// not depend on the order samples arrive in. Never allocates after construction.
class RankedList {
 public:
  explicit RankedList(std::size_t capacity = 1) : capacity_(capacity) { items_.reserve(capacity + 1); }

  static bool before(const RankedSample& a, const RankedSample& b) {
    return a.value > b.value || (a.value == b.value && a.index < b.index);
  }
  // Whether `value` could enter the list (a cheap pre-test).
  bool admits(double value) const { return items_.size() < capacity_ || !(value < items_.back().value); }
  void add(const RankedSample& sample) {
    if (items_.size() == capacity_ && !before(sample, items_.back())) return;
    items_.insert(std::upper_bound(items_.begin(), items_.end(), sample, before), sample);
    if (items_.size() > capacity_) items_.pop_back();
  }
  bool full() const { return items_.size() == capacity_; }
  bool empty() const { return items_.empty(); }
  const RankedSample& front() const { return items_.front(); }
  const RankedSample& back() const { return items_.back(); }
  const std::vector<RankedSample>& items() const { return items_; }

 private:
  std::size_t capacity_;
  std::vector<RankedSample> items_;
};

enum class MonteCarloStatus {
  kNotRun,
  kFinite,    // every sample stable: gamma_hat is finite
  kUnstable,  // at least one sample destabilizes (or is ill posed): gamma_hat = inf
};
const char* to_string(MonteCarloStatus status);

struct MonteCarloSummary {
  MonteCarloStatus status = MonteCarloStatus::kNotRun;
  double gamma_hat = std::numeric_limits<double>::quiet_NaN();
  double q_bound = std::numeric_limits<double>::quiet_NaN();  // 1/gamma_hat (Theorem 3), 0 if inf
  double peak_frequency = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t samples = 0;
  std::uint64_t unstable = 0;         // samples with unstable S(Delta), ill-posed ones included
  std::uint64_t ill_posed = 0;        // samples where I - Delta M is singular
  std::uint64_t marginal = 0;         // unstable ones with a pole within the stability margin of the axis
  std::uint64_t failed = 0;           // norms that did not converge (their lower bound is used), and samples
                                      // whose stability is undecided (A_bar not finite; counted unstable)
  std::uint64_t worst_index = 0;      // the largest norm's sample, or the first unstable one
  std::uint64_t samples_checked = 0;  // < samples only when stop_at_first_unstable stopped early
  bool stopped_early = false;
  bool cancelled = false;  // options.cancel fired: the other fields are incomplete
  // Engine statistics (certified method): full norms computed, and samples settled by the Hamiltonian
  // certificate. They depend on thread timing; the results above do not.
  std::uint64_t norms_computed = 0;
  std::uint64_t certified = 0;
  Matrix worst_delta;
  // The options.keep_best largest values, largest first, ties to the lower index. Norms cover the
  // stable samples (empty once a sample destabilizes, in the certified method); abscissae cover
  // every sample (empty when stop_at_first_unstable stopped the run). Like the results above, they do not depend on the
  // thread count.
  std::vector<RankedSample> best_norms, best_abscissae;
  double seconds = 0.0;
  int threads = 0;
  UncertaintyBounds bounds;
  MonteCarloOptions options;  // the options actually used
};

// MonteCarloSummary's fields, once: JSON report, MPI packing, merging and result equality.
// worst_delta is rebuilt from worst_index after a merge, bounds and options come from the caller.
template <>
struct FieldTable<MonteCarloSummary> {
  using S = MonteCarloSummary;
  static constexpr unsigned kResult = kCompared | kPacked | kReported;
  static constexpr unsigned kCounter = kCompared | kSummed | kPacked | kReported;
  static constexpr unsigned kWork = kSummed | kPacked | kReported;  // depends on thread timing
  static constexpr auto fields = std::make_tuple(
      field("status", &S::status, kResult), field("gamma_hat", &S::gamma_hat, kResult),
      field("q_bound", &S::q_bound, kResult), field("peak_frequency", &S::peak_frequency, kResult),
      field("samples", &S::samples, kResult), field("unstable", &S::unstable, kCounter),
      field("ill_posed", &S::ill_posed, kCounter), field("marginal", &S::marginal, kCounter),
      field("failed", &S::failed, kCounter), field("worst_index", &S::worst_index, kResult),
      field("samples_checked", &S::samples_checked, kCounter), field("stopped_early", &S::stopped_early, kResult),
      field("cancelled", &S::cancelled, kPacked), field("norms_computed", &S::norms_computed, kWork),
      field("certified", &S::certified, kWork), field("worst_delta", &S::worst_delta, kCompared),
      field("best_norms", &S::best_norms, kCompared | kPacked),
      field("best_abscissae", &S::best_abscissae, kCompared | kPacked),
      field("seconds", &S::seconds, kPacked | kReported), field("threads", &S::threads, kPacked | kReported));
};

// A model and its bounds: what Algorithm 1, refinement and certification run on.
struct AnalysisPoint {
  DualYoulaModel model;
  UncertaintyBounds bounds;
};

MonteCarloSummary run_monte_carlo(const DualYoulaModel& model, const UncertaintyBounds& bounds,
                                  const MonteCarloOptions& options);

// The summary of the whole run from the summaries of disjoint sample ranges that cover it (in any
// order): every result equals the single run's, exactly; seconds is the slowest part's, and the
// engine counters are sums.
MonteCarloSummary merge_monte_carlo(const DualYoulaModel& model, const std::vector<MonteCarloSummary>& parts);

}  // namespace dyra
