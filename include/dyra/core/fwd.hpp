#pragma once
// Eigen vocabulary shared by every dyra module, and the size checks used at API boundaries.

#include <Eigen/Core>
#include <complex>
#include <cstdint>
#include <string>

namespace dyra {

using Index = Eigen::Index;
using Complex = std::complex<double>;

using Matrix = Eigen::MatrixXd;
using Vector = Eigen::VectorXd;
using ComplexMatrix = Eigen::MatrixXcd;
using ComplexVector = Eigen::VectorXcd;

// The most worker threads a run takes (0 asks for every hardware thread), checked by every
// analysis's IsValid whatever the front end.
inline constexpr int kMaxThreads = 4096;

using MatrixRef = Eigen::Ref<Matrix>;
using ConstMatrixRef = const Eigen::Ref<const Matrix>&;
using VectorRef = Eigen::Ref<Vector>;
using ConstVectorRef = const Eigen::Ref<const Vector>&;

// Throws std::invalid_argument("<what>: expected RxC, got rxc") unless the sizes match.
void check_size(const char* what, Index expected_rows, Index expected_cols, Index rows, Index cols);

template <typename Derived>
void check_size(const char* what, Index expected_rows, Index expected_cols, const Eigen::EigenBase<Derived>& m) {
  check_size(what, expected_rows, expected_cols, m.rows(), m.cols());
}

// Largest singular value of a real or complex matrix (0 for an empty one).
double max_singular_value(const Eigen::Ref<const ComplexMatrix>& m);
double max_singular_value(ConstMatrixRef m);

}  // namespace dyra
