// The ghost layer across ranks (parallel::GhostLayer): ghost copies built from a hand-made
// decomposition, per-grain sums and minima over all copies (sum_over_copies, min_over_copies:
// ghosts' contributions added into their owners, the totals sent back to every copy), the
// owners' values refreshed onto the ghosts (refresh), and the velocity exchange of the contact
// solve with mass splitting (split_masses, reduce_and_refresh); the neighbour graph those
// exchanges go over (partners, traffic counters, rebuilt on a new ownership) and migration to a
// rank that is no partner.
//
// Meaningful on 2 or more ranks (CTest unit_mpi.ranks2 / ranks3 / ranks4); every test skips on one rank,
// where every exchange is a no-op. All ranks take the same skip decision, so no rank is left
// waiting in a collective.
//
// The layout, chosen so that the copies can be listed by hand: the domain [0, 3P] x [0, 1]^2
// (not periodic) in bins of edge 1, i.e. 3P bins along x; rank r owns bins 3r, 3r+1, 3r+2
// (Decomposition::adopt, no METIS). Every bin b holds two grains, ids 2b and 2b+1, at
// x = b + 0.25 and b + 0.75. A grain is copied to every rank owning a bin next to its own, so
//   ids 6r, 6r+1   (bin 3r)   are ghosts on rank r-1 (if r > 0),
//   ids 6r+2, 6r+3 (bin 3r+1) have no copy,
//   ids 6r+4, 6r+5 (bin 3r+2) are ghosts on rank r+1 (if r < P-1).
// On 2 ranks: rank 0 owns 0..5 and holds ghosts 6, 7; rank 1 owns 6..11 and holds ghosts 4, 5.
//
// Tolerance: the values are small integers and halves, whose sums and copies are exact in
// double, so every comparison is exact (EXPECT_EQ).
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cstdlib>
#include <cstdint>
#include <vector>

#include "wetcd/core/contacts.hpp"
#include "wetcd/core/domain.hpp"
#include "wetcd/core/particles.hpp"
#include "wetcd/parallel/context.hpp"

using namespace wetcd;
using namespace wetcd::parallel;

namespace {

int world_size() {
  int s = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &s);
  return s;
}

int world_rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

// The ranks holding a copy of grain `id` (owner first), from the layout above.
std::vector<int> holders(std::uint64_t id, int P) {
  const int owner = int(id / 6), slot = int(id % 6);
  std::vector<int> h{owner};
  if (slot <= 1 && owner > 0) h.push_back(owner - 1);
  if (slot >= 4 && owner < P - 1) h.push_back(owner + 1);
  return h;
}

struct Layout {
  Domain domain;
  Context ctx;
  Particles p;

  explicit Layout(int P, NeighbourGraph::Routing routing = NeighbourGraph::Routing::Neighbour)
      : domain(make_domain(P)), ctx(MPI_COMM_WORLD, domain, 1.0) {
    ctx.ghosts.set_routing(routing);
    std::vector<std::int32_t> owners(std::size_t(3 * P));
    for (int b = 0; b < 3 * P; ++b) owners[std::size_t(b)] = b / 3;
    ok = ctx.decomposition.adopt(owners);
    const int r = ctx.comm.rank();
    p.resize(6);
    p.owned = 6;
    for (std::size_t k = 0; k < 6; ++k) {
      const std::uint64_t id = 6 * std::uint64_t(r) + k;
      p.id[k] = id;
      p.x[k] = double(id / 2) + (id % 2 ? 0.75 : 0.25);
      p.y[k] = p.z[k] = 0.5;
      p.vx[k] = 0.5 * double(id), p.vy[k] = 1, p.vz[k] = -double(id);
      p.wx[k] = 0, p.wy[k] = 0, p.wz[k] = 0.25 * double(id);
      p.radius[k] = 0.2;
      p.inv_mass[k] = 1;
      p.inv_inertia[k] = 2;
      p.film[k] = double(id) + 0.5;
    }
    ctx.ghosts.build(p, ctx.decomposition);
  }
  static Domain make_domain(int P) {
    Domain d;
    d.lo = {0, 0, 0};
    d.hi = {3.0 * P, 1, 1};
    return d;
  }
  std::size_t index(std::uint64_t id) const {
    return std::size_t(std::find(p.id.begin(), p.id.end(), id) - p.id.begin());
  }
  bool ok = false;
};

}  // namespace

// The ghosts each rank receives: on rank r, ids 6r-2, 6r-1 (from r-1) then 6r+6, 6r+7 (from
// r+1), grouped by owner in rank order, with the owner's position, velocity, radius and film.
TEST(GhostLayer, BuildCopiesTheNeighbouringBins) {
  const int P = world_size();
  if (P < 2) GTEST_SKIP() << "needs mpirun -n 2 or more";
  Layout L(P);
  ASSERT_TRUE(L.ok);
  const int r = world_rank();
  std::vector<std::uint64_t> expected;
  if (r > 0) expected.insert(expected.end(), {6 * std::uint64_t(r) - 2, 6 * std::uint64_t(r) - 1});
  if (r < P - 1) expected.insert(expected.end(), {6 * std::uint64_t(r) + 6, 6 * std::uint64_t(r) + 7});
  ASSERT_EQ(L.p.size() - L.p.owned, expected.size());
  for (std::size_t g = 0; g < expected.size(); ++g) {
    const std::size_t k = L.p.owned + g;
    const std::uint64_t id = expected[g];
    EXPECT_EQ(L.p.id[k], id);
    EXPECT_EQ(L.p.x[k], double(id / 2) + (id % 2 ? 0.75 : 0.25));
    EXPECT_EQ(L.p.vx[k], 0.5 * double(id));
    EXPECT_EQ(L.p.vz[k], -double(id));
    EXPECT_EQ(L.p.wz[k], 0.25 * double(id));
    EXPECT_EQ(L.p.film[k], double(id) + 0.5);
  }
}

// Every copy contributes (100 (rank + 1) + id, 0.5 (rank + 1)); after sum_over_copies every copy
// holds the sum over the ranks holding the grain. On 2 ranks, by hand:
//   id 4 (rank 0, ghost on 1): 104 + 204 = 308 and 0.5 + 1 = 1.5, on both ranks;
//   id 7 (rank 1, ghost on 0): 107 + 207 = 314 and 1.5;  id 2 (no copy): 102 and 0.5 (rank 0);
//   id 9 (no copy): 209 and 1 (rank 1).
TEST(GhostLayer, SumOverCopiesGivesEveryCopyTheTotal) {
  const int P = world_size();
  if (P < 2) GTEST_SKIP() << "needs mpirun -n 2 or more";
  Layout L(P);
  ASSERT_TRUE(L.ok);
  const int r = world_rank();
  std::vector<double> values(2 * L.p.size());
  for (std::size_t k = 0; k < L.p.size(); ++k) {
    values[2 * k] = 100.0 * (r + 1) + double(L.p.id[k]);
    values[2 * k + 1] = 0.5 * (r + 1);
  }
  L.ctx.ghosts.sum_over_copies(L.p, values, 2);
  for (std::size_t k = 0; k < L.p.size(); ++k) {
    const std::uint64_t id = L.p.id[k];
    double total = 0, half = 0;
    for (int h : holders(id, P)) total += 100.0 * (h + 1) + double(id), half += 0.5 * (h + 1);
    EXPECT_EQ(values[2 * k], total) << "id " << id << " on rank " << r;
    EXPECT_EQ(values[2 * k + 1], half) << "id " << id << " on rank " << r;
  }
  if (P == 2) {  // the hand values above
    auto at = [&](std::uint64_t id, int c) { return values[2 * L.index(id) + std::size_t(c)]; };
    EXPECT_EQ(at(4, 0), 308.0);
    EXPECT_EQ(at(4, 1), 1.5);
    EXPECT_EQ(at(7, 0), 314.0);
    if (r == 0) {
      EXPECT_EQ(at(2, 0), 102.0);
      EXPECT_EQ(at(2, 1), 0.5);
    }
    if (r == 1) {
      EXPECT_EQ(at(9, 0), 209.0);
      EXPECT_EQ(at(9, 1), 1.0);
    }
  }
}

// min_over_copies: each copy contributes id + 10 (P - rank), so the smallest is the one of the
// highest holding rank. On 2 ranks: id 4: min(4 + 20, 4 + 10) = 14; id 7: min(27, 17) = 17.
TEST(GhostLayer, MinOverCopiesGivesEveryCopyTheSmallest) {
  const int P = world_size();
  if (P < 2) GTEST_SKIP() << "needs mpirun -n 2 or more";
  Layout L(P);
  ASSERT_TRUE(L.ok);
  const int r = world_rank();
  std::vector<double> values(L.p.size());
  for (std::size_t k = 0; k < L.p.size(); ++k) values[k] = double(L.p.id[k]) + 10.0 * (P - r);
  L.ctx.ghosts.min_over_copies(L.p, values, 1);
  for (std::size_t k = 0; k < L.p.size(); ++k) {
    const std::vector<int> h = holders(L.p.id[k], P);
    const int highest = *std::max_element(h.begin(), h.end());
    EXPECT_EQ(values[k], double(L.p.id[k]) + 10.0 * (P - highest)) << "id " << L.p.id[k];
  }
  if (P == 2) {
    EXPECT_EQ(values[L.index(4)], 14.0);
    EXPECT_EQ(values[L.index(7)], 17.0);
  }
}

// refresh: the owners' numbers (1000 + 10 id + component) reach the ghosts, whatever the ghosts
// held (-1); the owners' own numbers are left as they were.
TEST(GhostLayer, RefreshCopiesTheOwnersValues) {
  const int P = world_size();
  if (P < 2) GTEST_SKIP() << "needs mpirun -n 2 or more";
  Layout L(P);
  ASSERT_TRUE(L.ok);
  constexpr std::size_t W = 3;
  std::vector<double> values(W * L.p.size(), -1.0);
  for (std::size_t k = 0; k < L.p.owned; ++k)
    for (std::size_t c = 0; c < W; ++c) values[W * k + c] = 1000.0 + 10.0 * double(L.p.id[k]) + double(c);
  L.ctx.ghosts.refresh(L.p, values, W);
  for (std::size_t k = 0; k < L.p.size(); ++k)
    for (std::size_t c = 0; c < W; ++c)
      EXPECT_EQ(values[W * k + c], 1000.0 + 10.0 * double(L.p.id[k]) + double(c)) << "id " << L.p.id[k];
}

// The contact solve's exchange with mass splitting (Tonge et al. 2012), by hand on ranks 0 and 1
// (other ranks take part in the collectives with no contacts):
//   rank 0 solves contacts (3, 4) and (3, 7): 7 is its ghost;  rank 1 solves (4, 6): 4 is its ghost.
// Copies solving each grain: id 4: 2 (ranks 0 and 1), id 7: 1 (rank 0, not its owner), id 3, 6: 1.
// split_masses doubles the inverse mass and inertia of grain 4 on both ranks only. Then, from the
// remembered velocities, the sweep changes (by hand):
//   rank 0: grain 4 by dv = (1, 0, 0), dw = (0, 0, 0.5); its ghost 7 by dv = (0, 2, 0)
//   rank 1: its ghost 4 by dv = (3, 0, 0), dw = (0, 0, 1.5); grain 6 by dv = (0, 0, 5)
// reduce_and_refresh: grain 4 -> v0 + (1 + 3)/2 x = v0 + 2 x, w0 + (0.5 + 1.5)/2 z = w0 + 1 z
// (the average of the copies' changes); grain 7 -> v0 + 2 y (its only solving copy's change);
// grain 6 -> v0 + 5 z (solved on its owner only); and every ghost holds its owner's result.
// restore_masses brings back the true inverse masses.
TEST(GhostLayer, ReduceAndRefreshAveragesTheSolvingCopies) {
  const int P = world_size();
  if (P < 2) GTEST_SKIP() << "needs mpirun -n 2 or more";
  Layout L(P);
  ASSERT_TRUE(L.ok);
  const int r = world_rank();
  Particles& p = L.p;
  ContactSet c;
  WallContactSet w;
  auto add = [&](std::uint64_t a, std::uint64_t b) {
    const std::size_t m = c.size();
    c.resize(m + 1);
    c.i[m] = std::uint32_t(L.index(a)), c.j[m] = std::uint32_t(L.index(b));
  };
  if (r == 0) add(3, 4), add(3, 7);
  if (r == 1) add(4, 6);
  L.ctx.ghosts.split_masses(p, c, w);
  if (r == 0 || r == 1) {
    EXPECT_EQ(p.inv_mass[L.index(4)], 2.0);
    EXPECT_EQ(p.inv_inertia[L.index(4)], 4.0);
    EXPECT_EQ(p.inv_mass[L.index(r == 0 ? 3 : 6)], 1.0);
  }
  if (r == 0) {
    EXPECT_EQ(p.inv_mass[L.index(7)], 1.0);
  }
  L.ctx.ghosts.remember_velocities(p);
  if (r == 0) {
    p.vx[L.index(4)] += 1, p.wz[L.index(4)] += 0.5;
    p.vy[L.index(7)] += 2;
  }
  if (r == 1) {
    p.vx[L.index(4)] += 3, p.wz[L.index(4)] += 1.5;
    p.vz[L.index(6)] += 5;
  }
  L.ctx.ghosts.reduce_and_refresh(p);
  // the result for every local copy, from the start values 0.5 id, 1, -id, wz = 0.25 id
  for (std::size_t k = 0; k < p.size(); ++k) {
    const std::uint64_t id = p.id[k];
    double vx = 0.5 * double(id), vy = 1, vz = -double(id), wz = 0.25 * double(id);
    if (id == 4) vx += 2, wz += 1;
    if (id == 7) vy += 2;
    if (id == 6) vz += 5;
    EXPECT_EQ(p.vx[k], vx) << "id " << id << " on rank " << r;
    EXPECT_EQ(p.vy[k], vy) << "id " << id << " on rank " << r;
    EXPECT_EQ(p.vz[k], vz) << "id " << id << " on rank " << r;
    EXPECT_EQ(p.wz[k], wz) << "id " << id << " on rank " << r;
  }
  L.ctx.ghosts.restore_masses(p);
  for (std::size_t k = 0; k < p.size(); ++k) {
    EXPECT_EQ(p.inv_mass[k], 1.0);
    EXPECT_EQ(p.inv_inertia[k], 2.0);
  }
}

namespace {

// The ranks owning a bin next to (within one bin of) a bin of `rank`, found by brute force over
// the bin pairs: an independent computation of the neighbour graph's partners.
std::vector<int> adjacent_owners(const std::vector<std::int32_t>& owners, int rank) {
  std::vector<int> out;
  const int nb = int(owners.size());
  for (int b = 0; b < nb; ++b)
    for (int q = 0; q < nb; ++q)
      if (owners[std::size_t(b)] == rank && owners[std::size_t(q)] != rank && std::abs(b - q) <= 1 &&
          std::find(out.begin(), out.end(), owners[std::size_t(q)]) == out.end())
        out.push_back(owners[std::size_t(q)]);
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::int32_t> slab_owners(int P) {
  std::vector<std::int32_t> owners(std::size_t(3 * P));
  for (int b = 0; b < 3 * P; ++b) owners[std::size_t(b)] = b / 3;
  return owners;
}

}  // namespace

// The slab layout's partners: the owners of the bins next to the rank's bins (rank r - 1 and
// r + 1 where they exist), not every other rank: on 4 ranks the middle ranks have 2, the end
// ranks 1 (P - 1 = 3 under all_to_all routing).
TEST(GhostLayer, PartnersAreTheOwnersOfAdjacentBins) {
  const int P = world_size();
  if (P < 2) GTEST_SKIP() << "needs mpirun -n 2 or more";
  Layout L(P);
  ASSERT_TRUE(L.ok);
  const int r = world_rank();
  const std::vector<int> expected = adjacent_owners(slab_owners(P), r);
  EXPECT_EQ(L.ctx.ghosts.partner_ranks(), expected);
  EXPECT_EQ(L.ctx.ghosts.partners(), std::size_t((r > 0) + (r < P - 1)));
  Layout A(P, NeighbourGraph::Routing::AllToAll);
  ASSERT_TRUE(A.ok);
  EXPECT_EQ(A.ctx.ghosts.partners(), std::size_t(P - 1));
  // Both routings deliver the same ghosts in the same order.
  EXPECT_EQ(A.p.id, L.p.id);
}

// The traffic of the ghost build, counted by hand: one message of counts (an int) and one of
// records per partner; 2 grains (ParticleRecord each) to each partner. Under all_to_all the
// messages go to all P - 1 other ranks and the counts to each, the records only to the neighbours.
TEST(GhostLayer, TrafficCountersCountMessagesAndBytesPerPartner) {
  const int P = world_size();
  if (P < 2) GTEST_SKIP() << "needs mpirun -n 2 or more";
  const int r = world_rank();
  const std::uint64_t neighbours = std::uint64_t((r > 0) + (r < P - 1));
  Layout L(P);
  ASSERT_TRUE(L.ok);
  EXPECT_EQ(L.ctx.ghosts.step_traffic().messages, 2 * neighbours);
  EXPECT_EQ(L.ctx.ghosts.step_traffic().bytes, neighbours * (sizeof(int) + 2 * sizeof(ParticleRecord)));
  Layout A(P, NeighbourGraph::Routing::AllToAll);
  ASSERT_TRUE(A.ok);
  EXPECT_EQ(A.ctx.ghosts.step_traffic().messages, 2 * std::uint64_t(P - 1));
  EXPECT_EQ(A.ctx.ghosts.step_traffic().bytes,
            std::uint64_t(P - 1) * sizeof(int) + neighbours * 2 * sizeof(ParticleRecord));
  // A sweep's velocity exchange: to the partners twice (corrections, then velocities), 2 grains
  // of 6 doubles each way.
  ContactSet c;
  WallContactSet w;
  L.ctx.ghosts.split_masses(L.p, c, w);
  L.ctx.ghosts.remember_velocities(L.p);
  L.ctx.ghosts.reduce_and_refresh(L.p);
  EXPECT_EQ(L.ctx.ghosts.sweeps(), 1u);
  EXPECT_EQ(L.ctx.ghosts.sweep_traffic().messages, 2 * neighbours);
  EXPECT_EQ(L.ctx.ghosts.sweep_traffic().bytes, 2 * neighbours * 2 * 6 * sizeof(double));
}

// Migration: a grain of rank 0 moved into the last bin (rank P - 1's; no partner of rank 0 on 3
// or more ranks) still arrives, through the global fallback; a move into a partner's bin goes
// over the graph. Then a new ownership (the slabs in reverse rank order, Decomposition::adopt)
// sends every grain to its new owner over all ranks, and the next build's graph is the new one.
TEST(GhostLayer, MigrationReachesRanksThatAreNoPartners) {
  const int P = world_size();
  if (P < 2) GTEST_SKIP() << "needs mpirun -n 2 or more";
  const int r = world_rank();
  Layout L(P);
  ASSERT_TRUE(L.ok);
  std::vector<ContactRecord> contacts;
  std::vector<WallContactRecord> walls;
  std::vector<BridgeRecord> bridges;
  // The first migration under this graph: none leaves, no fallback.
  L.ctx.ghosts.migrate(L.p, L.ctx.decomposition, contacts, walls, bridges);
  EXPECT_EQ(L.ctx.ghosts.global_migrations(), 0u);
  EXPECT_EQ(L.p.owned, 6u);
  // Rank 0's grain id 0 to the far end (x = 3P - 0.5, bin 3P - 1) with a contact record it holds.
  if (r == 0) {
    L.p.x[L.index(0)] = 3.0 * P - 0.5;
    contacts.push_back({0, 1, 0.25, 0.5, 0.75});
  }
  L.ctx.ghosts.migrate(L.p, L.ctx.decomposition, contacts, walls, bridges);
  const bool far = P >= 3;  // on 2 ranks the last bin is rank 1's, a partner of rank 0
  EXPECT_EQ(L.ctx.ghosts.global_migrations(), far ? 1u : 0u);
  auto holds = [&](std::uint64_t id) { return std::find(L.p.id.begin(), L.p.id.end(), id) != L.p.id.end(); };
  EXPECT_EQ(holds(0), r == P - 1) << "rank " << r;
  EXPECT_EQ(L.p.owned, std::size_t(r == 0 ? 5 : r == P - 1 ? 7 : 6));
  EXPECT_EQ(contacts.size(), std::size_t(r == P - 1 ? 1 : 0));
  if (r == P - 1) {
    EXPECT_EQ(contacts[0].lo, 0u);
    EXPECT_EQ(contacts[0].rz, 0.75);
  }
  // New ownership: bin b to rank P - 1 - b / 3.
  std::vector<std::int32_t> reversed(std::size_t(3 * P));
  for (int b = 0; b < 3 * P; ++b) reversed[std::size_t(b)] = P - 1 - b / 3;
  ASSERT_TRUE(L.ctx.decomposition.adopt(reversed));
  const std::uint64_t before = L.ctx.ghosts.global_migrations();
  L.ctx.ghosts.migrate(L.p, L.ctx.decomposition, contacts, walls, bridges);
  EXPECT_EQ(L.ctx.ghosts.global_migrations(), before + 1);
  for (std::size_t k = 0; k < L.p.owned; ++k)
    EXPECT_EQ(L.ctx.decomposition.owner_of(L.p, k), r) << "id " << L.p.id[k];
  const std::uint64_t total = L.ctx.comm.sum(std::uint64_t(L.p.owned));
  EXPECT_EQ(total, 6u * std::uint64_t(P));
  L.ctx.ghosts.build(L.p, L.ctx.decomposition);
  EXPECT_EQ(L.ctx.ghosts.partner_ranks(), adjacent_owners(reversed, r));
}
