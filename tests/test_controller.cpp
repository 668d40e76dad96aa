#include <gtest/gtest.h>

#include "dyra/core/controller.hpp"
#include "oracles.hpp"
#include "test_helpers.hpp"

namespace dyra {
namespace {

TEST(Controller, PdHasTheTwoDofStructureOf42) {
  PdGains g{Vector(2), Vector(2), Vector(2)};
  g.Kp << 1000, 2000;
  g.Kd << 63.3, 70;
  g.Kff << 1, 2;
  const Controller k = make_pd(g);
  EXPECT_TRUE(k.is_static());
  Matrix d(2, 10);
  d << -1000, 0, -63.3, 0, 1000, 0, 63.3, 0, 1, 0,  //
      0, -2000, 0, -70, 0, 2000, 0, 70, 0, 2;
  EXPECT_EQ(k.D, d);
  const StabilizingGains f = default_stabilizing_gains(make_manipulator_plant({}), k);
  EXPECT_EQ(f.FG, Matrix(d.leftCols(4)));  // F_G = D0 C31 (38)
}

TEST(Controller, FilteredPdHasThePdDcGainAndFiltersTheVelocity) {
  const PdGains g{Vector::Constant(2, 1000), Vector::Constant(2, 63.3), Vector::Constant(2, 0.5)};
  const Controller k = make_filtered_pd(g, 0.01);
  EXPECT_EQ(k.states(), 2);
  const ComplexMatrix dc = oracle::transfer(k.A, k.B, k.C, k.D, Complex(0, 0));
  EXPECT_TRUE(testing::MatrixNear(dc.real(), make_pd(g).D, 1e-14));
  // At the corner frequency 1/tau the velocity gain has magnitude Kd / sqrt(2).
  const ComplexMatrix corner = oracle::transfer(k.A, k.B, k.C, k.D, Complex(0, 100.0));
  EXPECT_NEAR(std::abs(corner(0, 2)), 63.3 / std::sqrt(2.0), 1e-10);
  EXPECT_THROW(make_filtered_pd(g, 0.0), std::invalid_argument);
}

TEST(Controller, UnstableControllerDynamicsNeedAnExplicitFk) {
  const GeneralizedPlant plant = make_manipulator_plant({});
  Controller k = make_filtered_pd({Vector::Constant(2, 1000), Vector::Constant(2, 63.3), Vector::Zero(2)}, 0.01);
  k.A = -k.A;  // unstable A_K
  try {
    default_stabilizing_gains(plant, k);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("FK"), std::string::npos) << e.what();
  }
}

TEST(Controller, SizesAreChecked) {
  const GeneralizedPlant plant = make_manipulator_plant({});
  Controller k = make_pd({Vector::Constant(3, 1.0), Vector::Constant(3, 1.0), Vector::Zero(3)});
  EXPECT_THROW(k.validate(plant), std::invalid_argument);
  EXPECT_THROW(make_pd({Vector::Constant(2, 1.0), Vector::Constant(3, 1.0), Vector::Zero(2)}), std::invalid_argument);
}

}  // namespace
}  // namespace dyra
