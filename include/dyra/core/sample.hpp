#pragma once
// One Delta through S(Delta): stability from A_bar alone, then ||S(Delta)||_inf, with the per-thread
// workspace that makes it allocation-free. Algorithm 1, refinement, margins and eval are built on it.

#include "dyra/core/dual_youla.hpp"
#include "dyra/core/hinf.hpp"
#include "dyra/core/sampling.hpp"

namespace dyra {

// What one Delta does: stability first (on A_bar alone), then the norm.
struct SampleEvaluation {
  bool stable = false;
  bool settled = false;  // the value is final without a norm: Delta = 0, or unstable
  AssemblyStatus assembly = AssemblyStatus::kOk;
  HinfSummary hinf;
};

// Per-thread state for evaluating samples; sized once, then no allocation per sample.
struct SampleWorkspace {
  SampleWorkspace(const DualYoulaModel& model, const HinfOptions& options);

  DualYoulaWorkspace dual_youla;
  HinfSolver hinf;
  SamplerWorkspace sampler;
  Matrix delta;
  EigenvalueSolver loop_eigen;
  ComplexVector poles;  // eig(A_bar), then the fixed eig(A_G)
};

// Decides stability from A_bar alone and fills workspace.poles; assembles S(Delta) when stable.
// The first step of every evaluation, in both methods.
SampleEvaluation check_sample(const DualYoulaModel& model, ConstMatrixRef delta, SampleWorkspace& workspace);

// The full evaluation: check_sample, then the norm of S(Delta) from its known poles.
SampleEvaluation evaluate_sample(const DualYoulaModel& model, ConstMatrixRef delta, SampleWorkspace& workspace);

}  // namespace dyra
