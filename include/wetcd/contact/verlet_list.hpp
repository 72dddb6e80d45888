#pragma once
// A Verlet list: the pairs within the search margin plus a skin, found by linked cells at one
// step (build) and filtered at the following steps (detect), until a grain may have moved far
// enough to bring a pair the list lacks within the margin. A pair's distance changes by at most
// the sum of its two grains' displacements, so the candidates of a build at margin m_b hold every
// pair within margin m as long as m + 2 D <= m_b + skin, D the largest displacement of any grain
// since the build (with a constant margin: D <= skin / 2). The filter repeats detect's tests and
// arithmetic in detect's order, so the contacts are the full search's bit for bit.
//
// The list is kept in local indices. A step whose particles are a permutation of the same owned
// and ghost grains (the curve order changed) is followed by remapping; a changed set (migration,
// a ghost that came or went) asks for a rebuild. No MPI here: the caller agrees on the largest
// displacement and the rebuild across ranks.
#include <cstdint>
#include <utility>
#include <vector>

#include "wetcd/contact/contact_detection.hpp"

namespace wetcd {

class VerletList {
 public:
  // skin: an absolute length > 0.
  VerletList(const Domain& domain, double skin);

  double skin() const { return skin_; }
  bool built() const { return built_; }
  std::uint64_t builds() const { return builds_; }
  // Forgets the list (the next step rebuilds).
  void clear() { built_ = false; }

  // Candidates within margin + skin of the present positions, which become the reference.
  void build(ContactDetection& detection, const Particles& p, double margin);

  // Follows the particles into their present local order. False (and the list forgotten) when
  // there is no list or the owned or ghost grains are not the build's: a rebuild is due.
  bool follow(const Particles& p);

  // Largest displacement of a local grain since the build (minimum image); after follow.
  double max_displacement(const Particles& p) const;

  // Whether the candidates hold every pair within `margin` when no grain moved more than
  // `displacement` since the build (the largest over all ranks).
  bool covers(double margin, double displacement) const {
    return built_ && margin + 2 * displacement <= range_ - slack_;
  }

  // This step's contacts from the candidates (ContactDetection::detect_among).
  void detect(ContactDetection& detection, const Particles& p, const std::vector<Wall>& walls, double margin,
              const ContactSet& previous, const WallContactSet& previous_walls, ContactSet& out,
              WallContactSet& out_walls) const {
    detection.detect_among(p, walls, margin, start_, partner_, previous, previous_walls, out, out_walls);
  }

  // The candidates (partners of owned particle i: partner[start[i] .. start[i + 1]), ascending).
  const std::vector<std::uint32_t>& start() const { return start_; }
  const std::vector<std::uint32_t>& partner() const { return partner_; }

 private:
  Domain domain_;
  double skin_, slack_;
  double range_ = 0;  // margin of the build + skin
  bool built_ = false;
  std::uint64_t builds_ = 0;
  std::size_t owned_ = 0;
  std::vector<std::uint32_t> start_, partner_;
  std::vector<double> ref_x_, ref_y_, ref_z_;  // positions at the build, present local order
  std::vector<std::uint64_t> ids_;              // ids in the present local order
  // work arrays of follow (kept, so that following a permutation allocates nothing)
  std::vector<std::uint32_t> slot_, new_of_old_, fill_, start_tmp_, partner_tmp_;
  std::vector<double> tmp_;
};

}  // namespace wetcd
