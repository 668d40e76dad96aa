#pragma once
// The branch-and-bound driver of the proven bounds: boxes in a max-heap by a key (how far the box's
// proven upper value lies above what is still acceptable), refined in fixed batches whose children
// are evaluated in parallel and then taken in a fixed order, so the result is the same bits for any
// thread count. Internal to the robot module.

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <queue>
#include <utility>
#include <vector>

namespace dyra::proven {

struct Box {
  std::vector<double> lo, hi;
  int tag = 0;  // a discrete coordinate (the face of the direction cube), never split
  int depth = 0;
  std::uint64_t id = 0;  // order of creation: breaks ties between equal keys
  double upper = 0.0;    // proven upper value of the box's function
  double value = 0.0;    // the function at the box's centre (attained)
  double value_x = 0.0;  // and the centre's speed (majorant boxes)
  // Majorant boxes: the upper bound is affine in the speed, `upper` at x and `upper2` at x2.
  double x = 0.0, x2 = 0.0, upper2 = 0.0;
  // Majorant boxes over every speed: points (bound_x, bound_u) the majorant must lie above, whether
  // they meet the line the search holds it to (complete), by how much they miss it, and the exact
  // values (speed, norm) at the box's centre.
  std::vector<double> bound_x, bound_u;
  std::vector<std::pair<double, double>> samples;
  bool complete = true;
  double excess = 0.0;
  int split = -1;  // the coordinate to bisect, when the evaluation knows which helps most
  // A box with tag < 0 spans every value of the discrete coordinate; fan_out > 0 splits it into
  // fan_out copies tagged 0 .. fan_out - 1 instead of bisecting.
  int fan_out = 0;
  // Majorant boxes: the speeds below speed_from are bounded for every direction by the joint box
  // this one was fanned out of, whose points there (carried_x, carried_u) it keeps.
  double speed_from = 0.0;
  std::vector<double> carried_x, carried_u;
  double key = 0.0;
};

struct SearchBudget {
  long max_boxes = 1000000;    // boxes evaluated (deterministic)
  double max_seconds = 1e300;  // wall clock, checked between batches
  int batch = 64;              // boxes refined per round (fixed: not the thread count)
  std::function<void(long boxes, double key)> progress;
  const std::atomic<bool>* cancel = nullptr;
};

struct SearchStats {
  long boxes = 0;
  int depth = 0;
  double seconds = 0.0;
  bool exhausted = false;  // stopped by the budget with boxes still open
};

// Refines until no open box has key > 0 or the budget is spent. `evaluate(box, workspace)` fills
// box.upper (and may record what it found at the box's centre); `key(box)` says how far it is above
// what is acceptable (<= 0: done, the box is handed to `retire`). The open boxes left at the end are
// handed to `retire` too. Widths are compared relative to `scale` (the first box's).
template <class Workspace>
SearchStats branch_and_bound(std::vector<Box> initial, const std::vector<double>& scale,
                             const std::function<Workspace()>& make_workspace,
                             const std::function<void(Box&, Workspace&)>& evaluate,
                             const std::function<double(const Box&)>& key,
                             const std::function<void(const Box&)>& retire, const SearchBudget& budget) {
  const auto start = std::chrono::steady_clock::now();
  SearchStats stats;
  tbb::enumerable_thread_specific<Workspace> workspaces(make_workspace);
  auto before = [](const Box& a, const Box& b) { return a.key < b.key || (a.key == b.key && a.id > b.id); };
  std::priority_queue<Box, std::vector<Box>, decltype(before)> open(before);
  auto evaluate_all = [&](std::vector<Box>& boxes) {
    tbb::parallel_for(std::size_t{0}, boxes.size(), [&](std::size_t i) { evaluate(boxes[i], workspaces.local()); });
    stats.boxes += static_cast<long>(boxes.size());
    for (Box& b : boxes) {
      b.key = key(b);
      stats.depth = std::max(stats.depth, b.depth);
      if (b.key > 0.0)
        open.push(std::move(b));
      else
        retire(b);
    }
  };
  std::uint64_t next_id = 0;
  for (Box& b : initial) b.id = next_id++;
  evaluate_all(initial);
  std::vector<Box> children;
  while (!open.empty()) {
    if (stats.boxes >= budget.max_boxes || (budget.cancel && budget.cancel->load()) ||
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > budget.max_seconds) {
      stats.exhausted = true;
      break;
    }
    children.clear();
    while (!open.empty() && static_cast<int>(children.size()) < 2 * budget.batch) {
      Box b = open.top();
      open.pop();
      b.key = key(b);  // what is acceptable may have moved since it was queued
      if (b.key <= 0.0) {
        retire(b);
        continue;
      }
      if (b.tag < 0 && b.fan_out > 0) {
        for (int t = 0; t < b.fan_out; ++t) {
          Box child = b;
          child.tag = t;
          child.fan_out = 0;
          child.depth = b.depth + 1;
          child.id = next_id++;
          children.push_back(std::move(child));
        }
        continue;
      }
      int split = 0;
      double widest = -1.0;
      for (std::size_t d = 0; d < b.lo.size(); ++d) {
        const double w = (b.hi[d] - b.lo[d]) / scale[d];
        if (w > widest) {
          widest = w;
          split = static_cast<int>(d);
        }
      }
      if (b.split >= 0 && b.split < static_cast<int>(b.lo.size()) && b.hi[b.split] > b.lo[b.split]) split = b.split;
      const double mid = 0.5 * (b.lo[split] + b.hi[split]);
      Box left = b, right = std::move(b);
      left.hi[split] = mid;
      right.lo[split] = mid;
      left.depth = right.depth = left.depth + 1;
      left.id = next_id++;
      right.id = next_id++;
      children.push_back(std::move(left));
      children.push_back(std::move(right));
    }
    if (children.empty()) break;
    evaluate_all(children);
    if (budget.progress) budget.progress(stats.boxes, open.empty() ? 0.0 : open.top().key);
  }
  while (!open.empty()) {
    retire(open.top());
    open.pop();
  }
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

}  // namespace dyra::proven
