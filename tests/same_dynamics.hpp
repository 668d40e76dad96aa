#pragma once
// Two robot descriptions with the same dynamics: M, C, g and friction agree at random states
// (shared by the model reader tests: URDF chains, MJCF).

#include <gtest/gtest.h>

#include <random>

#include "dyra/robot/robot.hpp"
#include "test_helpers.hpp"

namespace dyra::testing {

// M, C, g and friction of a and b agree to `tol` relative at 30 random states.
inline void expect_same_dynamics(const RobotDescription& a_desc, const RobotDescription& b_desc, double tol) {
  ASSERT_EQ(a_desc.dof(), b_desc.dof());
  const int n = a_desc.dof();
  const RobotModel a(a_desc), b(b_desc);
  RobotWorkspace wa(a), wb(b);
  Matrix Ma(n, n), Mb(n, n), Ca(n, n), Cb(n, n);
  Vector ga(n), gb(n), fa(n), fb(n);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  for (int trial = 0; trial < 30; ++trial) {
    Vector q(n), v(n);
    for (int i = 0; i < n; ++i) q(i) = u(rng), v(i) = u(rng);
    mass_matrix(a, wa, q, Ma);
    mass_matrix(b, wb, q, Mb);
    EXPECT_TRUE(MatrixNear(Mb, Ma, tol, 1e-14));
    coriolis_matrix(a, wa, q, v, Ca);
    coriolis_matrix(b, wb, q, v, Cb);
    EXPECT_TRUE(MatrixNear(Cb, Ca, tol, 1e-13));
    gravity_torque(a, wa, q, ga);
    gravity_torque(b, wb, q, gb);
    EXPECT_TRUE(MatrixNear(gb, ga, tol, 1e-12));
    friction_torque(a, v, fa);
    friction_torque(b, v, fb);
    EXPECT_TRUE(MatrixNear(fb, fa, tol, 1e-14));
  }
}

}  // namespace dyra::testing
