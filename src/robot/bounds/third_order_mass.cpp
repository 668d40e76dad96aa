#include "robot/bounds/third_order_mass.hpp"

#include <algorithm>
#include <array>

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

bool lift_coordinates(const Taylor2* q, int n, const Taylor2& payload, int max_symbols, ThirdOrderCoordinates& out) {
  std::array<int, kMaxTaylorSymbols> compact;
  compact.fill(-1);
  out.map.clear();
  out.slots = payload.slots;
  const int most = std::min(max_symbols, kMaxTaylor3Symbols);
  auto use = [&](const Taylor2& x) {
    out.slots = std::max(out.slots, x.slots);
    const int k = coordinate_of(x);
    if (k == -2) return false;
    if (k >= 0 && compact[k] < 0) {
      if (static_cast<int>(out.map.size()) >= most) return false;
      compact[k] = 0;  // numbered below, in slot order
      out.map.push_back(k);
    }
    return true;
  };
  for (int i = 0; i < n; ++i)
    if (!use(q[i])) return false;
  if (!use(payload)) return false;
  std::sort(out.map.begin(), out.map.end());
  for (std::size_t b = 0; b < out.map.size(); ++b) compact[out.map[b]] = static_cast<int>(b);
  const int symbols = static_cast<int>(out.map.size());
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
    out.q[i] = lift(q[i]);
    const int k = coordinate_of(q[i]);
    if (k >= 0) {
      sin_cos_linear(q[i].c, q[i].a[k], compact[k], symbols, &out.s[i], &out.c[i]);
    } else {
      Interval s, c;
      sin_cos(Interval(q[i].c) + Interval(-q[i].r, q[i].r), &s, &c);
      out.s[i] = Taylor3(s);
      out.c[i] = Taylor3(c);
    }
  }
  out.payload = lift(payload);
  return true;
}

bool lift_model(const Taylor2& x, int max_symbols, ThirdOrderCoordinates& out, Taylor3* lifted) {
  if (x.slots == 0) {
    *lifted = Taylor3(x.c);
    lifted->r = x.r;
    return true;
  }
  std::array<int, kMaxTaylorSymbols> compact;
  compact.fill(-1);
  for (std::size_t b = 0; b < out.map.size(); ++b) compact[out.map[b]] = static_cast<int>(b);
  const int most = std::min(max_symbols, kMaxTaylor3Symbols);
  const std::size_t before = out.map.size();
  auto symbol = [&](int k) {
    if (compact[k] < 0) {
      if (static_cast<int>(out.map.size()) >= most) return false;
      compact[k] = static_cast<int>(out.map.size());
      out.map.push_back(k);
    }
    return true;
  };
  for (int j = 0; j < x.slots; ++j) {
    bool used = x.a[j] != 0.0;
    for (int k = 0; k < x.slots && !used; ++k) used = x.q[k < j ? pair_index(k, j) : pair_index(j, k)] != 0.0;
    if (used && !symbol(j)) {
      out.map.resize(before);
      return false;
    }
  }
  out.slots = std::max(out.slots, x.slots);
  const int symbols = static_cast<int>(out.map.size());
  Taylor3 v = Taylor3::zero(symbols);
  v.c = x.c;
  v.r = x.r;
  for (int j = 0; j < x.slots; ++j) {
    if (compact[j] < 0) continue;
    v.a[compact[j]] = x.a[j];
    for (int k = 0; k <= j; ++k)
      if (compact[k] >= 0)
        v.q[pair_index(std::min(compact[k], compact[j]), std::max(compact[k], compact[j]))] = x.q[pair_index(k, j)];
  }
  *lifted = v;
  return true;
}

bool third_order_mass_matrix(const ChainData& chain, const Taylor2* q, const Taylor2& payload, ThirdOrderMassScratch& w,
                             Taylor2* M, int max_symbols) {
  const int n = chain.dof();
  ThirdOrderCoordinates& x = w.coordinates;
  if (!lift_coordinates(q, n, payload, max_symbols, x)) return false;
  chain_poses(chain, x.q.data(), x.s.data(), x.c.data(), w.chain);
  chain_mass_matrix(chain, x.payload, w.chain, w.M.data());
  for (int k = 0; k < n * n; ++k) M[k] = lowered(w.M[k], x);
  return true;
}

}  // namespace dyra::proven
