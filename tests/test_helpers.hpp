#pragma once
// One matrix comparison for all tests, relative to the larger of the two norms (manif style).

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <iomanip>
#include <sstream>

namespace dyra::testing {

template <typename A, typename B>
::testing::AssertionResult MatrixNear(const Eigen::MatrixBase<A>& actual, const Eigen::MatrixBase<B>& expected,
                                      double relative_tolerance, double absolute_floor = 0.0) {
  if (actual.rows() != expected.rows() || actual.cols() != expected.cols()) {
    return ::testing::AssertionFailure() << "size " << actual.rows() << "x" << actual.cols() << " vs "
                                         << expected.rows() << "x" << expected.cols();
  }
  const double scale = std::max(actual.norm(), expected.norm());
  const double error = (actual - expected).norm();
  if (error <= relative_tolerance * scale + absolute_floor) return ::testing::AssertionSuccess();
  std::ostringstream out;
  out << "||actual - expected|| = " << error << " > " << relative_tolerance << " * " << scale << " + "
      << absolute_floor;
  if (actual.size() <= 40) out << "\nactual:\n" << actual << "\nexpected:\n" << expected;
  return ::testing::AssertionFailure() << out.str();
}

inline ::testing::AssertionResult RelativeNear(double actual, double expected, double relative_tolerance) {
  const double scale = std::max(std::abs(actual), std::abs(expected));
  if (std::abs(actual - expected) <= relative_tolerance * scale) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << std::setprecision(17) << actual << " vs " << expected << " (relative "
                                       << std::abs(actual - expected) / scale << " > " << relative_tolerance << ")";
}

}  // namespace dyra::testing
