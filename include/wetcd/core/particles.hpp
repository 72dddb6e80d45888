#pragma once
// Particles as a structure of arrays. Locally owned particles come first, then ghosts
// (ghosts are added by the parallel module; on one rank there are none).
#include <cstdint>
#include <vector>

#include "wetcd/core/vec3.hpp"

namespace wetcd {

struct Particles {
  std::vector<std::uint64_t> id;  // global id, stable for the whole run and across restarts
  std::vector<double> x, y, z;    // centre; wrapped into the domain along periodic axes
  std::vector<double> vx, vy, vz;
  std::vector<double> wx, wy, wz;  // angular velocity
  std::vector<double> radius;
  std::vector<double> inv_mass;     // 0 for fixed grains
  std::vector<double> inv_inertia;  // 1 / (2/5 m r^2), 0 for fixed grains
  std::vector<double> film;         // liquid in the grain's wetting film (0 in dry scenes), volume
  std::size_t owned = 0;            // [0, owned) locally owned, [owned, size()) ghosts

  std::size_t size() const { return id.size(); }
  void resize(std::size_t n);
  // Reorders every array by `order` (new index k holds old index order[k]).
  void permute(const std::vector<std::uint32_t>& order);
  // Copies every field of particle `from` onto index `to` (compaction).
  void copy_within(std::size_t from, std::size_t to);
  Vec3 position(std::size_t i) const { return {x[i], y[i], z[i]}; }
  Vec3 velocity(std::size_t i) const { return {vx[i], vy[i], vz[i]}; }
  Vec3 angular_velocity(std::size_t i) const { return {wx[i], wy[i], wz[i]}; }
};

}  // namespace wetcd
