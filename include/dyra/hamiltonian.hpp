#pragma once
// Eigenvalues of a real Hamiltonian matrix H = [A G; Q -A^T] (G, Q symmetric) by Van Loan's
// square-reduced method: W = H^2 is skew-Hamiltonian; an orthogonal symplectic (PVL) reduction
// brings it to [A' G'; 0 A'^T] with A' upper Hessenberg, and eig(H) = +-sqrt(eig(A')).
// Half the order of a general eigensolver, at the price of accuracy ~ eps ||H||^2 / |lambda| for
// small eigenvalues; dyra uses it only where a false "near the axis" verdict costs time, not
// correctness (the certificate of the Monte Carlo engine).

#include <Eigen/Eigenvalues>

#include "dyra/fwd.hpp"

namespace dyra {

class SquareReducedHamiltonian {
 public:
  // Computes the n eigenvalues mu of A' (those of H^2, each once) for a 2n x 2n Hamiltonian.
  // Returns false when the QR iteration fails.
  bool compute(ConstMatrixRef hamiltonian);

  // For callers that form W = H^2 themselves (from a factored H): fill the returned 2n x 2n
  // matrix with W, then reduce().
  Matrix& prepare(Index size);
  bool reduce();

  const ComplexVector& squared_eigenvalues() const { return squared_; }
  // ||H^2||_F, the scale of the absolute error in the squared eigenvalues.
  double squared_scale() const { return squared_scale_; }
  // The reduced W: [A' G'; ~0 A'^T] with A' upper Hessenberg (for tests).
  const Matrix& reduced() const { return squared_matrix_; }

 private:
  void apply_symplectic_householder(Index first, Index length, const double* vector, double beta);
  void apply_symplectic_givens(Index index, double c, double s);

  Matrix squared_matrix_;  // W = H^2, reduced in place
  Matrix block_;
  Vector householder_, row_work_, col_work_, col_work2_;
  Matrix identity_;
  Eigen::RealSchur<Matrix> schur_;
  ComplexVector squared_;
  double squared_scale_ = 0.0;
};

}  // namespace dyra
