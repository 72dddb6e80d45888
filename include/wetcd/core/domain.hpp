#pragma once
// The simulation box: bounds, periodic axes, minimum image and wrapping.
#include <array>
#include <cmath>

#include "wetcd/core/vec3.hpp"

namespace wetcd {

struct Domain {
  Vec3 lo, hi;
  std::array<bool, 3> periodic{false, false, false};

  double length(int a) const { return hi[a] - lo[a]; }
  double volume() const { return length(0) * length(1) * length(2); }
  // Shortest periodic image of a separation component along axis a.
  double minimum_image(int a, double d) const {
    if (!periodic[a]) return d;
    const double L = length(a);
    return d - L * std::nearbyint(d / L);
  }
  // Brings a coordinate into [lo, hi) along a periodic axis.
  double wrap(int a, double c) const {
    if (!periodic[a]) return c;
    const double L = length(a);
    c -= L * std::floor((c - lo[a]) / L);
    return c >= hi[a] ? c - L : c;
  }
};

}  // namespace wetcd
