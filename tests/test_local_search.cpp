#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "search/local_search.hpp"

namespace dyra::detail {
namespace {

struct Count {
  int evaluations = 0;
  int throw_at = -1;  // evaluation that throws std::domain_error
  int stop_at = -1;   // evaluation that throws nlopt::forced_stop
};

// -(x - 1)^2 - (y + 2)^2: maximum 0 at (1, -2).
double bowl(unsigned, const double* x, double*, void* raw) {
  Count& c = *static_cast<Count*>(raw);
  ++c.evaluations;
  if (c.evaluations == c.throw_at)
    throw std::domain_error("objective failed at evaluation " + std::to_string(c.throw_at));
  if (c.evaluations == c.stop_at) throw nlopt::forced_stop();
  return -(x[0] - 1.0) * (x[0] - 1.0) - (x[1] + 2.0) * (x[1] + 2.0);
}

nlopt::opt simplex() {
  nlopt::opt opt(nlopt::LN_NELDERMEAD, 2);
  opt.set_xtol_abs(1e-10);
  opt.set_maxeval(2000);
  return opt;
}

TEST(LocalSearch, ConvergesToTheMaximum) {
  Count c;
  nlopt::opt opt = simplex();
  std::vector<double> x{0.0, 0.0};
  double value = 0.0;
  EXPECT_EQ(run_local_search(opt, true, bowl, &c, x, value), LocalSearchEnd::kConverged);
  EXPECT_NEAR(x[0], 1.0, 1e-6);
  EXPECT_NEAR(x[1], -2.0, 1e-6);
  EXPECT_NEAR(value, 0.0, 1e-10);
}

TEST(LocalSearch, AnObjectivesStopEndsTheSearch) {
  Count c;
  c.stop_at = 5;
  nlopt::opt opt = simplex();
  std::vector<double> x{0.0, 0.0};
  double value = 0.0;
  EXPECT_EQ(run_local_search(opt, true, bowl, &c, x, value), LocalSearchEnd::kStopped);
  EXPECT_EQ(c.evaluations, 5);
}

TEST(LocalSearch, AnObjectivesErrorIsRethrownNotSwallowed) {
  // Bare NLopt turns this into "nlopt failure", which searches used to treat as an ordinary end.
  Count c;
  c.throw_at = 7;
  nlopt::opt opt = simplex();
  std::vector<double> x{0.0, 0.0};
  double value = 0.0;
  try {
    run_local_search(opt, true, bowl, &c, x, value);
    FAIL() << "no exception";
  } catch (const std::domain_error& e) {
    EXPECT_STREQ(e.what(), "objective failed at evaluation 7");
  }
  EXPECT_EQ(c.evaluations, 7);
}

TEST(LocalSearch, MinimizesToo) {
  Count c;
  nlopt::opt opt = simplex();
  std::vector<double> x{3.0, 3.0};
  double value = 0.0;
  const nlopt::func negated = [](unsigned n, const double* at, double* g, void* raw) { return -bowl(n, at, g, raw); };
  EXPECT_EQ(run_local_search(opt, false, negated, &c, x, value), LocalSearchEnd::kConverged);
  EXPECT_NEAR(x[0], 1.0, 1e-6);
  EXPECT_NEAR(x[1], -2.0, 1e-6);
}

}  // namespace
}  // namespace dyra::detail
