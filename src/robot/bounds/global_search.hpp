#pragma once
// The global search behind every bound: max f over [0,1]^d by Sobol points, then BOBYQA from the
// best of them. Internal to the robot module.

#include <functional>
#include <limits>
#include <vector>

#include "dyra/robot/bounds.hpp"

namespace dyra::bounds_detail {

struct Found {
  double value = -std::numeric_limits<double>::infinity();
  std::vector<double> u;
};

// Global search for max f over [0,1]^d: Sobol points, then BOBYQA from the best `starts`.
Found maximize(int dims, const BoundsOptions& options, const std::function<double(const double*)>& f);

}  // namespace dyra::bounds_detail
