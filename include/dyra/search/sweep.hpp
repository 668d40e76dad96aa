#pragma once
// Grid sweeps of Algorithm 1 over (alpha_M, alpha_Psi, Kp, Kd): the grid, and the driver that runs
// its points in order with common random numbers and warm starts.

#include <atomic>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "dyra/core/dual_youla.hpp"
#include "dyra/core/montecarlo.hpp"
#include "dyra/search/certify.hpp"
#include "dyra/search/refine.hpp"

namespace dyra {

// A numeric parameter of an analysis: what a sweep axis or a margin runs along. kScale is not a
// config key: it multiplies both configured bounds (the margin MATLAB's robstab reports).
enum class ParameterKey { kAlphaM, kAlphaPsi, kKp, kKd, kKff, kTau, kScale };
const char* to_string(ParameterKey key);                     // the config key, e.g. "uncertainty.alpha_M"
const char* column_name(ParameterKey key);                   // the CSV column, e.g. "alpha_M"
bool from_string(std::string_view text, ParameterKey* key);  // false for an unknown name
std::string name_list(ParameterKey);                         // the names, for messages

bool is_gain(ParameterKey key);   // Kp, Kd, Kff, tau: the controller's (needs a PD controller)
bool is_bound(ParameterKey key);  // alpha_M, alpha_Psi, scale: the uncertainty's

struct SweepAxis {
  ParameterKey key = ParameterKey::kAlphaM;
  std::vector<double> values;
  bool logarithmic = false;  // how the values were spaced (plots use it)
};

// The most points a sweep grid may have: each is one Monte Carlo run (at the paper's sampling level
// 0.05 to 1 s), so a million is days of work; past it a typo is likelier than a plan, and the
// checks before the first row (every point's model, the resume state) would take minutes.
inline constexpr std::size_t kMaxSweepPoints = 1000000;

// The Cartesian product of the axes; point i runs the last axis fastest.
struct SweepGrid {
  std::vector<SweepAxis> axes;

  std::size_t size() const;
  std::vector<double> coordinates(std::size_t index) const;
};

// Linearly or logarithmically spaced values from..to (steps >= 1; log needs 0 < from <= to).
// Throws std::invalid_argument naming what is wrong.
std::vector<double> spaced_values(double from, double to, int steps, bool logarithmic);

using SweepPoint = AnalysisPoint;
// Builds the model and bounds of one grid point from its coordinates (axis order).
using SweepPointBuilder = std::function<SweepPoint(const std::vector<double>& coordinates)>;

struct SweepOptions {
  MonteCarloOptions monte_carlo;
  // Start each point's running maximum from the previous point's worst sample (the same unit
  // sample, rescaled). It is one of this point's samples, so no result changes.
  bool warm_start = true;
  const std::atomic<bool>* cancel = nullptr;  // set (e.g. by SIGINT) to stop after the current sample
  // Worst-case refinement at every point (refine_worst_case in place of Algorithm 1 alone).
  bool refine = false;
  RefineOptions refine_options;
  // The certified upper bound at every point (certify_upper_bound).
  bool certify = false;
  CertifyOptions certify_options;
};

struct SweepPointResult {
  std::size_t index = 0;
  std::vector<double> coordinates;
  MonteCarloSummary summary;
  bool refined = false;
  RefineSummary refinement;  // when refined; its monte_carlo equals `summary`
  bool certified = false;
  CertifySummary certification;  // when certified
};

template <>
struct FieldTable<SweepPointResult> {
  using S = SweepPointResult;
  static constexpr unsigned kResult = kCompared | kPacked;
  static constexpr auto fields =
      std::make_tuple(field("index", &S::index, kResult), field("coordinates", &S::coordinates, kResult),
                      field("summary", &S::summary, kResult), field("refined", &S::refined, kResult),
                      field("refinement", &S::refinement, kResult), field("certified", &S::certified, kResult),
                      field("certification", &S::certification, kResult));
};

// One point: Algorithm 1 (or refinement) and certification as the options say. `warm_index`, when
// given, is the neighbour's worst sample on entry and this point's on return. Returns false when
// cancelled (the result is then incomplete).
bool run_sweep_point(const SweepGrid& grid, const SweepPointBuilder& build, const SweepOptions& options,
                     std::size_t index, std::uint64_t* warm_index, SweepPointResult& result);

// The whole resumable, distributed sweep of a config into a CSV is run_sweep_file (io/sweep_file.hpp).

}  // namespace dyra
