#pragma once
// The uncertainty Delta = blkdiag(Delta_1, ..., Delta_N) of a generalized plant (Remark 3): full real
// blocks, each bounded in spectral norm by its own radius. The manipulator of Appendix C has two,
// Delta_M (n x n, radius alpha_M) and Delta_Psi (radius alpha_Psi).

#include <initializer_list>
#include <string>
#include <vector>

#include "dyra/core/fwd.hpp"

namespace dyra {

// One full real block: w_k = Delta_k z_k with Delta_k rows x cols.
struct UncertaintyBlock {
  std::string name;  // "M", "Psi" for the manipulator; its radius is called alpha_<name>
  Index rows = 0;
  Index cols = 0;
};

struct UncertaintyStructure {
  std::vector<UncertaintyBlock> blocks;  // in diagonal order

  Index rows() const;  // dim w
  Index cols() const;  // dim z
  Index row_offset(std::size_t block) const;
  Index col_offset(std::size_t block) const;
  std::size_t size() const { return blocks.size(); }
};

// The rules every front end holds a block to (config files, Python's dyra.Model): a name of
// letters, digits and _ (it names the radius, alpha_<name>), no two alike, 1..kMaxBlockSize rows and
// columns.
inline constexpr Index kMaxBlockSize = 64;
bool is_block_name(const std::string& name);
// Throws std::invalid_argument naming the first block that breaks a rule, and what was expected.
void check_structure(const UncertaintyStructure& structure);

// Delta_M (n x n) then Delta_Psi (psi_rows x psi_cols).
UncertaintyStructure manipulator_uncertainty(Index dof, Index psi_rows, Index psi_cols);

// ||Delta_k||_2 <= radius[k], one radius per block. The default is the manipulator's two blocks,
// both zero; alpha_M() and alpha_Psi() name those two.
struct UncertaintyBounds {
  std::vector<double> radius{0.0, 0.0};

  UncertaintyBounds() = default;
  UncertaintyBounds(std::initializer_list<double> radii) : radius(radii) {}
  explicit UncertaintyBounds(std::vector<double> radii) : radius(std::move(radii)) {}

  double alpha_M() const { return radius.at(0); }
  double alpha_Psi() const { return radius.at(1); }
  double& alpha_M() { return radius.at(0); }
  double& alpha_Psi() { return radius.at(1); }

  UncertaintyBounds scaled(double factor) const;
  bool operator==(const UncertaintyBounds&) const = default;
};

// "alpha_<name>", the radius's name in messages, tables and JSON.
std::string radius_name(const UncertaintyBlock& block);

// Throws std::invalid_argument unless there is one finite radius >= 0 per block.
void check_bounds(const UncertaintyStructure& structure, const UncertaintyBounds& bounds);

// "alpha_M = 0.25, alpha_Psi = 9.1".
std::string describe_bounds(const UncertaintyStructure& structure, const UncertaintyBounds& bounds);

// The spectral norm of each block of a block-diagonal Delta.
std::vector<double> block_norms(const UncertaintyStructure& structure, ConstMatrixRef delta);

// Throws std::invalid_argument when delta has the wrong shape, a non-finite entry or a non-zero
// entry off the blocks.
void check_block_diagonal(const UncertaintyStructure& structure, ConstMatrixRef delta);

}  // namespace dyra
