#pragma once
// A box's joint and payload coordinates as third-order Taylor models, and M(q) through them:
// second-order models in, second-order models out (to_taylor2), the recursions' cubic terms exact
// in between. Internal to the robot module.

#include <vector>

#include "robot/bounds/chain_dynamics.hpp"
#include "robot/bounds/taylor3_model.hpp"
#include "robot/bounds/taylor_model.hpp"

namespace dyra::proven {

// The joints (their sines and cosines) and the payload in the box coordinates the second-order
// models use, renumbered from 0 in slot order.
struct ThirdOrderCoordinates {
  std::vector<Taylor3> q, s, c;
  Taylor3 payload;
  std::vector<int> map;  // the compact symbols' slots in the second-order models
  int slots = 0;         // the second-order models' slot count
  explicit ThirdOrderCoordinates(int n) : q(n), s(n), c(n) { map.reserve(kMaxTaylor3Symbols); }
};

// Lifts q (n models) and the payload into `out`. Every input must be a constant (an interval) or
// one box coordinate c + a e_k as Taylor2::variable makes it, and at most max_symbols (<=
// kMaxTaylor3Symbols) coordinates may appear; false otherwise.
bool lift_coordinates(const Taylor2* q, int n, const Taylor2& payload, int max_symbols, ThirdOrderCoordinates& out);

// Any second-order model x (the direction of q', say) as a third-order one in `out`'s symbols: those
// of x not lifted yet are appended to out.map (the models already lifted keep their numbering);
// false (`out` unchanged) where that would pass max_symbols (<= kMaxTaylor3Symbols).
bool lift_model(const Taylor2& x, int max_symbols, ThirdOrderCoordinates& out, Taylor3* lifted);

// The second-order model of a quantity computed from lifted coordinates.
inline Taylor2 lowered(const Taylor3& x, const ThirdOrderCoordinates& from) {
  return to_taylor2(x, from.map.data(), from.slots);
}

// Per-evaluation scratch of third_order_mass_matrix, sized once for the chain.
struct ThirdOrderMassScratch {
  ThirdOrderCoordinates coordinates;
  ChainScratch<Taylor3> chain;
  std::vector<Taylor3> M;
  explicit ThirdOrderMassScratch(int n) : coordinates(n), chain(n), M(static_cast<std::size_t>(n) * n) {}
};

// M of `chain` at q and payload into M (row-major n x n) through lift_coordinates; false (M
// untouched) where those cannot be lifted.
bool third_order_mass_matrix(const ChainData& chain, const Taylor2* q, const Taylor2& payload, ThirdOrderMassScratch& w,
                             Taylor2* M, int max_symbols = kMaxTaylor3Symbols);

}  // namespace dyra::proven
