#include "robot/bounds/third_order_mass.hpp"

#include <algorithm>

namespace dyra::proven {
namespace {

// The box coordinate x rides on (its slot), -1 for a constant, -2 for any other model.
int coordinate_of(const Taylor2& x) {
  if (x.slots == 0) return -1;
  int slot = -1;
  for (int k = 0; k < x.slots; ++k) {
    if (x.a[k] == 0.0) continue;
    if (slot >= 0) return -2;
    slot = k;
  }
  if (x.r != 0.0 || std::any_of(x.q.begin(), x.q.begin() + x.pairs(), [](double v) { return v != 0.0; })) return -2;
  return slot;  // -1: every coefficient 0, a constant
}

}  // namespace

bool third_order_mass_matrix(const ChainData& chain, const Taylor2* q, const Taylor2& payload, ThirdOrderMassScratch& w,
                             Taylor2* M, int max_symbols) {
  const int n = chain.dof();
  int slots = payload.slots;
  std::array<int, kMaxTaylorSymbols> compact;
  compact.fill(-1);
  w.map.clear();
  auto use = [&](const Taylor2& x) {
    slots = std::max(slots, x.slots);
    const int k = coordinate_of(x);
    if (k == -2) return false;
    if (k >= 0 && compact[k] < 0) {
      if (static_cast<int>(w.map.size()) >= std::min(max_symbols, kMaxTaylor3Symbols)) return false;
      compact[k] = 0;  // numbered below, in slot order
      w.map.push_back(k);
    }
    return true;
  };
  for (int i = 0; i < n; ++i)
    if (!use(q[i])) return false;
  if (!use(payload)) return false;
  std::sort(w.map.begin(), w.map.end());
  for (std::size_t b = 0; b < w.map.size(); ++b) compact[w.map[b]] = static_cast<int>(b);
  const int symbols = static_cast<int>(w.map.size());
  auto lift = [&](const Taylor2& x) {
    const int k = coordinate_of(x);
    if (k < 0) {
      Taylor3 v(x.c);
      v.r = x.r;
      return v;
    }
    return Taylor3::linear(x.c, x.a[k], compact[k], symbols);
  };
  for (int i = 0; i < n; ++i) {
    w.q[i] = lift(q[i]);
    const int k = coordinate_of(q[i]);
    if (k >= 0) {
      sin_cos_linear(q[i].c, q[i].a[k], compact[k], symbols, &w.s[i], &w.c[i]);
    } else {
      Interval s, c;
      sin_cos(Interval(q[i].c) + Interval(-q[i].r, q[i].r), &s, &c);
      w.s[i] = Taylor3(s);
      w.c[i] = Taylor3(c);
    }
  }
  chain_poses(chain, w.q.data(), w.s.data(), w.c.data(), w.chain);
  chain_mass_matrix(chain, lift(payload), w.chain, w.M.data());
  for (int k = 0; k < n * n; ++k) M[k] = to_taylor2(w.M[k], w.map.data(), slots);
  return true;
}

}  // namespace dyra::proven
