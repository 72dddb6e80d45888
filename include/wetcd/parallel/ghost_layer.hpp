#pragma once
// Ownership and ghost copies across ranks. Locally owned particles come first; the ghosts
// (particles of bins next to this rank's bins, owned elsewhere) follow, grouped by owner rank.
// Once per NLGS sweep the velocity changes that contacts made on ghosts are summed into their
// owners, and the owners' velocities are sent back to every ghost copy. Every exchange goes to
// the partners of the neighbour graph only (the owners of bins next to this rank's bins); a
// migration goes over all ranks only after a repartition or when a grain left for a rank that is
// no partner.
#include <cstdint>
#include <vector>

#include "wetcd/core/particles.hpp"
#include "wetcd/parallel/communicator.hpp"
#include "wetcd/parallel/decomposition.hpp"
#include "wetcd/parallel/neighbour_graph.hpp"
#include "wetcd/parallel/records.hpp"

namespace wetcd::parallel {

class GhostLayer {
 public:
  explicit GhostLayer(const Communicator& comm) : comm_(comm), graph_(comm) {}
  // Before the first build: all_to_all routes every exchange over all ranks (the reference).
  void set_routing(NeighbourGraph::Routing r) { graph_.set_routing(r); }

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
  // What this rank sent: `sweep` the velocity exchanges of the contact solve (sweeps() of them:
  // one after the warm start and one per sweep), `step` all others (migration, ghost build, mass
  // splitting, per-grain values).
  const Traffic& sweep_traffic() const { return sweep_; }
  const Traffic& step_traffic() const { return step_; }
  std::uint64_t sweeps() const { return sweeps_; }
  std::uint64_t bytes_sent() const { return sweep_.bytes + step_.bytes; }
  std::uint64_t messages_sent() const { return sweep_.messages + step_.messages; }
  // Partners of the present neighbour graph, and migrations that went over all ranks.
  std::size_t partners() const { return graph_.size(); }
  const std::vector<int>& partner_ranks() const { return graph_.partners(); }
  std::uint64_t global_migrations() const { return global_migrations_; }

 private:
  struct Velocity {
    double vx, vy, vz, wx, wy, wz;
  };
  const Communicator& comm_;
  NeighbourGraph graph_;
  // Indexed by partner slot (graph_.partners()), not by rank.
  std::vector<std::vector<std::uint32_t>> send_;  // owned indices copied to each partner
  std::vector<std::size_t> ghost_first_, ghost_count_;  // ghost block of each partner
  std::vector<std::uint32_t> copies_;          // ranks solving contacts of each local grain
  std::vector<std::uint32_t> shared_;          // owned grains with contacts solved on other ranks
  std::vector<char> is_shared_;
  std::vector<Velocity> remembered_;           // shared grains, then ghosts, at the sweep's start
  std::vector<Velocity> change_;               // per owned grain; only shared entries are used
  std::vector<Velocity> outgoing_, incoming_;  // reused every sweep
  std::vector<std::size_t> send_counts_;        // send_[s].size()
  std::vector<double> true_inv_mass_, true_inv_inertia_;
  std::vector<std::uint32_t> flags_out_, flags_in_;  // mass splitting's per-grain counts
  Traffic sweep_, step_;
  std::uint64_t sweeps_ = 0, migrated_ = 0, global_migrations_ = 0;
  void combine_over_copies(const Particles& p, std::vector<double>& values, std::size_t width, bool minimum);
  void value_counts(std::size_t width);  // ghost_values_, send_values_ for `width` numbers per grain
  std::vector<double> values_out_, values_in_;  // reused by the per-grain exchanges
  std::vector<std::size_t> ghost_values_, send_values_;
};

}  // namespace wetcd::parallel
