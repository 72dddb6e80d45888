#pragma once
// Orders particles along a Morton (Z-order) curve of coarse cells, ties broken by global id.
// The key is a total order that depends on positions and ids only, so two runs (or a run and
// its restart) that reach the same positions hold the particles in the same order.
#include <cstdint>
#include <vector>

#include "wetcd/core/domain.hpp"
#include "wetcd/core/particles.hpp"

namespace wetcd {

class SpaceFillingCurveOrder {
 public:
  // cell: edge of the coarse cells that the curve visits (about one grain diameter).
  SpaceFillingCurveOrder(const Domain& domain, double cell);
  // Computes the order of the locally owned particles; true when it differs from the
  // current one. Then order()[k] is the old index of new position k and
  // new_index()[old] its inverse.
  bool compute(const Particles& p);
  const std::vector<std::uint32_t>& order() const { return order_; }
  const std::vector<std::uint32_t>& new_index() const { return new_index_; }

 private:
  Domain domain_;
  double cell_;
  std::vector<std::uint64_t> key_;
  std::vector<std::uint32_t> order_, new_index_;
};

}  // namespace wetcd
