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

  // The pairs detect would find with `margin` (walls aside), as candidates for later steps (the
  // Verlet list, contact/verlet_list.hpp): the partners of owned particle i are
  // partner[start[i] .. start[i + 1]), ascending.
  void find_candidates(const Particles& p, double margin, std::vector<std::uint32_t>& start,
                       std::vector<std::uint32_t>& partner);

  // detect with the pairs taken from candidates (find_candidates at a larger margin, earlier
  // positions) instead of the cells: the same tests and arithmetic, the same order, so the same
  // contact set bit for bit whenever the candidates hold every pair within `margin`.
  void detect_among(const Particles& p, const std::vector<Wall>& walls, double margin,
                    const std::vector<std::uint32_t>& start, const std::vector<std::uint32_t>& partner,
                    const ContactSet& previous, const WallContactSet& previous_walls, ContactSet& out,
                    WallContactSet& out_walls);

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
  template <class Pair, class Done>
  void visit_pairs(const Particles& p, double margin, Pair&& pair, Done&& done);
  void detect_walls(const Particles& p, const std::vector<Wall>& walls, double margin,
                    const WallContactSet& previous_walls, WallContactSet& out_walls);

  Domain domain_;
  int dims_[3] = {1, 1, 1};
  std::vector<std::uint32_t> cell_start_, cell_items_, cell_of_;
  std::vector<std::uint32_t> fill_;
  WallContactSet wall_found_;            // detect_walls' work (kept: no allocation once grown)
  std::vector<std::uint32_t> wall_start_;
};

}  // namespace wetcd
