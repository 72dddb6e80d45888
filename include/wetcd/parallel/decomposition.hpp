#pragma once
// Domain decomposition over linked-cell bins: the bins (edge >= interaction range) form a
// graph weighted by the particles and contacts they hold, edges by the contacts that cross
// them; METIS_PartGraphKway cuts it into one part per rank. A rank owns the particles of its
// bins; the particles of neighbouring bins owned elsewhere are its ghosts.
#include <cstdint>
#include <vector>

#include "wetcd/core/contacts.hpp"
#include "wetcd/core/domain.hpp"
#include "wetcd/core/particles.hpp"
#include "wetcd/parallel/communicator.hpp"

namespace wetcd::parallel {

class BinGrid {
 public:
  BinGrid(const Domain& domain, double edge);
  std::uint32_t bins() const { return std::uint32_t(dims_[0]) * dims_[1] * dims_[2]; }
  std::uint32_t bin_of(double x, double y, double z) const;
  // The distinct bins of the 3x3x3 block around `bin` (itself included), periodic aware.
  const std::vector<std::uint32_t>& neighbours(std::uint32_t bin) const { return neighbours_[bin]; }
  double edge(int axis) const { return domain_.length(axis) / dims_[axis]; }

 private:
  Domain domain_;
  int dims_[3] = {1, 1, 1};
  std::vector<std::vector<std::uint32_t>> neighbours_;
};

class Decomposition {
 public:
  Decomposition(const Domain& domain, double bin_edge, const Communicator& comm);
  const BinGrid& grid() const { return grid_; }
  int owner(std::uint32_t bin) const { return owner_[bin]; }
  int owner_of(const Particles& p, std::size_t k) const { return owner_[grid_.bin_of(p.x[k], p.y[k], p.z[k])]; }
  // Re-partitions from the locally owned particles and this rank's contacts (collective).
  // `replicated`: every rank holds the same particles (set-up); only rank 0's count.
  void partition(const Particles& p, const ContactSet& c, bool replicated);
  // max over ranks of (particles + contacts) / mean; collective.
  double imbalance(const Particles& p, const ContactSet& c) const;
  std::uint64_t partitions() const { return partitions_; }
  // Changes whenever the bin ownership does (partition, adopt): the ghost layer's neighbour
  // graph is rebuilt when it no longer matches.
  std::uint64_t revision() const { return revision_; }
  const std::vector<int>& owners() const { return owner_; }
  // Takes a partition written by a run on the same rank count and bin grid; false if it
  // does not fit (then the caller partitions afresh).
  bool adopt(const std::vector<std::int32_t>& owners);

 private:
  const Communicator& comm_;
  BinGrid grid_;
  std::vector<int> owner_;
  std::uint64_t partitions_ = 0, revision_ = 0;
};

}  // namespace wetcd::parallel
