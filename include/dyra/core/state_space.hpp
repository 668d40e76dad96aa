#pragma once
// Continuous-time state-space systems G(s) = C (sI - A)^-1 B + D and their frequency response.

#include <Eigen/Eigenvalues>
#include <string>
#include <vector>

#include "dyra/core/fwd.hpp"

namespace dyra {

struct StateSpace {
  Matrix A, B, C, D;

  StateSpace() = default;
  StateSpace(Matrix a, Matrix b, Matrix c, Matrix d);

  Index states() const { return A.rows(); }
  Index inputs() const { return B.cols(); }
  Index outputs() const { return C.rows(); }

  // Throws std::invalid_argument when the four matrices do not fit together.
  void validate() const;
};

// sigma_max of `m` without heap allocation when min(rows, cols) <= 2; larger ones use `gram` and
// `solver` as scratch (no allocation once they have the size).
double max_singular_value(const ComplexMatrix& m, ComplexMatrix& gram,
                          Eigen::SelfAdjointEigenSolver<ComplexMatrix>& solver);

// Eigenvalues of a real square matrix that do not give up: Eigen's real QR iteration fails to
// converge on some benign matrices (a stable 4x4 closed loop was seen), so a failure is retried with
// 100x the iterations, then on the transpose, then with the complex Schur form. Sized once; the
// retries allocate nothing either.
class EigenvalueSolver {
 public:
  explicit EigenvalueSolver(Index size = 0);
  bool compute(ConstMatrixRef a);  // false only when every attempt failed
  const ComplexVector& eigenvalues() const { return values_; }
  int attempts() const { return attempts_; }  // 1 when the first try converged

 private:
  Eigen::EigenSolver<Matrix> real_;
  Eigen::ComplexEigenSolver<ComplexMatrix> complex_;
  Matrix transposed_;
  ComplexMatrix complex_matrix_;
  ComplexVector values_;
  int attempts_ = 0;
};

// Scales the rows and columns of a square matrix by powers of 2 (a diagonal similarity, exact in
// floating point) until each row and column have comparable norms: LAPACK's gebal, without the
// permutations. The eigenvalues are unchanged, and computed to an error of eps times the balanced
// norm instead of the original one. In place, no allocation.
void balance(MatrixRef a);

// Largest real part of the eigenvalues of a square matrix (-inf for an empty one).
double spectral_abscissa(ConstMatrixRef a);

// Evaluates G(jw) many times at O(n^2 (m + 1)) each: A is reduced once to Hessenberg form
// H = Q^T A Q, and each frequency solves (jw I - H) X = Q^T B by a Hessenberg LU.
class FrequencyResponse {
 public:
  FrequencyResponse() = default;
  explicit FrequencyResponse(const StateSpace& sys) { reset(sys); }

  // Re-targets the evaluator at another system, reusing storage when sizes repeat.
  void reset(const StateSpace& sys);

  // G(jw) for w >= 0, written into `out` (resized to outputs x inputs).
  // Returns false when jw I - A is singular to working precision (a pole on the axis).
  bool evaluate(double omega, ComplexMatrix& out);

  // sigma_max(G(jw)); +inf when jw is a pole.
  double max_singular_value(double omega);

  // sigma_max(D), the gain at infinite frequency.
  double gain_at_infinity() const { return gain_at_infinity_; }

  // The Hessenberg form H = Q^T A Q the evaluator works with.
  const Matrix& hessenberg() const { return hessenberg_; }
  const Matrix& orthogonal() const { return q_; }

 private:
  void hessenberg_solve(ComplexMatrix& y) const;  // (jw I - H)^-1 y with the last factorization

  Matrix hessenberg_;
  Matrix q_, b_tilde_, a_, b_;  // a_, b_: the original A, B (refinement residuals)
  std::vector<char> swapped_;
  ComplexMatrix x_, residual_, correction_;
  Vector q_workspace_;
  ComplexMatrix c_tilde_, d_;
  ComplexMatrix lu_, rhs_, response_, gram_;
  ComplexVector pivot_inverse_;  // 1 / U(k, k) of the last factorization
  Eigen::HessenbergDecomposition<Matrix> decomposition_;
  Eigen::SelfAdjointEigenSolver<ComplexMatrix> gram_solver_;
  double gain_at_infinity_ = 0.0;
};

}  // namespace dyra

namespace dyra {
// Hurwitz test with a relative margin: every eigenvalue has Re(lambda) < -margin * ||A||_F.
// The margin keeps poles that rounding could move across the axis out of the "stable" set.
bool is_hurwitz(ConstMatrixRef a, double relative_margin, double* abscissa = nullptr);
// What a failed is_hurwitz test found and required, for messages: "spectral abscissa X; expected
// < -margin ||A||_F = T" (T, not 0, is the bar: a loop with ||A|| = 1e12 needs Re(lambda) < -100).
std::string hurwitz_failure(ConstMatrixRef a, double relative_margin, double abscissa);
}  // namespace dyra
