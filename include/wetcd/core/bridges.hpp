#pragma once
// Liquid bridges of the pendular model in structure-of-arrays form. Like contacts, a bridge is
// held by the owner of its lower-id grain; pairs are local indices i < j, ordered by (i, j).
// The volume is the state that persists (keyed by the ids between steps, ranks and restarts);
// the rest is recomputed each step.
#include <cstdint>
#include <vector>

namespace wetcd {

struct BridgeSet {
  std::vector<std::uint32_t> i, j;
  std::vector<double> volume;       // liquid in the bridge
  std::vector<double> gap;          // surface gap s at the start of the step
  std::vector<double> force;        // capillary attraction at that gap (0 below the threshold volume)
  std::vector<double> pressure;     // Laplace pressure (inside minus outside, < 0 for a concave bridge)

  std::size_t size() const { return i.size(); }
  void clear() { resize(0); }
  void resize(std::size_t m) {
    i.resize(m);
    j.resize(m);
    for (auto* v : {&volume, &gap, &force, &pressure}) v->resize(m);
  }
  // Copies every field of bridge `from` onto index `to` (compaction).
  void copy_within(std::size_t from, std::size_t to) {
    i[to] = i[from];
    j[to] = j[from];
    for (auto* v : {&volume, &gap, &force, &pressure}) (*v)[to] = (*v)[from];
  }
};

}  // namespace wetcd
