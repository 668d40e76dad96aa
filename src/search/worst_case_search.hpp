#pragma once
// Internal to the search module: the pieces refine.cpp and margin.cpp share.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "dyra/core/sampling.hpp"
#include "dyra/search/refine.hpp"

namespace dyra::detail {

int resolved_threads(int threads);  // 0: every hardware thread

// Puts each block of `delta` inside its ball: a block whose spectral norm exceeds the bound (by
// rounding) is scaled onto the sphere.
void clip_to_bounds(const UncertaintyStructure& s, const UncertaintyBounds& bounds, MatrixRef delta);

// Local searches from every start, in parallel; result k belongs to start k, so a merge never
// depends on the schedule.
std::vector<LocalSearchResult> search_all(const DualYoulaModel& model, const UncertaintyBounds& bounds,
                                          RefineObjective objective, const std::vector<Matrix>& starts,
                                          const HinfOptions& hinf, const LocalSearchOptions& local, int threads);

// The best result: destabilizing first (the most destabilizing for (b)), then the largest value;
// ties to the lower start.
std::size_t best_result(const std::vector<LocalSearchResult>& results);

Matrix sample_delta(const DeltaSampler& sampler, std::uint64_t index, const UncertaintyBounds& bounds);

}  // namespace dyra::detail
