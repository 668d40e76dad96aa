#pragma once
// Writes a model as a model.type = "generalized_plant" config: every matrix with 17 significant
// digits, so reading it back gives the same doubles. Shared by the library and CLI tests.

#include <fmt/format.h>

#include <string>

#include "dyra/core/dual_youla.hpp"
#include "dyra/core/uncertainty.hpp"

namespace dyra::testing {

inline std::string toml_matrix(const Matrix& m) {
  std::string out = "[";
  for (Index i = 0; i < m.rows(); ++i) {
    out += i ? ", [" : "[";
    for (Index j = 0; j < m.cols(); ++j) out += fmt::format("{}{:.17g}", j ? ", " : "", m(i, j));
    out += "]";
  }
  return out + "]";
}

// `extra` is appended (a [sampling] table, say).
inline std::string generalized_plant_toml(const DualYoulaModel& model, const UncertaintyBounds& bounds,
                                          const std::string& name, const std::string& extra = "") {
  const GeneralizedPlant& p = model.plant();
  const Controller& k = model.controller();
  std::string t = fmt::format("[model]\nname = \"{}\"\ntype = \"generalized_plant\"\n\n[plant]\n", name);
  const std::pair<const char*, const Matrix*> matrices[] = {{"A11", &p.A11}, {"B11", &p.B11}, {"B13", &p.B13},
                                                            {"C11", &p.C11}, {"D11", &p.D11}, {"D13", &p.D13},
                                                            {"C31", &p.C31}, {"D31", &p.D31}};
  for (const auto& [key, m] : matrices) t += fmt::format("{} = {}\n", key, toml_matrix(*m));
  for (std::size_t b = 0; b < p.uncertainty.size(); ++b) {
    const UncertaintyBlock& block = p.uncertainty.blocks[b];
    t += fmt::format("\n[[uncertainty.block]]\nname = \"{}\"\nrows = {}\ncols = {}\nradius = {:.17g}\n", block.name,
                     block.rows, block.cols, bounds.radius[b]);
  }
  t += "\n[controller]\ntype = \"state_space\"\n";
  if (k.states() > 0)
    t += fmt::format("A = {}\nB = {}\nC = {}\n", toml_matrix(k.A), toml_matrix(k.B), toml_matrix(k.C));
  t += fmt::format("D = {}\n", toml_matrix(k.D));
  return t + "\n" + extra;
}

}  // namespace dyra::testing
