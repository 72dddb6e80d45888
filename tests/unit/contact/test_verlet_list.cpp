// The Verlet list (contact/verlet_list.hpp) against the full linked-cell search
// (ContactDetection::detect) on random packings: 600 spheres, radii uniform in [0.4, 0.6],
// centres uniform in a 10 x 10 x 10 box periodic in x and y (overlaps allowed: the search does
// not care), a floor wall, margin 0.05, skin 0.3; a few grains immobile, ids shuffled, and in one
// case the last 150 grains ghosts (owned-ghost pairs only where the owned id is lower).
//
// After random displacements of every grain by less than skin/2 the filtered contacts must be the
// full search's exactly: the same pairs in the same order with bit-identical normals, gaps,
// Delassus entries and warm starts (the filter repeats the search's arithmetic), also after the
// particles are permuted in memory (the list follows by ids). The moves are large enough that
// pairs enter and leave the contact set between build and check (asserted), so the equality is
// not that of an unchanged set. A displacement above skin/2 must ask for a rebuild (covers false),
// and so must a changed set of grains.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "wetcd/contact/contact_detection.hpp"
#include "wetcd/contact/verlet_list.hpp"

using namespace wetcd;

namespace {

constexpr double kMargin = 0.05, kSkin = 0.3;

Domain box() {
  Domain d;
  d.lo = {0, 0, 0};
  d.hi = {10, 10, 10};
  d.periodic = {true, true, false};
  return d;
}

Particles random_particles(std::size_t n, std::size_t ghosts, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Particles p;
  p.resize(n);
  std::vector<std::uint64_t> ids(n);
  std::iota(ids.begin(), ids.end(), 0);
  std::shuffle(ids.begin(), ids.end(), rng);
  for (std::size_t k = 0; k < n; ++k) {
    p.id[k] = ids[k];
    p.x[k] = 10 * u(rng), p.y[k] = 10 * u(rng), p.z[k] = 0.6 + 8.8 * u(rng);
    p.radius[k] = 0.4 + 0.2 * u(rng);
    const bool fixed = k % 37 == 0;
    p.inv_mass[k] = fixed ? 0 : 1 / (4.0 / 3.0 * M_PI * std::pow(p.radius[k], 3));
    p.inv_inertia[k] = fixed ? 0 : p.inv_mass[k] / (0.4 * p.radius[k] * p.radius[k]);
  }
  p.owned = n - ghosts;
  return p;
}

std::vector<Wall> floor_wall() {
  Wall w;
  w.name = "floor";
  w.point = {0, 0, 0};
  w.normal = {0, 0, 1};
  return {w};
}

// Moves every grain by a random vector of length below `most` (wrapped on periodic axes).
void displace(Particles& p, const Domain& d, double most, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (std::size_t k = 0; k < p.size(); ++k) {
    double v[3] = {g(rng), g(rng), g(rng)};
    const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    const double s = most * u(rng) / len;
    p.x[k] = d.wrap(0, p.x[k] + s * v[0]);
    p.y[k] = d.wrap(1, p.y[k] + s * v[1]);
    p.z[k] = d.wrap(2, p.z[k] + s * v[2]);
  }
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void expect_identical(const ContactSet& a, const ContactSet& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(same_bits(a.i, b.i) && same_bits(a.j, b.j));
  EXPECT_TRUE(same_bits(a.nx, b.nx) && same_bits(a.ny, b.ny) && same_bits(a.nz, b.nz));
  EXPECT_TRUE(same_bits(a.gap, b.gap) && same_bits(a.inv_an, b.inv_an) && same_bits(a.inv_at, b.inv_at));
  EXPECT_TRUE(same_bits(a.rx, b.rx) && same_bits(a.ry, b.ry) && same_bits(a.rz, b.rz));
}

void expect_identical(const WallContactSet& a, const WallContactSet& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_TRUE(same_bits(a.particle, b.particle) && same_bits(a.wall, b.wall) && same_bits(a.gap, b.gap));
  EXPECT_TRUE(same_bits(a.rx, b.rx) && same_bits(a.inv_an, b.inv_an));
  EXPECT_TRUE(same_bits(a.nx, b.nx) && same_bits(a.nz, b.nz) && same_bits(a.vx, b.vx) && same_bits(a.lx, b.lx));
}

std::set<std::pair<std::uint64_t, std::uint64_t>> pairs_by_id(const Particles& p, const ContactSet& c) {
  std::set<std::pair<std::uint64_t, std::uint64_t>> out;
  for (std::size_t k = 0; k < c.size(); ++k) out.insert(std::minmax(p.id[c.i[k]], p.id[c.j[k]]));
  return out;
}

// Impulses unique per pair, so that a warm start taken from the wrong pair shows.
void number_impulses(ContactSet& c) {
  for (std::size_t k = 0; k < c.size(); ++k) c.rx[k] = double(k) + 1, c.ry[k] = 0.5 * double(k), c.rz[k] = -1.0;
}

// Builds at the present positions, then `rounds` times: displaces (below skin/2), optionally
// permutes the owned and the ghost grains among themselves, and checks filter == full search.
void check_rounds(Particles p, unsigned seed, bool permute) {
  const Domain d = box();
  const std::vector<Wall> walls = floor_wall();
  ContactDetection detection(d);
  VerletList verlet(d, kSkin);
  ContactSet none, previous, full, filtered;
  WallContactSet none_walls, previous_walls, full_walls, filtered_walls;
  detection.detect(p, walls, kMargin, none, none_walls, previous, previous_walls);
  number_impulses(previous);
  verlet.build(detection, p, kMargin);
  const auto at_build = pairs_by_id(p, previous);
  std::mt19937_64 rng(seed);
  std::size_t entered = 0, left = 0;
  for (int round = 0; round < 6; ++round) {
    displace(p, d, 0.5 * kSkin / 6, rng);  // six rounds: at most skin/2 in all
    if (permute) {
      std::vector<std::uint32_t> order(p.size());
      std::iota(order.begin(), order.end(), 0u);
      std::shuffle(order.begin(), order.begin() + p.owned, rng);
      std::shuffle(order.begin() + p.owned, order.end(), rng);
      p.permute(order);
      // the previous contacts in the new indexing, kept ordered by (i, j) as the code keeps them
      std::vector<std::uint32_t> new_of_old(p.size());
      for (std::uint32_t k = 0; k < order.size(); ++k) new_of_old[order[k]] = k;
      std::vector<std::size_t> idx(previous.size());
      std::iota(idx.begin(), idx.end(), 0);
      auto key = [&](std::size_t k) {
        return std::minmax(new_of_old[previous.i[k]], new_of_old[previous.j[k]]);
      };
      std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
      ContactSet moved;
      moved.resize(previous.size());
      for (std::size_t m = 0; m < idx.size(); ++m) {
        const auto [a, b] = key(idx[m]);
        moved.i[m] = a, moved.j[m] = b;
        moved.rx[m] = previous.rx[idx[m]], moved.ry[m] = previous.ry[idx[m]], moved.rz[m] = previous.rz[idx[m]];
      }
      previous = moved;
      previous_walls.clear();
    }
    ASSERT_TRUE(verlet.follow(p));
    const double moved = verlet.max_displacement(p);
    ASSERT_LE(moved, 0.5 * kSkin);
    ASSERT_TRUE(verlet.covers(kMargin, moved));
    detection.detect(p, walls, kMargin, previous, previous_walls, full, full_walls);
    verlet.detect(detection, p, walls, kMargin, previous, previous_walls, filtered, filtered_walls);
    expect_identical(full, filtered);
    expect_identical(full_walls, filtered_walls);
    const auto now = pairs_by_id(p, full);
    for (const auto& q : now) entered += !at_build.count(q);
    for (const auto& q : at_build) left += !now.count(q);
    previous = full;
    number_impulses(previous);
    previous_walls = full_walls;
  }
  EXPECT_EQ(verlet.builds(), 1u);
  EXPECT_GT(entered, 10u) << "no pair entered the contact set: the check would prove little";
  EXPECT_GT(left, 10u);
}

}  // namespace

TEST(VerletList, FilteredContactsAreTheFullSearchsOnOneRank) {
  for (unsigned seed : {1u, 2u, 3u}) check_rounds(random_particles(600, 0, seed), 100 + seed, false);
}

TEST(VerletList, FilteredContactsAreTheFullSearchsWithGhosts) {
  for (unsigned seed : {4u, 5u}) check_rounds(random_particles(600, 150, seed), 100 + seed, false);
}

TEST(VerletList, FollowsAPermutationOfTheSameGrains) {
  for (unsigned seed : {6u, 7u}) {
    check_rounds(random_particles(600, 0, seed), 100 + seed, true);
    check_rounds(random_particles(600, 150, seed), 200 + seed, true);
  }
}

TEST(VerletList, MovingMoreThanHalfTheSkinAsksForARebuild) {
  const Domain d = box();
  ContactDetection detection(d);
  VerletList verlet(d, kSkin);
  Particles p = random_particles(600, 0, 8);
  EXPECT_FALSE(verlet.follow(p));  // never built
  EXPECT_FALSE(verlet.covers(kMargin, 0.0));
  verlet.build(detection, p, kMargin);
  ASSERT_TRUE(verlet.follow(p));
  EXPECT_EQ(verlet.max_displacement(p), 0.0);
  // one grain moves along x by just under / just over half the skin
  const double x0 = p.x[5];
  p.x[5] = d.wrap(0, x0 + 0.499 * kSkin);
  ASSERT_TRUE(verlet.follow(p));
  EXPECT_NEAR(verlet.max_displacement(p), 0.499 * kSkin, 1e-12);
  EXPECT_TRUE(verlet.covers(kMargin, verlet.max_displacement(p)));
  p.x[5] = d.wrap(0, x0 + 0.501 * kSkin);
  EXPECT_NEAR(verlet.max_displacement(p), 0.501 * kSkin, 1e-12);
  EXPECT_FALSE(verlet.covers(kMargin, verlet.max_displacement(p)));
  // a larger margin (faster grains) leaves less of the skin: 2 D + margin against margin + skin
  EXPECT_FALSE(verlet.covers(kMargin + 0.1, 0.4 * kSkin));
  EXPECT_TRUE(verlet.covers(kMargin + 0.1, 0.3 * kSkin));
  // across a periodic face the displacement is the minimum image, not the jump of the wrapped coordinate
  p.x[5] = 9.99;
  verlet.build(detection, p, kMargin);
  p.x[5] = d.wrap(0, 9.99 + 0.02);
  EXPECT_NEAR(verlet.max_displacement(p), 0.02, 1e-12);
}

TEST(VerletList, AChangedSetOfGrainsAsksForARebuild) {
  const Domain d = box();
  ContactDetection detection(d);
  VerletList verlet(d, kSkin);
  Particles p = random_particles(600, 150, 9);
  verlet.build(detection, p, kMargin);
  Particles q = p;  // an owned grain and a ghost swap places: the same ids, another owned set
  std::vector<std::uint32_t> order(q.size());
  std::iota(order.begin(), order.end(), 0u);
  std::swap(order[3], order[500]);
  q.permute(order);
  EXPECT_FALSE(verlet.follow(q));
  verlet.build(detection, p, kMargin);
  Particles r = p;  // a ghost that was not there before
  r.id[590] = 100000;
  EXPECT_FALSE(verlet.follow(r));
  verlet.build(detection, p, kMargin);
  Particles s = p;  // one ghost fewer
  s.resize(599);
  EXPECT_FALSE(verlet.follow(s));
  verlet.build(detection, p, kMargin);
  EXPECT_TRUE(verlet.follow(p));
}
