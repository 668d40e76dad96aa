#pragma once
// Proven upper bounds of alpha_M, M_u and alpha_Psi by interval branch-and-bound: what
// `dyra certify` and `dyra controller` may rest a certificate on, where compute_bounds (bounds.hpp)
// only searches.
//
// The rigid-body recursions (composite-rigid-body M(q), Newton-Euler g(q) and C(q, q')q') run on an
// interval scalar with outward rounding, so over a box of joint positions, speed directions, speeds
// and payload masses they enclose every value. Each bound's function is then bounded on the box
// (a preconditioned, Krawczyk-type bound for the M^-1 factor and a verified spectral norm), and the
// boxes that could still hold a larger value are bisected. The searched values (compute_bounds's)
// are the lower ends: every bound is reported as [searched, proven] with the gap between them.
//
//   alpha_M  >= sup ||M^-1 (M_hat - M)||_2          over joint box x payload range
//   M_u      >= sup ||M^-1||_2 = 1 / inf lambda_min(M)
//   (alpha0, alpha1) with ||M^-1 n_tilde|| <= alpha0 + alpha1 ||q'|| on the whole state set
//            (tightest-minv; ||q'|| <= v_max, q' = rho d with d on the unit sphere, by its cube faces)
//   alpha_Psi = ||(alpha0, alpha1)||
//
// M and C do not depend on the first joint of a serial chain (kinetic energy is invariant under a
// rigid motion of the whole arm), and g does not when that joint's axis is along gravity: those
// joints are held at 0 instead of searched.

#include <atomic>
#include <functional>
#include <limits>
#include <string>

#include "dyra/core/fields.hpp"
#include "dyra/robot/bounds.hpp"

namespace dyra {

struct ProvenBoundsOptions {
  double gap_tolerance = 0.01;  // stop a bound once (proven - searched) / searched <= this
  long max_boxes = 4000000;     // per bound: the deterministic budget
  double max_seconds = 900.0;   // per bound, wall clock (a run stopped by it depends on the machine)
  int threads = 0;              // 0: all cores; the result does not depend on it
  bool majorant = true;         // false: alpha_M and M_u only
  // Called between batches: the bound's name, boxes so far, its current proven gap.
  std::function<void(const std::string& bound, long boxes, double gap)> progress;
  // Set (e.g. by SIGINT) to stop between batches: the bounds so far still hold, above the gap.
  const std::atomic<bool>* cancel = nullptr;

  bool IsValid(std::string* error) const;
};

// One bound: the proven upper value, the search's lower value (a state attains it) and the gap.
struct ProvenValue {
  double proven = std::numeric_limits<double>::infinity();
  double searched = 0.0;
  double gap = std::numeric_limits<double>::infinity();  // (proven - searched) / searched; 0 when both are 0
  bool within_tolerance = false;
  long boxes = 0;
  int depth = 0;
  double seconds = 0.0;
  BoundWitness witness;        // where the searched value is attained (the search's, or a box centre above it)
  bool search_missed = false;  // a box centre beat the search: the searched value was not the maximum
};

// The proven affine majorant of ||M^-1 n_tilde|| (tightest-minv).
struct ProvenMajorant {
  double alpha0 = 0.0, alpha1 = 0.0;
  ProvenValue alpha_Psi;  // ||(alpha0, alpha1)||, proven; searched = the min-norm majorant of attained points
  double searched_alpha0 = 0.0, searched_alpha1 = 0.0;
};

struct ProvenBoundsSummary {
  bool run = false;
  ProvenBoundsOptions options;
  ProvenValue alpha_M, M_u;
  ProvenMajorant tightest_minv;
  double alpha_Psi = std::numeric_limits<double>::infinity();  // proven, of tightest-minv
  bool complete = false;                                       // every bound within the gap tolerance
  bool cancelled = false;                                      // options.cancel fired
  double seconds = 0.0;
};

template <>
struct FieldTable<ProvenValue> {
  using S = ProvenValue;
  static constexpr auto fields =
      std::make_tuple(field("proven", &S::proven, kReported), field("searched", &S::searched, kReported),
                      field("gap", &S::gap, kReported), field("within_tolerance", &S::within_tolerance, kReported),
                      field("boxes", &S::boxes, kReported), field("depth", &S::depth, kReported),
                      field("seconds", &S::seconds, kReported), field("search_missed", &S::search_missed, kReported),
                      field("witness", &S::witness, kReported));
};

template <>
struct FieldTable<ProvenMajorant> {
  using S = ProvenMajorant;
  static constexpr auto fields = std::make_tuple(
      field("alpha0", &S::alpha0, kReported), field("alpha1", &S::alpha1, kReported),
      field("searched_alpha0", &S::searched_alpha0, kReported),
      field("searched_alpha1", &S::searched_alpha1, kReported), field("alpha_Psi", &S::alpha_Psi, kReported));
};

template <>
struct FieldTable<ProvenBoundsSummary> {
  using S = ProvenBoundsSummary;
  static constexpr auto fields =
      std::make_tuple(field("alpha_M", &S::alpha_M, kReported), field("M_u", &S::M_u, kReported),
                      field("tightest_minv", &S::tightest_minv, kReported),
                      field("alpha_Psi", &S::alpha_Psi, kReported), field("complete", &S::complete, kReported),
                      field("cancelled", &S::cancelled, kReported), field("seconds", &S::seconds, kReported));
};

// Why the proven path cannot run for these options (empty when it can): it covers the whole
// workspace (no trajectory), revolute structure, w_Psi over every row and every speed, and a state
// box (joints, direction, speed, payload) of at most 16 coordinates: 8 joints, 7 with a payload range.
std::string proven_bounds_unsupported(const RobotDescription& truth, const Estimate& estimate,
                                      const BoundsOptions& options);

// Proves upper bounds for the searched summary `searched` (compute_bounds's, for the same truth,
// estimate and options). Throws std::invalid_argument when proven_bounds_unsupported says why.
ProvenBoundsSummary prove_bounds(const RobotDescription& truth, const Estimate& estimate, const BoundsOptions& options,
                                 const BoundsSummary& searched, const ProvenBoundsOptions& proven_options);

}  // namespace dyra
