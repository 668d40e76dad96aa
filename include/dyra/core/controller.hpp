#pragma once
// Nominal outer-loop controllers K0: u = D_K y + C_K x_K, x_K' = A_K x_K + B_K y,
// with y = col(q, q', q_d, q'_d, q''_d) (5n measurements, Remark 7).

#include <string>

#include "dyra/core/fwd.hpp"
#include "dyra/core/plant.hpp"

namespace dyra {

struct Controller {
  Matrix A, B, C, D;  // A_K (nK x nK), B_K (nK x ny), C_K (nu x nK), D_K (nu x ny)

  Index states() const { return A.rows(); }
  bool is_static() const { return A.rows() == 0; }

  // Throws std::invalid_argument when the matrices do not fit `plant`'s u and y.
  void validate(const GeneralizedPlant& plant) const;
};

// Per-joint gains of the two-DoF PD (42); each vector has `dof` entries.
struct PdGains {
  Vector Kp, Kd, Kff;
};

// The static PD (42): D0 = [-Kp, -Kd, Kp, Kd, Kff].
Controller make_pd(const PdGains& gains);

// A PD whose velocity error passes a first-order low-pass 1/(tau s + 1) per joint:
// x_K' = (q' - q'_d - x_K)/tau,  u = -Kp (q - q_d) - Kd x_K + Kff q''_d.
// Its DC gain is the static PD's; it needs tau > 0.
Controller make_filtered_pd(const PdGains& gains, double tau);

// The state feedbacks of the factorization (B4): A11 + B13 F_G and A_K + B_K F_K stable.
struct StabilizingGains {
  Matrix FG;  // nu x 2n
  Matrix FK;  // ny x nK
};

// Defaults of the issue and (38): F_G = D0 C31 for a static K0; for a dynamic K0 with stable A_K,
// F_G = K0(0) C31 (the DC gain, [-Kp, -Kd] for a filtered PD) and F_K = 0.
// Throws std::invalid_argument when a default does not exist or does not stabilize.
StabilizingGains default_stabilizing_gains(const GeneralizedPlant& plant, const Controller& k0);

}  // namespace dyra
