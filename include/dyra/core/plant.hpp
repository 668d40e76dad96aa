#pragma once
// The generalized plant of the perturbed double integrator (paper App. C, Remark 8; note section 1).
//
//   x' = A11 x + B11 w + B13 u        x = col(q, q')
//   z  = C11 x + D11 w + D13 u        z = col(u, z_f, [q], q'_sel), w = Delta z
//   y  = C31 x + D31 w                y = col(q, q', q_d, q'_d, q''_d)

#include <string>
#include <string_view>
#include <vector>

#include "dyra/core/fwd.hpp"
#include "dyra/core/uncertainty.hpp"

namespace dyra {

enum class Structure {
  kRevolute,  // z_Psi = col(z_f, q'_sel): revolute joints, gravity error bounded by a constant
  kGeneral,   // z_Psi = col(z_f, q, q'_sel): Theorem 1's general structure
};
const char* to_string(Structure structure);
bool from_string(std::string_view text, Structure* structure);  // false for an unknown name
std::string name_list(Structure);                               // the names, for messages

struct PlantOptions {
  int dof = 2;
  Structure structure = Structure::kRevolute;
  std::vector<int> psi_joints;      // 0-based joints where w_Psi enters; empty means all
  std::vector<int> psi_velocities;  // 0-based joints whose q' feeds z_Psi; empty means all

  bool IsValid(std::string* error) const;
};

struct GeneralizedPlant {
  int dof = 0;
  UncertaintyStructure uncertainty;
  Matrix A11, B11, B13;
  Matrix C11, D11, D13;
  Matrix C31, D31;

  Index states() const { return A11.rows(); }
  Index controls() const { return B13.cols(); }
  Index measurements() const { return C31.rows(); }
  Index uncertainty_inputs() const { return B11.cols(); }   // w
  Index uncertainty_outputs() const { return C11.rows(); }  // z

  // Throws std::invalid_argument naming the first matrix whose size does not fit.
  void validate() const;
};

// Builds the plant of note section 1 for `options` (which must be valid).
GeneralizedPlant make_manipulator_plant(const PlantOptions& options);

}  // namespace dyra
