#pragma once
// Ownership and ghost copies across ranks. Locally owned particles come first; the ghosts
// (particles of bins next to this rank's bins, owned elsewhere) follow, grouped by owner rank.
// Once per NLGS sweep the velocity changes that contacts made on ghosts are summed into their
// owners, and the owners' velocities are sent back to every ghost copy.
#include <cstdint>
#include <vector>

#include "wetcd/core/particles.hpp"
#include "wetcd/parallel/communicator.hpp"
#include "wetcd/parallel/decomposition.hpp"
#include "wetcd/parallel/records.hpp"

namespace wetcd::parallel {

class GhostLayer {
 public:
  explicit GhostLayer(const Communicator& comm) : comm_(comm) {}

  // Drops the ghosts, then sends every owned particle whose bin belongs to another rank to
  // that rank, with the contact records it holds (those keyed by its id as lower id) and its
  // wall contact records and the liquid bridges it holds. Arrivals are appended to the owned
  // particles.
  void migrate(Particles& p, const Decomposition& d, std::vector<ContactRecord>& contacts,
               std::vector<WallContactRecord>& wall_contacts, std::vector<BridgeRecord>& bridges);
  // Per-grain sums over all copies: `values` holds `width` numbers per locally relevant
  // grain; the ghosts' numbers are added to their owners' (in rank order), and every ghost
  // then gets its owner's total. Collective.
  void sum_over_copies(const Particles& p, std::vector<double>& values, std::size_t width);
  // The same with the smallest value instead of the sum.
  void min_over_copies(const Particles& p, std::vector<double>& values, std::size_t width);
  // The owners' numbers to their ghost copies (`width` per grain). Collective.
  void refresh(const Particles& p, std::vector<double>& values, std::size_t width);
  // Appends the ghost layer (collective).
  void build(Particles& p, const Decomposition& d);

  // Mass splitting (Tonge et al. 2012): a grain whose contacts are solved on n ranks gets
  // n times its inverse mass and inertia on each of them for the solve, and after each sweep
  // its copies' velocity changes are averaged. The average of the n corrections is then the
  // sum of all impulses over the true mass, and the block Gauss-Seidel stays stable where
  // plain summing would apply each approach n times. Collective; restore_masses undoes it.
  void split_masses(Particles& p, const ContactSet& c, const WallContactSet& w);
  void restore_masses(Particles& p) const;

  void remember_velocities(const Particles& p);
  // Collective: the copies' velocity changes averaged on the owners (added in rank order),
  // then the owners' velocities sent to every ghost copy.
  void reduce_and_refresh(Particles& p);

  std::uint64_t migrated() const { return migrated_; }  // particles this rank sent away
  std::uint64_t bytes_sent() const { return bytes_sent_; }
  std::uint64_t messages_sent() const { return messages_sent_; }

 private:
  struct Velocity {
    double vx, vy, vz, wx, wy, wz;
  };
  const Communicator& comm_;
  std::vector<std::vector<std::uint32_t>> send_;  // owned indices copied to each rank
  std::vector<std::size_t> ghost_first_, ghost_count_;  // ghost block of each source rank
  std::vector<std::uint32_t> copies_;          // ranks solving contacts of each local grain
  std::vector<std::uint32_t> shared_;          // owned grains with contacts solved on other ranks
  std::vector<char> is_shared_;
  std::vector<Velocity> remembered_;           // shared grains, then ghosts, at the sweep's start
  std::vector<Velocity> change_;               // per owned grain; only shared entries are used
  std::vector<Velocity> outgoing_, incoming_;  // reused every sweep
  std::vector<std::size_t> send_counts_;        // send_[r].size()
  std::vector<double> true_inv_mass_, true_inv_inertia_;
  std::uint64_t bytes_sent_ = 0, messages_sent_ = 0, migrated_ = 0;
  void count(std::size_t bytes_per_rank_total, int messages);
  void combine_over_copies(const Particles& p, std::vector<double>& values, std::size_t width, bool minimum);
  void value_counts(std::size_t width);  // ghost_values_, send_values_ for `width` numbers per grain
  std::vector<double> values_out_, values_in_;  // reused by the per-grain exchanges
  std::vector<std::size_t> ghost_values_, send_values_;
};

}  // namespace wetcd::parallel
