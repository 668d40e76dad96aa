#pragma once
// M(q) over a box through third-order Taylor models: second-order models of the joints and the
// payload in, second-order models of M out (to_taylor2), the composite-rigid-body recursion's cubic
// terms exact in between. Internal to the robot module.

#include <vector>

#include "robot/bounds/chain_dynamics.hpp"
#include "robot/bounds/taylor3_model.hpp"
#include "robot/bounds/taylor_model.hpp"

namespace dyra::proven {

// Per-evaluation scratch, sized once for the chain.
struct ThirdOrderMassScratch {
  ChainScratch<Taylor3> chain;
  std::vector<Taylor3> q, s, c, M;
  std::vector<int> map;  // the compact symbols' slots in the second-order models
  explicit ThirdOrderMassScratch(int n) : chain(n), q(n), s(n), c(n), M(static_cast<std::size_t>(n) * n) {
    map.reserve(kMaxTaylor3Symbols);
  }
};

// M of `chain` at q (n models) and payload into M (row-major n x n). Every input must be a
// constant (an interval) or one box coordinate c + a e_k as Taylor2::variable makes it, and at
// most max_symbols (<= kMaxTaylor3Symbols) coordinates may appear; false (M untouched) otherwise.
bool third_order_mass_matrix(const ChainData& chain, const Taylor2* q, const Taylor2& payload, ThirdOrderMassScratch& w,
                             Taylor2* M, int max_symbols = kMaxTaylor3Symbols);

}  // namespace dyra::proven
