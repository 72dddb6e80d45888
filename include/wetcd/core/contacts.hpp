#pragma once
// Contacts in structure-of-arrays form, stored in the order of their first particle (which
// is the space-filling-curve order of the particles), so that a sweep walks memory forward.
// Pairs are keyed by local indices i < j; the impulse r is what i gives j over the step
// (global axes). Wall contacts pair a wall index with a particle; r is what the wall gives
// the particle.
#include <cstdint>
#include <vector>

namespace wetcd {

struct ContactSet {
  std::vector<std::uint32_t> i, j;
  std::vector<double> nx, ny, nz;  // unit normal from i to j
  std::vector<double> gap;         // surface gap at the start of the step (< 0: overlap)
  std::vector<double> inv_an;      // 1 / normal Delassus entry
  std::vector<double> inv_at;      // 1 / tangential Delassus entry
  std::vector<double> rx, ry, rz;  // impulse (warm-started)
  // Cohesive impulse bound dt F_coh >= 0 of a liquid bridge on this pair (0 when dry):
  // the normal impulse may go down to -cohesion, and friction is bounded by mu (r_n + cohesion).
  std::vector<double> cohesion;

  std::size_t size() const { return i.size(); }
  void clear();
  void resize(std::size_t m);
};

struct WallContactSet {
  std::vector<std::uint32_t> wall, particle;
  std::vector<double> gap;
  std::vector<double> nx, ny, nz;  // unit normal from the wall into the grain (a plane's normal)
  // The wall's velocity at the contact from its rotation about its axis (0 where it does not
  // turn; its translation is the wall's own), and the lever (x, y) of the contact from the axis
  // (the wall's torque).
  std::vector<double> vx, vy, lx, ly;
  std::vector<double> inv_an, inv_at;
  std::vector<double> rx, ry, rz;

  std::size_t size() const { return particle.size(); }
  void clear();
  void resize(std::size_t m);
  // Copies every field of entry `from` onto index `to` (compaction).
  void copy_within(std::size_t from, std::size_t to);
};

}  // namespace wetcd
