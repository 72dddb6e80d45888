#pragma once
// Random sphere packings (centres uniform in a box, radii within +-20 % of a mean; spheres may
// overlap) and their triangulation input, for the pore-network unit tests.
#include <cstddef>
#include <random>
#include <vector>

#include "wetcd/core/domain.hpp"
#include "wetcd/core/vec3.hpp"
#include "wetcd/pores/triangulation.hpp"

namespace wetcd::test_support {

struct Packing {
  std::vector<double> x, y, z, r;
};

inline Packing random_packing(std::size_t n, Vec3 lo, Vec3 hi, double radius, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Packing p;
  for (std::size_t i = 0; i < n; ++i) {
    p.x.push_back(lo.x + (hi.x - lo.x) * u(rng));
    p.y.push_back(lo.y + (hi.y - lo.y) * u(rng));
    p.z.push_back(lo.z + (hi.z - lo.z) * u(rng));
    p.r.push_back(radius * (0.8 + 0.4 * u(rng)));
  }
  return p;
}

inline pores::TriangulationInput input_of(const Packing& p, const Domain& d, double shell) {
  pores::TriangulationInput in;
  in.x = p.x;
  in.y = p.y;
  in.z = p.z;
  in.radius = p.r;
  in.domain = d;
  in.image_shell = shell;
  return in;
}

}  // namespace wetcd::test_support
