// The robust stability margin (margin.hpp) against closed forms: a single joint's characteristic
// polynomial and the planar elbow's eigenvalue-disk bound.

#include <gtest/gtest.h>

#include <cmath>

#include "dyra/search/margin.hpp"
#include "search_fixtures.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

using testing::elbow;
using testing::golden_maximum;
using testing::MatrixNear;
using testing::RelativeNear;
using testing::single_joint;

MarginProblemBuilder single_joint_axis(double kp, double kd, bool along_m, double other) {
  return [=](double value) {
    return AnalysisPoint{single_joint(kp, kd),
                         along_m ? UncertaintyBounds{value, other} : UncertaintyBounds{other, value}};
  };
}

TEST(Margin, SingleJointMarginsEqualTheCharacteristicPolynomialBounds) {
  MarginOptions o;
  o.relative_tolerance = 1e-8;
  o.screening_samples = 200;
  const double kp = 100.0, kd = 20.0;
  struct Case {
    bool along_m;
    double other, expected;
  };
  for (const Case& c : {Case{true, 0.0, 1.0}, Case{false, 0.0, kd}, Case{true, 5.0, 1.0 - 5.0 / kd}}) {
    const MarginSummary m = find_stability_margin(single_joint_axis(kp, kd, c.along_m, c.other), o);
    ASSERT_EQ(m.status, MarginStatus::kBracketed);
    EXPECT_TRUE(RelativeNear(m.upper, c.expected, 1e-6)) << "along " << (c.along_m ? "alpha_M" : "alpha_Psi");
    EXPECT_LE(m.lower, c.expected * (1 + 1e-9));
    // A real scalar's margin 1 exceeds the complex radius, so the lower end cannot be proven
    // along alpha_M; along alpha_Psi (radius Kd, a real crossing at w = 0) it can.
    if (c.along_m && c.other == 0.0) EXPECT_FALSE(m.lower_certified);
    if (!c.along_m) EXPECT_TRUE(m.lower_certified);
    SampleWorkspace ws(single_joint(kp, kd), {});
    EXPECT_FALSE(check_sample(single_joint(kp, kd), m.witness, ws).stable);
  }
}

TEST(Margin, PlanarElbowInertiaMarginEqualsTheEigenvalueDiskBound) {
  // q'' = -(I + Delta_M)(Kp q + Kd q'): each eigenvalue mu of I + Delta_M gives s^2 + mu (Kd s + Kp),
  // and a real 2x2 Delta_M reaches every mu with |mu - 1| <= alpha_M. The margin is the distance
  // from 1 to the crossing curve mu(w) = w^2 / (Kp + j w Kd).
  const double kp = 1000.0, kd = 63.3;
  auto distance = [&](double w) { return -std::abs(w * w / std::complex<double>(kp, w * kd) - 1.0); };
  double at = 0, best = -1e300;
  for (int i = 0; i <= 5000; ++i)
    if (distance(0.02 * i) > best) best = distance(0.02 * i), at = 0.02 * i;
  const double exact = -golden_maximum(distance, at - 0.02, at + 0.02);
  EXPECT_NEAR(exact, 0.86619, 1e-5);
  const Config c = elbow("aid", {"uncertainty.alpha_Psi=0"});
  MarginOptions o;
  o.relative_tolerance = 1e-7;
  const MarginSummary m = find_stability_margin(
      [&](double value) {
        return AnalysisPoint{c.make_model(), {value, 0.0}};
      },
      o);
  ASSERT_EQ(m.status, MarginStatus::kBracketed);
  EXPECT_TRUE(RelativeNear(m.upper, exact, 1e-6));
  // Complex and real 2x2 Delta_M reach the same eigenvalue disk, so the small-gain test proves the
  // lower end: the bracket holds the margin for certain.
  EXPECT_TRUE(m.lower_certified);
  EXPECT_LT(m.lower_certificate_value, 1.0);
}

TEST(Margin, ReportsWhenNothingDestabilizesUpToTheEnd) {
  MarginOptions o;
  o.to = 0.5;
  o.screening_samples = 100;
  const MarginSummary m = find_stability_margin(single_joint_axis(100.0, 20.0, true, 0.0), o);
  EXPECT_EQ(m.status, MarginStatus::kNotFound);
  EXPECT_EQ(m.lower, 0.5);
  EXPECT_EQ(m.witness.size(), 0);
  o.from = 1.5;
  o.to = 2.0;
  EXPECT_EQ(find_stability_margin(single_joint_axis(100.0, 20.0, true, 0.0), o).status, MarginStatus::kUnstableAtFrom);
}

}  // namespace
}  // namespace dyra
