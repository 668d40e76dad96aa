#include "dyra/core/uncertainty.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace dyra {

Index UncertaintyStructure::rows() const {
  Index n = 0;
  for (const UncertaintyBlock& b : blocks) n += b.rows;
  return n;
}

Index UncertaintyStructure::cols() const {
  Index n = 0;
  for (const UncertaintyBlock& b : blocks) n += b.cols;
  return n;
}

Index UncertaintyStructure::row_offset(std::size_t block) const {
  Index n = 0;
  for (std::size_t k = 0; k < block; ++k) n += blocks.at(k).rows;
  return n;
}

Index UncertaintyStructure::col_offset(std::size_t block) const {
  Index n = 0;
  for (std::size_t k = 0; k < block; ++k) n += blocks.at(k).cols;
  return n;
}

UncertaintyStructure manipulator_uncertainty(Index dof, Index psi_rows, Index psi_cols) {
  return UncertaintyStructure{{{"M", dof, dof}, {"Psi", psi_rows, psi_cols}}};
}

UncertaintyBounds UncertaintyBounds::scaled(double factor) const {
  UncertaintyBounds out = *this;
  for (double& r : out.radius) r *= factor;
  return out;
}

std::string radius_name(const UncertaintyBlock& block) { return "alpha_" + block.name; }

void check_bounds(const UncertaintyStructure& s, const UncertaintyBounds& bounds) {
  if (bounds.radius.size() != s.size())
    throw std::invalid_argument(
        fmt::format("uncertainty bounds: expected {} radii, one per block, got {}", s.size(), bounds.radius.size()));
  for (std::size_t k = 0; k < s.size(); ++k) {
    const double r = bounds.radius[k];
    if (!(r >= 0.0 && std::isfinite(r)))
      throw std::invalid_argument(fmt::format("{}: expected a finite value >= 0, got {}", radius_name(s.blocks[k]), r));
  }
}

std::string describe_bounds(const UncertaintyStructure& s, const UncertaintyBounds& bounds) {
  std::string out;
  for (std::size_t k = 0; k < s.size() && k < bounds.radius.size(); ++k)
    out += fmt::format("{}{} = {}", k ? ", " : "", radius_name(s.blocks[k]), bounds.radius[k]);
  return out;
}

std::vector<double> block_norms(const UncertaintyStructure& s, ConstMatrixRef delta) {
  check_size("Delta", s.rows(), s.cols(), delta);
  std::vector<double> norms;
  Index r = 0, c = 0;
  for (const UncertaintyBlock& b : s.blocks) {
    norms.push_back(max_singular_value(ConstMatrixRef(delta.block(r, c, b.rows, b.cols))));
    r += b.rows;
    c += b.cols;
  }
  return norms;
}

bool is_block_name(const std::string& name) {
  return !name.empty() &&
         name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") == std::string::npos;
}

void check_structure(const UncertaintyStructure& s) {
  if (s.blocks.empty()) throw std::invalid_argument("uncertainty: no blocks; expected at least one");
  for (std::size_t k = 0; k < s.size(); ++k) {
    const UncertaintyBlock& b = s.blocks[k];
    if (!is_block_name(b.name))
      throw std::invalid_argument(fmt::format(
          "uncertainty block {} name \"{}\": expected letters, digits and _ (it names the radius, alpha_<name>)", k + 1,
          b.name));
    for (std::size_t j = 0; j < k; ++j)
      if (s.blocks[j].name == b.name)
        throw std::invalid_argument(
            fmt::format("uncertainty block {} name \"{}\": block {} has it too; expected a name no other block has",
                        k + 1, b.name, j + 1));
    if (b.rows < 1 || b.rows > kMaxBlockSize || b.cols < 1 || b.cols > kMaxBlockSize)
      throw std::invalid_argument(fmt::format("uncertainty block {} '{}' is {}x{}: expected 1..{} rows and columns",
                                              k + 1, b.name, b.rows, b.cols, kMaxBlockSize));
  }
}

void check_block_diagonal(const UncertaintyStructure& s, ConstMatrixRef delta) {
  check_size("Delta", s.rows(), s.cols(), delta);
  std::vector<int> row_block(static_cast<std::size_t>(delta.rows())), col_block(static_cast<std::size_t>(delta.cols()));
  Index r = 0, c = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    for (Index i = 0; i < s.blocks[k].rows; ++i) row_block[static_cast<std::size_t>(r++)] = static_cast<int>(k);
    for (Index j = 0; j < s.blocks[k].cols; ++j) col_block[static_cast<std::size_t>(c++)] = static_cast<int>(k);
  }
  auto shapes = [&] {
    std::string out;
    for (std::size_t k = 0; k < s.size(); ++k)
      out += fmt::format("{}Delta_{} ({}x{})", k ? (k + 1 == s.size() ? " and " : ", ") : "", s.blocks[k].name,
                         s.blocks[k].rows, s.blocks[k].cols);
    return out;
  };
  for (Index i = 0; i < delta.rows(); ++i) {
    for (Index j = 0; j < delta.cols(); ++j) {
      if (!std::isfinite(delta(i, j)))
        throw std::invalid_argument(fmt::format("Delta({}, {}) is not finite", i + 1, j + 1));
      if (row_block[static_cast<std::size_t>(i)] != col_block[static_cast<std::size_t>(j)] && delta(i, j) != 0.0)
        throw std::invalid_argument(fmt::format("Delta({}, {}) = {} lies outside the blocks {}; expected 0", i + 1,
                                                j + 1, delta(i, j), shapes()));
    }
  }
}

}  // namespace dyra
