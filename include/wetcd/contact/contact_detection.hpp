#pragma once
// Neighbour search by linked cells and construction of this step's contact sets: geometry
// (normal, gap), the Delassus entries of each pair, and the warm start from the previous
// step's impulses, matched by pair. Contacts come out ordered by (i, j).
#include <cstdint>
#include <vector>

#include "wetcd/core/contacts.hpp"
#include "wetcd/core/domain.hpp"
#include "wetcd/core/particles.hpp"
#include "wetcd/core/wall.hpp"

namespace wetcd {

// The Delassus entries of every contact from the bodies' current inverse masses and inertias
// (1/W_nn, 1/W_tt; for spheres W is diagonal in the contact frame).
void compute_delassus(const Particles& p, const std::vector<Wall>& walls, ContactSet& c, WallContactSet& w);

class ContactDetection {
 public:
  explicit ContactDetection(const Domain& domain) : domain_(domain) {}

  // Pairs (and grain-wall pairs) whose surface gap is below `margin` become contacts.
  // `previous` holds last step's contacts in the current particle indexing; their impulses
  // warm-start the pairs found again.
  void detect(const Particles& p, const std::vector<Wall>& walls, double margin, const ContactSet& previous,
              const WallContactSet& previous_walls, ContactSet& out, WallContactSet& out_walls);

  // Adds the pairs (i[k], j[k]) (sorted by (i, j), i < j) that `out` lacks, with their geometry,
  // Delassus entries and warm start from `previous`, keeping `out` ordered by (i, j). Pairs of
  // two immobile grains are left out, as in detect.
  void include_pairs(const Particles& p, const std::vector<std::uint32_t>& i, const std::vector<std::uint32_t>& j,
                     const ContactSet& previous, ContactSet& out);

  // Largest overlap (positive number, 0 if none) of the pairs in the sets at the current positions.
  double max_overlap(const Particles& p, const std::vector<Wall>& walls, const ContactSet& c,
                     const WallContactSet& w) const;

  // Whether the periodic extents allow the interaction range `cutoff` (one image per pair).
  bool range_fits(double cutoff) const;

 private:
  void build_cells(const Particles& p, double cutoff);

  Domain domain_;
  int dims_[3] = {1, 1, 1};
  std::vector<std::uint32_t> cell_start_, cell_items_, cell_of_;
  std::vector<std::uint32_t> fill_;
};

}  // namespace wetcd
