#include "wetcd/contact/space_filling_curve.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace wetcd {

namespace {
// Spreads the low 21 bits of v so that two zero bits separate each.
std::uint64_t spread3(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffull;
  v = (v | v << 16) & 0x1f0000ff0000ffull;
  v = (v | v << 8) & 0x100f00f00f00f00full;
  v = (v | v << 4) & 0x10c30c30c30c30c3ull;
  v = (v | v << 2) & 0x1249249249249249ull;
  return v;
}
}  // namespace

SpaceFillingCurveOrder::SpaceFillingCurveOrder(const Domain& domain, double cell) : domain_(domain), cell_(cell) {}

bool SpaceFillingCurveOrder::compute(const Particles& p) {
  const std::size_t n = p.owned;
  key_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    std::uint64_t c[3];
    const double pos[3] = {p.x[k], p.y[k], p.z[k]};
    for (int a = 0; a < 3; ++a) {
      const double q = std::floor((pos[a] - domain_.lo[a]) / cell_);
      c[a] = q <= 0 ? 0 : (q >= double(0x1fffff) ? 0x1fffff : std::uint64_t(q));
    }
    key_[k] = spread3(c[0]) | spread3(c[1]) << 1 | spread3(c[2]) << 2;
  }
  order_.resize(n);
  std::iota(order_.begin(), order_.end(), 0u);
  bool sorted = true;
  for (std::size_t k = 1; k < n && sorted; ++k)
    sorted = key_[k - 1] < key_[k] || (key_[k - 1] == key_[k] && p.id[k - 1] < p.id[k]);
  if (sorted) return false;
  std::sort(order_.begin(), order_.end(), [&](std::uint32_t a, std::uint32_t b) {
    return key_[a] != key_[b] ? key_[a] < key_[b] : p.id[a] < p.id[b];
  });
  new_index_.resize(n);
  for (std::size_t k = 0; k < n; ++k) new_index_[order_[k]] = std::uint32_t(k);
  return true;
}

}  // namespace wetcd
