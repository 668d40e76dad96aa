#pragma once
// From a robot model and the controller's estimate of it to the uncertainty bounds (alpha_M,
// alpha_Psi) of Theorem 1: the paper's steps 2 and 3.
//
//   alpha_M   = max ||M^-1 M_hat - I||_2                                    (9)
//   M_u       = max ||M^-1||_2, C_u, F_u, g_u                               (A1)
//   ||n_tilde|| <= alpha0 + alpha1 ||x||,  n_tilde = n_hat - n              (10)
//   alpha_Psi = ||[M_u alpha0, M_u alpha1]||                                (B3)
//
// over the workspace: joint limits from the model, ||q'|| <= v_max and, for a payload estimate,
// every payload mass in its range. Each maximum is a global search (Sobol points, then NLopt
// BOBYQA from the best of them) and comes with the configuration that attains it.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dyra/core/fields.hpp"
#include "dyra/core/plant.hpp"
#include "dyra/core/sobol.hpp"
#include "dyra/core/trajectory.hpp"
#include "dyra/robot/robot.hpp"

namespace dyra {

// The inner loops of Table C1. AID is an explicit estimate (a second model, or a payload change).
enum class InnerLoop { kPFL, kAID, kSID, kDS, kGC, kNID };
const char* to_string(InnerLoop loop);
bool from_string(std::string_view text, InnerLoop* loop);  // false for an unknown name
std::string name_list(InnerLoop);                          // the names, for messages

// The true payload is anywhere in [min, max]; the controller's model carries `nominal`.
struct PayloadRange {
  double nominal = 1.0, min = 0.5, max = 1.5;
  Eigen::Vector3d offset = Eigen::Vector3d(0.0, 0.0, 0.1);  // in the last link frame
};

struct Estimate {
  InnerLoop loop = InnerLoop::kAID;
  std::optional<RobotDescription> model;  // AID: the controller's model M_hat, n_hat
  std::optional<PayloadRange> payload;    // AID by payload change (model unset)
  Vector diagonal;                        // SID/DS: diag of M_hat; empty: workspace mean of diag M(q)
  std::string spec;                       // as the user gave it, for provenance

  bool IsValid(int dof, std::string* error) const;
};

// How alpha0, alpha1 of (10) are obtained.
enum class PsiMethod {
  kTightest,      // the affine majorant of ||n_tilde|| with the smallest ||[alpha0, alpha1]||, found directly
  kTightestMinv,  // the same for ||M^-1 n_tilde|| = ||w_Psi|| itself; alpha_Psi = ||[alpha0, alpha1]|| without M_u
  kA1,            // composed from the error constants: alpha0 = g_err + Fc_err, alpha1 = C_err v_max + F_err
  kTableC1,       // Table C1's construction: C_err taken as max ||C_hat - C|| over ||q'|| <= v_max (a bound on
                  // the matrix, not per unit speed), so alpha1 = C_err v_max^2 + F_err
};
const char* to_string(PsiMethod method);
bool from_string(std::string_view text, PsiMethod* method);  // false for an unknown name
std::string name_list(PsiMethod);                            // the names, for messages

struct BoundsOptions {
  double v_max = 10.0;                              // ||q'|| <= v_max (rad/s)
  Structure structure = Structure::kRevolute;       // ||x|| = ||q'_sel|| (revolute) or ||(q, q'_sel)||
  std::vector<int> psi_joints;                      // 0-based rows of n_tilde covered by w_Psi; empty: all
  std::vector<int> psi_velocities;                  // 0-based joints whose q' is in x; empty: all
  int sobol_points = 1 << 14;                       // per search
  int starts = 8;                                   // local refinements per search
  int max_evaluations = 400;                        // per local refinement
  int radii = 16;                                   // radii per Sobol direction for n_tilde
  PsiMethod psi_method = PsiMethod::kTightestMinv;  // which alpha0, alpha1 give alpha_Psi (never looser)
  std::optional<SinusoidTrajectory> trajectory;     // set: search along it; v_max becomes its top speed

  bool IsValid(int dof, std::string* error) const;
};

// Where a bound is attained: the configuration and the bound's value there.
struct BoundWitness {
  double value = 0.0;
  Vector q, qdot;
  double payload = 0.0;  // the true payload mass (payload estimates), else 0
};

struct AffineBound {
  double alpha0 = 0.0, alpha1 = 0.0;
  double alpha_Psi = 0.0;  // (B3) with this majorant
  // Tightest method: the configurations where alpha0 + alpha1 ||x|| = ||n_tilde|| (value = ||n_tilde||).
  std::vector<BoundWitness> active;
  double max_violation = 0.0;  // largest ||n_tilde|| - (alpha0 + alpha1 ||x||) the final search found (<= ~0)
  int rounds = 0;              // cutting-plane rounds
  bool converged = false;      // the last search found no violation above 1e-10 relative (closed forms: true)
  // The largest ||n_tilde|| found in each of 200 bins of ||x|| (for plots): (bin's x, value).
  std::vector<std::pair<double, double>> envelope;
};

struct BoundsSummary {
  bool run = false;
  BoundsOptions options;  // as used
  // Truth constants (A1): M_l = min ||M^-1||, M_u = max ||M^-1||, C_u = max ||C(q, q')|| / ||q'||,
  // F_u = max viscous ||f|| / ||q'||, Coulomb_u = max ||Coulomb part||, g_u = max ||g||.
  BoundWitness M_l, M_u, C_u, g_u;
  double F_u = 0.0, coulomb_u = 0.0;
  BoundWitness alpha_M;
  // Estimate errors on the rows psi_joints: g_err = max ||g_hat - g||, C_err = max ||C_hat - C|| / ||q'||,
  // F_err = max viscous ||f_hat - f|| / ||q'||, coulomb_err = max Coulomb ||f_hat - f||.
  BoundWitness g_err, C_err;
  double F_err = 0.0, coulomb_err = 0.0;
  double n_tilde_outside = 0.0;  // max ||n_tilde|| on the rows w_Psi does not cover (0 when it covers all)
  AffineBound tightest, tightest_minv, a1, table_c1;
  double alpha0 = 0.0, alpha1 = 0.0;  // of options.psi_method
  double alpha_Psi = 0.0;
  Vector diagonal;  // SID/DS: the M_hat diagonal used
  long evaluations = 0;
  double seconds = 0.0;

  // The majorant of `method` (tightest, tightest_minv, a1 or table_c1), and the alpha_Psi it gives.
  const AffineBound& majorant(PsiMethod method) const;
  double alpha_psi(PsiMethod method) const;
};

template <>
struct FieldTable<BoundWitness> {
  using S = BoundWitness;
  static constexpr auto fields =
      std::make_tuple(field("value", &S::value, kReported), field("q", &S::q, kReported),
                      field("qdot", &S::qdot, kReported), field("payload", &S::payload, kReported));
};

template <>
struct FieldTable<AffineBound> {
  using S = AffineBound;
  static constexpr auto fields =
      std::make_tuple(field("alpha0", &S::alpha0, kReported), field("alpha1", &S::alpha1, kReported),
                      field("alpha_Psi", &S::alpha_Psi, kReported),
                      field("max_violation", &S::max_violation, kReported), field("rounds", &S::rounds, kReported),
                      field("converged", &S::converged, kReported), field("active", &S::active, kReported));
};

// What dyra bounds --json and the Python module report of a run (its options are reported by the caller).
template <>
struct FieldTable<BoundsSummary> {
  using S = BoundsSummary;
  static constexpr auto fields = std::make_tuple(
      field("alpha_M", &S::alpha_M, kReported), field("M_u", &S::M_u, kReported), field("M_l", &S::M_l, kReported),
      field("C_u", &S::C_u, kReported), field("g_u", &S::g_u, kReported), field("F_u", &S::F_u, kReported),
      field("coulomb_u", &S::coulomb_u, kReported), field("g_err", &S::g_err, kReported),
      field("C_err", &S::C_err, kReported), field("F_err", &S::F_err, kReported),
      field("coulomb_err", &S::coulomb_err, kReported),
      field("n_tilde_outside_psi_rows", &S::n_tilde_outside, kReported), field("tightest", &S::tightest, kReported),
      field("tightest_minv", &S::tightest_minv, kReported), field("A1", &S::a1, kReported),
      field("table_c1", &S::table_c1, kReported), field("alpha0", &S::alpha0, kReported),
      field("alpha1", &S::alpha1, kReported), field("alpha_Psi", &S::alpha_Psi, kReported),
      field("M_hat_diagonal", &S::diagonal, kReported), field("evaluations", &S::evaluations, kReported),
      field("seconds", &S::seconds, kReported));
};

// (B3): alpha_Psi = ||[M_u alpha0, M_u alpha1]|| for ||n_tilde|| <= alpha0 + alpha1 ||x||. For a
// majorant of ||M^-1 n_tilde|| itself (tightest-minv) pass m_u = 1.
double alpha_psi_b3(double m_u, double alpha0, double alpha1);

// For alpha_M >= 1 (no controller can be certified, whatever the gains): one line saying so, with
// the likely causes.
std::string mass_bound_note(double alpha_M);

// The speed limit ||q'|| <= v_max the bounds hold for, and where it comes from: `given` (named
// `given_name` in the source), else a trajectory's top speed (`along_trajectory`: the search sets
// it), else the norm of the model's joint velocity limits when it gives every one, else 10 rad/s.
struct SpeedLimit {
  double v_max = 10.0;
  std::string source;
};
SpeedLimit resolve_v_max(const RobotDescription& truth, std::optional<double> given, bool along_trajectory,
                         const std::string& given_name);

BoundsSummary compute_bounds(const RobotDescription& truth, const Estimate& estimate, const BoundsOptions& options);

// The diagonal M_hat of SID and DS when none is given: the mean of diag M(q) over options.sobol_points
// Sobol points of the workspace (the same as compute_bounds uses).
Vector workspace_mean_diagonal(const RobotDescription& truth, const Estimate& estimate, const BoundsOptions& options);

// Re-evaluation of one bound's function at a witness, for checking a report:
// "M_u", "M_l" (||M^-1||), "alpha_M", "C_u", "g_u", "g_err", "C_err", "n_tilde" (||n_tilde|| on the
// psi rows at q, q'), "minv_n_tilde" (||M^-1 n_tilde|| on them), "x_norm" (||x||). Throws std::invalid_argument for an
// unknown name.
double evaluate_bound(const RobotDescription& truth, const Estimate& estimate, const BoundsOptions& options,
                      const std::string& name, const BoundWitness& at, const Vector& diagonal);

}  // namespace dyra
