#pragma once
// The dual-Youla parameter S(Delta): the transfer s -> r of Figure 3B with Q removed, in the
// loop realization of note section 2, written in error coordinates e = x - x_a:
//
//   zeta = col(e, x_K) (2n + nK states),  x_a (2n states)
//   zeta' = A_cl zeta + B_w w,   x_a' = A_G x_a + B13 s,   w = L (C_zeta zeta + C_a x_a + D13 s)
//   r     = C_r zeta + D31 w,    L = (I - Delta M)^-1 Delta,  M = D11 + D13 D_K D31
//
// A_cl is the nominal closed loop and A_G = A11 + B13 F_G, both fixed; only
// A_bar = A_cl + B_w L C_zeta depends on Delta. The realization is a similarity transform of the
// note's (x, x_a, x_K) one: S is O(L) term by term, so S(0) = 0 exactly and small Delta loses no
// digits to cancellation.

#include <Eigen/LU>
#include <optional>

#include "dyra/core/controller.hpp"
#include "dyra/core/fwd.hpp"
#include "dyra/core/plant.hpp"
#include "dyra/core/state_space.hpp"

namespace dyra {

// Relative Hurwitz margin used for the nominal checks (see is_hurwitz).
inline constexpr double kNominalStabilityMargin = 1e-10;

class DualYoulaModel {
 public:
  // Uses default_stabilizing_gains. Throws std::invalid_argument when K0 does not stabilize the
  // nominal loop, or F_G / F_K do not stabilize A11 + B13 F_G / A_K + B_K F_K.
  DualYoulaModel(GeneralizedPlant plant, Controller controller);
  DualYoulaModel(GeneralizedPlant plant, Controller controller, StabilizingGains gains);

  const GeneralizedPlant& plant() const { return plant_; }
  const Controller& controller() const { return controller_; }
  const StabilizingGains& gains() const { return gains_; }
  const UncertaintyStructure& uncertainty() const { return plant_.uncertainty; }

  Index loop_states() const { return nominal_loop_.rows(); }  // 2n + nK, the Delta-dependent block
  Index states() const { return loop_states() + plant_.states(); }
  Index inputs() const { return plant_.controls(); }       // s
  Index outputs() const { return plant_.measurements(); }  // r

  const Matrix& nominal_loop() const { return nominal_loop_; }              // A_cl
  const Matrix& factor_dynamics() const { return factor_a_; }               // A_G = A11 + B13 F_G
  const Matrix& loop_input() const { return loop_input_; }                  // B_w
  const Matrix& loop_output() const { return loop_output_; }                // C_zeta
  const Matrix& factor_output() const { return factor_output_; }            // C_a = C11 + D13 F_G
  const Matrix& measurement_output() const { return measurement_output_; }  // C_r = [C31, -F_K]
  const Matrix& feedthrough() const { return feedthrough_; }                // M
  bool has_feedthrough() const { return has_feedthrough_; }
  bool has_measurement_feedthrough() const { return has_d31_; }

  // The fixed LFT T_Delta with S(Delta) = F_u(T_Delta, Delta): inputs (w, s), outputs (z, r), states
  // (zeta, x_a) with A = blkdiag(A_cl, A_G), so its modes are those of the nominal loop and of J:
  //   z = C_zeta zeta + C_a x_a + M w + D13 s,   r = C_r zeta + D31 w.
  // Stable whenever the model exists (both blocks were checked Hurwitz).
  StateSpace uncertainty_channel() const;

 private:
  void build();

  GeneralizedPlant plant_;
  Controller controller_;
  StabilizingGains gains_;
  Matrix nominal_loop_, factor_a_, loop_input_, loop_output_, factor_output_, measurement_output_;
  Matrix feedthrough_;
  bool has_feedthrough_ = false;
  bool has_d31_ = false;
};

// Robust well-posedness of w = Delta z: I - Delta M must stay invertible for every Delta in the
// balls. Block k alone breaks it when radius_k sigma_max(M_kk) >= 1: the rank-one
// Delta_k = v u^T / sigma (M_kk v = sigma u) has norm 1 / sigma and makes I - Delta_k M_kk singular.
// Returns the first such block; none does for certain when max_k radius_k * ||M|| < 1.
struct IllPosedBlock {
  std::size_t block = 0;
  double gain = 0.0;  // radius_k sigma_max(M_kk), >= 1
};
std::optional<IllPosedBlock> find_ill_posed_block(const DualYoulaModel& model, const UncertaintyBounds& bounds);
// Throws std::invalid_argument naming the block find_ill_posed_block finds, its gain and the
// radius below which it is well posed ("block 'NAME': the loop is not well posed: ...").
void check_well_posed(const DualYoulaModel& model, const UncertaintyBounds& bounds);

enum class AssemblyStatus {
  kOk,
  kIllPosed,  // I - Delta M is singular to working precision: the loop is not well posed
};
const char* to_string(AssemblyStatus status);

// Caller-owned scratch for one thread; sized once from the model.
struct DualYoulaWorkspace {
  explicit DualYoulaWorkspace(const DualYoulaModel& model);

  Matrix loop_gain;   // L = (I - Delta M)^-1 Delta
  Matrix loop_block;  // A_bar = A_cl + B_w L C_zeta
  StateSpace system;  // S(Delta), 4n + nK states, ordered (zeta, x_a)

  Matrix input_gain;   // B_w L
  Matrix output_gain;  // D31 L
  Matrix well_posed;   // I - Delta M
  Eigen::PartialPivLU<Matrix> lu;
};

// Computes L and A_bar only: enough to decide stability of S(Delta).
AssemblyStatus assemble_loop_block(const DualYoulaModel& model, ConstMatrixRef delta, DualYoulaWorkspace& workspace);

// Completes workspace.system from the L and A_bar that assemble_loop_block left in `workspace`.
void assemble_system(const DualYoulaModel& model, DualYoulaWorkspace& workspace);

// Computes L, A_bar and the full realization workspace.system of S(Delta).
AssemblyStatus assemble_dual_youla(const DualYoulaModel& model, ConstMatrixRef delta, DualYoulaWorkspace& workspace);

}  // namespace dyra
