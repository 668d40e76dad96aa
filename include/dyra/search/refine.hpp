#pragma once
// Worst-case refinement of Algorithm 1: gradient-based local searches over D_Delta for
//   (a) the largest ||S(Delta)||_inf, a certified lower bound gamma_lower >= gamma_hat, and
//   (b) the largest spectral abscissa of A_bar = A_cl + B_w L C_zeta (> 0 means destabilizing),
// started from the best Monte Carlo samples. Every result comes with the Delta that attains it.
// The robust stability margin, built on search (b), is in margin.hpp.

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "dyra/core/dual_youla.hpp"
#include "dyra/core/montecarlo.hpp"
#include "dyra/core/sampling.hpp"

namespace dyra {

// An unconstrained, analytic parameterization of the spectral-norm balls:
//   Delta_k = alpha_k Y_k h(Y_k^T Y_k),  h(x) = sin(sqrt x) / sqrt x,
// so the singular values of Delta_k are alpha_k |sin sigma_i(Y_k)| <= alpha_k. Every point of the
// closed ball, boundary included, has a finite preimage (sigma = pi/2 is the boundary), so the
// optimizer needs neither constraints nor projections and the result is inside by construction.
// Blocks with a zero bound (or no entries) carry no parameters.
class BallParameterization {
 public:
  BallParameterization(const UncertaintyStructure& structure, const UncertaintyBounds& bounds);

  Index size() const { return size_; }

  // Delta(y): block diagonal, zero off the blocks.
  void to_delta(const double* y, MatrixRef delta);
  // A preimage of `delta`, whose blocks are first clipped into the balls (singular values).
  void from_delta(ConstMatrixRef delta, double* y);
  // The gradient in y of phi(Delta(y)) from G = dphi/dDelta (only its block entries are read).
  void pull_back(const double* y, ConstMatrixRef gradient_delta, double* gradient_y);

 private:
  struct Block {
    Index row = 0, col = 0, rows = 0, cols = 0, offset = 0;
    double alpha = 0.0;
  };
  void decompose(const Block& block, const double* y);

  UncertaintyStructure structure_;
  std::vector<Block> blocks_;
  Index size_ = 0;
  // Scratch of the current block.
  Matrix y_, gram_, w_, h_w_, divided_, e_;
  Vector sigma_, h_;
  Eigen::SelfAdjointEigenSolver<Matrix> eigen_;
};

// Per-thread scratch for the objectives and their gradients.
struct WorstCaseWorkspace {
  WorstCaseWorkspace(const DualYoulaModel& model, const HinfOptions& options);

  SampleWorkspace sample;
  FrequencyResponse channel;  // T_Delta, reduced to Hessenberg form once
  StateSpace channel_system;
  ComplexMatrix t, inner, gain_rhs, s;
  Eigen::JacobiSVD<ComplexMatrix> svd;
  Eigen::EigenSolver<Matrix> eigen;
  Eigen::PartialPivLU<ComplexMatrix> vectors_lu;
  Eigen::PartialPivLU<Matrix> well_posed_lu;
};

struct ObjectiveValue {
  bool stable = false;  // decided exactly as dyra eval and Algorithm 1 decide it
  double value = std::numeric_limits<double>::quiet_NaN();
  double peak_frequency = std::numeric_limits<double>::quiet_NaN();  // (a) only
};

// (a) ||S(Delta)||_inf (+inf when unstable) and, when `gradient` is given and S is stable, its
// gradient dsigma_max(S(jw*))/dDelta at the peak w* from dS = T21 (I - Delta T11)^-1 dDelta
// (I - T11 Delta)^-1 T12 (a subgradient where the top singular value or the peak is not simple).
ObjectiveValue hinf_objective(const DualYoulaModel& model, ConstMatrixRef delta, WorstCaseWorkspace& workspace,
                              Matrix* gradient);

// (b) The spectral abscissa of A_bar (+inf when the loop is ill posed) and its gradient from the
// eigenvalue sensitivity d lambda = y^H dA_bar x / (y^H x) of the rightmost eigenvalue.
ObjectiveValue abscissa_objective(const DualYoulaModel& model, ConstMatrixRef delta, WorstCaseWorkspace& workspace,
                                  Matrix* gradient);

enum class RefineObjective { kHinfNorm, kSpectralAbscissa };
const char* to_string(RefineObjective objective);

struct LocalSearchOptions {
  int max_evaluations = 400;          // per local search
  double relative_tolerance = 1e-12;  // NLopt ftol_rel and xtol_rel
  bool stop_when_destabilized = false;

  bool IsValid(std::string* error) const;
};

struct LocalSearchResult {
  double value = -std::numeric_limits<double>::infinity();  // the best objective value found
  double peak_frequency = std::numeric_limits<double>::quiet_NaN();
  bool destabilizing = false;  // some evaluated Delta destabilizes; `delta` is then that Delta
  Matrix delta;
  std::uint64_t evaluations = 0;
};

// One L-BFGS ascent (NLopt LD_LBFGS) over the ball parameterization from `start`.
LocalSearchResult maximize_locally(const DualYoulaModel& model, const UncertaintyBounds& bounds,
                                   RefineObjective objective, ConstMatrixRef start, WorstCaseWorkspace& workspace,
                                   const LocalSearchOptions& options);

struct RefineOptions {
  int starts = 8;         // the best Monte Carlo samples per objective
  int random_starts = 4;  // plus uniform samples drawn after the Monte Carlo ones (same seed)
  LocalSearchOptions local;
  int threads = 0;  // 0 means every hardware thread; results do not depend on it

  bool IsValid(std::string* error) const;
};

enum class RefineStatus { kNotRun, kFinite, kDestabilizing };
const char* to_string(RefineStatus status);

struct RefineSummary {
  RefineStatus status = RefineStatus::kNotRun;
  double gamma_mc = std::numeric_limits<double>::quiet_NaN();
  // max ||S(Delta)||_inf over the witnesses, >= gamma_mc; +inf when destabilizing. It is the norm
  // that dyra eval computes for `delta`.
  double gamma_lower = std::numeric_limits<double>::quiet_NaN();
  double peak_frequency = std::numeric_limits<double>::quiet_NaN();
  bool destabilizing = false;
  double max_real_part = std::numeric_limits<double>::quiet_NaN();  // the largest abscissa found
  Matrix delta;                   // the witness: destabilizing, or attaining gamma_lower
  bool improved = false;          // the local searches beat the best sample
  std::uint64_t evaluations = 0;  // objective evaluations of the local searches
  int local_searches = 0;
  double seconds = 0.0;
  MonteCarloSummary monte_carlo;
  RefineOptions options;
};

template <>
struct FieldTable<RefineSummary> {
  using S = RefineSummary;
  static constexpr unsigned kResult = kCompared | kPacked | kReported;
  static constexpr auto fields = std::make_tuple(
      field("status", &S::status, kResult), field("gamma_mc", &S::gamma_mc, kResult),
      field("gamma_lower", &S::gamma_lower, kResult), field("peak_frequency", &S::peak_frequency, kResult),
      field("destabilizing", &S::destabilizing, kResult), field("max_real_part", &S::max_real_part, kResult),
      field("delta", &S::delta, kResult), field("improved", &S::improved, kResult),
      field("evaluations", &S::evaluations, kResult), field("local_searches", &S::local_searches, kResult),
      field("seconds", &S::seconds, kPacked | kReported), field("monte_carlo", &S::monte_carlo, kResult));
};

// Runs Algorithm 1 (keep_best = starts), then the local searches: (b) first; (a) when no
// destabilizing Delta turned up.
RefineSummary refine_worst_case(const DualYoulaModel& model, const UncertaintyBounds& bounds,
                                const MonteCarloOptions& monte_carlo, const RefineOptions& options);

}  // namespace dyra
