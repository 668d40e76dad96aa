#pragma once
// Models shared by the refinement and margin tests.

#include <cmath>
#include <string>
#include <vector>

#include "dyra/core/dual_youla.hpp"
#include "dyra/io/config.hpp"

namespace dyra::testing {

inline Config elbow(const std::string& name, std::vector<std::string> overrides = {}) {
  return load_config(std::string(DYRA_SOURCE_DIR) + "/configs/elbow_" + name + ".toml", overrides);
}

// One joint: q'' = (1 + d_M) u + d_Psi,f z_f + d_Psi,v q', u = -Kp q - Kd q'. Its characteristic
// polynomial s^2 + ((1 + d_M) Kd - d_v) s + (1 + d_M) Kp is Hurwitz iff 1 + d_M > 0 and
// (1 + d_M) Kd > d_v: the margins are 1 along alpha_M, Kd along alpha_Psi.
inline DualYoulaModel single_joint(double kp, double kd) {
  PlantOptions options;
  options.dof = 1;
  return DualYoulaModel(make_manipulator_plant(options),
                        make_pd({Vector::Constant(1, kp), Vector::Constant(1, kd), Vector::Zero(1)}));
}

// Golden-section maximum of a unimodal function on [a, b].
template <typename F>
double golden_maximum(F f, double a, double b, double* argmax = nullptr) {
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - r * (b - a), d = a + r * (b - a), fc = f(c), fd = f(d);
  for (int i = 0; i < 200 && b - a > 1e-15 * (1 + std::abs(a) + std::abs(b)); ++i) {
    if (fc > fd) {
      b = d, d = c, fd = fc, c = b - r * (b - a), fc = f(c);
    } else {
      a = c, c = d, fc = fd, d = a + r * (b - a), fd = f(d);
    }
  }
  if (argmax) *argmax = 0.5 * (a + b);
  return std::max(fc, fd);
}

}  // namespace dyra::testing
