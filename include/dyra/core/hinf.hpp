#pragma once
// H-infinity norm of a continuous-time system by the Bruinsma-Steinbuch two-step iteration.

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "dyra/core/fwd.hpp"
#include "dyra/core/state_space.hpp"

namespace dyra {

enum class HinfStatus {
  kNotRun,
  kStable,    // value is the norm, to the relative tolerance
  kUnstable,  // the norm is infinite; value is +inf
  kFailed,    // no convergence; value is a lower bound
  // A pole within the stability margin of the axis (|Re lambda| < margin ||A||_F): stability cannot
  // be decided at this precision. value is +inf (not robustly stable), but instability is not proven.
  kMarginal,
};
const char* to_string(HinfStatus status);

struct HinfOptions {
  // The result gamma satisfies gamma <= ||G||_inf <= (1 + tolerance) gamma.
  double tolerance = 1e-8;
  // Stable means Re(lambda) < -stability_margin * ||A||_F for every pole.
  double stability_margin = 1e-10;
  // A Hamiltonian eigenvalue counts as imaginary when |Re| <= imaginary_tolerance |lambda| (plus a
  // rounding floor). Generous on purpose: a false candidate costs one frequency evaluation, a
  // missed one would cost accuracy.
  double imaginary_tolerance = 1e-6;
  int max_iterations = 50;
  // Hamiltonian eigenvalues by Van Loan's square-reduced method (half the order; what SLICOT's
  // AB13DD does through MB03XD) rather than a general eigensolver. The norm itself is always a
  // sigma_max evaluated on the Hessenberg form, so this changes speed, not the accuracy contract.
  bool structured_hamiltonian = true;

  bool IsValid(std::string* error) const;
};

struct HinfSummary {
  HinfStatus status = HinfStatus::kNotRun;
  double value = std::numeric_limits<double>::quiet_NaN();
  double peak_frequency = std::numeric_limits<double>::quiet_NaN();  // rad/s; +inf for D
  double spectral_abscissa = std::numeric_limits<double>::quiet_NaN();
  int iterations = 0;
  HinfOptions options;  // the options actually used
};

// Which test settled the last certify_below call (kNone: it could not certify).
enum class CertificatePath {
  kNone,
  kSquared,     // the squared Hamiltonian of the system
  kReciprocal,  // fast eigenvalues from the system's squared Hamiltonian, slow ones from G(1/s)'s
  kUnsquared,   // the 2n x 2n Hamiltonian itself
};

// Caller-owned solver: holds the workspaces, so one per thread.
class HinfSolver {
 public:
  explicit HinfSolver(HinfOptions options = {});
  ~HinfSolver();
  HinfSolver(const HinfSolver& other);
  HinfSolver& operator=(const HinfSolver& other);
  HinfSolver(HinfSolver&&) noexcept;
  HinfSolver& operator=(HinfSolver&&) noexcept;

  const HinfOptions& options() const { return options_; }

  HinfSummary norm(const StateSpace& sys);

  // The norm of a system the caller has already found stable, with its poles (the start
  // frequencies) given: no eigenvalue problem of A is solved here.
  HinfSummary norm_of_stable(const StateSpace& sys, const Eigen::Ref<const ComplexVector>& poles);

  // True when H(gamma) has no eigenvalue near the imaginary axis (within imaginary_tolerance), which
  // proves ||sys||_inf < gamma for a stable sys with gamma > sigma_max(D). False means "cannot
  // certify", not "exceeds". The squared Hamiltonian first; for a stiff sys also the reciprocal
  // G(1/s)'s, then the unsquared one, each only when the one before cannot decide. No frequency
  // evaluation.
  bool certify_below(const StateSpace& sys, double gamma);
  CertificatePath last_certificate_path() const { return certificate_path_; }

  // The eigenvalues mu = lambda^2 of sys's H(gamma) (gamma > sigma_max(D)) into `mu`, each pair
  // +-lambda once, and their absolute rounding floor; false when the QR iteration fails. The
  // structured reduction of H^2 (skew_hamiltonian.hpp), for the norm's candidates and the
  // certificates alike.
  bool squared_eigenvalues(const StateSpace& sys, double gamma, ComplexVector& mu, double* floor);

  // Whether ||sys||_inf > gamma, from one Hamiltonian eigenvalue problem (candidate frequencies are
  // confirmed by sigma_max evaluations). An unstable system exceeds every gamma.
  bool exceeds(const StateSpace& sys, double gamma);

  // Extra start frequencies for the next norms (for example the peaks of a neighbouring system in an
  // optimization): a good start saves iterations, and the result does not depend on it beyond the
  // tolerance. Empty by default.
  void set_start_frequencies(const std::vector<double>& frequencies) { start_frequencies_ = frequencies; }

 private:
  void factor_hamiltonian(const StateSpace& sys, double gamma);
  void build_hamiltonian(const StateSpace& sys, double gamma);
  // W = H^2's blocks W11, W12 = -W12^T and W21 = -W21^T (W22 = W11^T) from factor_hamiltonian's factors.
  void squared_blocks(const StateSpace& sys, MatrixRef w11, MatrixRef w12, MatrixRef w21);
  // The same blocks at a compile-time size by column operations of length N: at 8 .. 30 states the
  // setup of Eigen's general matrix product outweighs its n^3 work.
  template <int N>
  void fixed_squared_blocks(const StateSpace& sys, Eigen::Matrix<double, N, N>& w11, Eigen::Matrix<double, N, N>& w12,
                            Eigen::Matrix<double, N, N>& w21);
  // Collects the frequencies w >= 0 where H(gamma) may have eigenvalues jw, sorted.
  bool imaginary_axis_frequencies(const StateSpace& sys, double gamma, std::vector<double>& out);
  // The same from the (2n + m + p) even pencil, used when gamma is so close to sigma_max(D) that
  // R = gamma^2 I - D^T D is ill-conditioned and the Hamiltonian would lose the crossings.
  bool pencil_axis_frequencies(const StateSpace& sys, double gamma, std::vector<double>& out);
  static constexpr double kPencilThreshold = 1e-6;  // on 1 - (sigma_max(D) / gamma)^2
  // Best sigma_max over the candidates and the geometric midpoints between neighbours.
  double best_over_candidates(const std::vector<double>& candidates, double* best_frequency);
  // Golden-section maximization of sigma_max around every lightly damped pole (and the peak, when a
  // lightly damped pole is near it); raises *gamma and moves *peak when it attains more. Returns
  // whether it did.
  bool polish_lightly_damped(const Eigen::Ref<const ComplexVector>& poles, double* gamma, double* peak);
  double golden_section_peak(double lo, double hi, double* at);
  // Raises (*gamma, *peak) towards the local maximum of sigma_max near *peak > 0 (Brent's method on
  // a bracket found by stepping outwards), within `budget` gain evaluations.
  void climb_to_local_peak(double* gamma, double* peak, int budget);
  bool near_axis(const Complex& mu, double mu_floor) const;  // a squared eigenvalue to probe
  template <class Reduction>
  bool reduce_skew(Reduction& reduction, const StateSpace& sys, ComplexVector& mu, double* floor);
  // G(1/s) = (A^-1, A^-1 B, -C A^-1, D - C A^-1 B) into reciprocal_: the same H-infinity norm, with
  // the slow eigenvalues that squaring loses for G among its fast ones. False when A^-1 is not finite.
  bool build_reciprocal(const StateSpace& sys);
  // Whether the slow eigenvalues of H(gamma), taken from the reciprocal system's squared Hamiltonian,
  // and the fast ones, from sys's own, together prove no crossing (see certify_below).
  bool split_certifies() const;

  HinfOptions options_;
  FrequencyResponse response_;
  HinfSummary iterate(const StateSpace& sys, const Eigen::Ref<const ComplexVector>& poles);

  Matrix pole_hessenberg_;  // the QR's working copy of the frequency response's Hessenberg form
  ComplexVector poles_;
  EigenvalueSolver hamiltonian_solver_;
  EigenvalueSolver pole_solver_;
  // The structured reductions' workspaces, one per compiled order and one dynamic (internal kernels,
  // src/core/skew_hamiltonian.hpp): allocated once with the solver.
  struct SkewReductions;
  // Owns a T and copies it with the solver (T complete only where the copy is defined).
  template <class T>
  struct Owned {
    std::unique_ptr<T> p;
    Owned() = default;
    explicit Owned(std::unique_ptr<T> q) : p(std::move(q)) {}
    Owned(const Owned& o) : p(o.p ? std::make_unique<T>(*o.p) : nullptr) {}
    Owned& operator=(const Owned& o) {
      if (this != &o) p = o.p ? std::make_unique<T>(*o.p) : nullptr;
      return *this;
    }
    Owned(Owned&&) noexcept = default;
    Owned& operator=(Owned&&) noexcept = default;
    ~Owned() = default;
    T* operator->() const { return p.get(); }
  };
  Owned<SkewReductions> skew_;
  ComplexVector squared_eigenvalues_;
  ComplexVector pencil_eigenvalues_;  // the finite ones first
  Matrix hamiltonian_;
  Matrix r_inverse_, scratch_, b_rinv_;
  // One scratch matrix per shape, so none is ever resized (and reallocated) between uses.
  Matrix a_h_, s_g_, s_q_, dtc_, drinv_, sqc_, bc_, sgbc_, sgbcsq_, gq_, ab_, absg_, csq_, ca_, ct_, square_;
  Eigen::LDLT<Matrix> ldlt_;
  StateSpace reciprocal_;
  Eigen::PartialPivLU<Matrix> a_lu_;
  ComplexVector direct_mu_, reciprocal_mu_;
  double direct_floor_ = 0.0, reciprocal_floor_ = 0.0;
  CertificatePath certificate_path_ = CertificatePath::kNone;
  Matrix pencil_m_, pencil_n_;
  Eigen::GeneralizedEigenSolver<Matrix> pencil_solver_;
  std::vector<double> candidates_;
  std::vector<double> start_frequencies_;
};

HinfSummary hinf_norm(const StateSpace& sys, const HinfOptions& options = {});
bool exceeds(const StateSpace& sys, double gamma, const HinfOptions& options = {});

}  // namespace dyra
