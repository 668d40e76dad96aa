#pragma once
// Youla parameters Q that are stable by construction, for the design search (dyra design), and
// their projection onto the certified set ||Q||_inf gamma <= rho.
//
// A point theta in the box [-1, 1]^dimension() gives Q = (A, B, C, D) acting on r_fb (Q_ff = 0) with
// real poles -p, p = pole_min (pole_max / pole_min)^((theta + 1) / 2), so every point of the box is a
// Hurwitz Q and the search needs no constraint for stability:
//   decentralized: joint i's s_i sees only its own residuals (position i, velocity i):
//     s_i = sum_j p_j (b_j1 r_pos,i + b_j2 r_vel,i) / (s + p_j) + d_1 r_pos,i + d_2 r_vel,i,
//     b, d = gain theta (each term's DC gain is at most gain): 3 order + 2 numbers per joint.
//   full: order poles shared by all joints, B (order x 2n, scaled by the poles), C (n x order) in
//     [-1, 1], D (n x 2n): order (1 + 3n) + 2n^2 numbers.
// order 0 is a static Q = D.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "dyra/core/youla_controller.hpp"

namespace dyra {

enum class QStructure { kDecentralized, kFull };
const char* to_string(QStructure structure);
bool from_string(std::string_view text, QStructure* structure);  // false for an unknown name
std::string name_list(QStructure);

struct QParameterization {
  int dof = 0;    // n: Q maps 2n feedback residuals (of 5n measurements) to n outputs
  int order = 1;  // poles per joint (decentralized) or in all (full)
  QStructure structure = QStructure::kDecentralized;
  double pole_min = 0.5, pole_max = 200.0;  // rad/s
  double gain = 1.0;                        // the box of the gains (> 0)

  bool IsValid(std::string* error) const;
  int dimension() const;
  // The Q of theta (dimension() entries in [-1, 1]; values outside are clamped).
  YoulaParameter build(const double* theta) const;
  // Multiplies the gain entries of theta (B and D; not the poles or the full structure's C) by
  // `factor`: build(theta) becomes factor * Q, as the projection's scaling of C and D does.
  void scale_gains(std::vector<double>& theta, double factor) const;
};

// Q scaled onto the certified set: Q <- Q min(1, rho / (gamma ||Q||_inf)) (C and D scaled).
struct ProjectedParameter {
  YoulaParameter q;
  double raw_norm = 0.0;   // ||Q||_inf before
  double scale = 1.0;      // in (0, 1]
  double q_norm = 0.0;     // ||Q||_inf after
  double loop_norm = 0.0;  // gamma q_norm <= rho (to the H-infinity tolerance 1e-10, relative)
};
ProjectedParameter project_onto_certified_set(YoulaParameter q, double gamma, double rho);

}  // namespace dyra
