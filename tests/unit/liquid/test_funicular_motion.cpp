// Tests of the funicular liquid on moving grains (src/liquid/funicular/funicular_motion.cpp,
// docs/FUNICULAR.md "Moving grains"): the network following the grains, the carry-over of the
// liquid onto a network triangulated anew, and the liquid's forces on the grains.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "funicular_fixtures.hpp"
#include "wetcd/liquid/funicular/funicular_model.hpp"
#include "wetcd/liquid/pendular/pendular_kernels.hpp"
#include "wetcd/liquid/young_laplace.hpp"

using namespace wetcd;
using namespace wetcd::test_funicular;

namespace {

// The trimer of three touching grains (alpha 30 deg) with bridges of filling angle 31 deg: one
// cluster (a filled throat, two menisci, three bridges).
std::unique_ptr<FunicularLiquid> wet_trimer(const Packing& p) {
  auto L = p.liquid();
  const double v = liquid::young_laplace_bridge_at_filling_angle(31 * kPi / 180, 0, kTheta).volume;
  for (auto [i, j] : {std::pair{0u, 1u}, {0u, 2u}, {1u, 2u}}) L->add_bridge(p.site(i, j), v);
  L->set_moving(true);
  L->relax();
  return L;
}

Vec3 force_on(const std::vector<double>& F, std::size_t slot) { return {F[3 * slot], F[3 * slot + 1], F[3 * slot + 2]}; }

}  // namespace

// Grains that have not moved: the network holds, and every volume and pressure stays.
TEST(FunicularMotion, NoDisplacementKeepsEveryVolumeAndPressure) {
  const Packing p = trimer(30);
  auto L = wet_trimer(p);
  ASSERT_EQ(L->clusters().size(), 1u);
  const auto before = L->clusters()[0];
  const double total = L->liquid_volume();
  const std::vector<Vec3> zero(p.x.size(), Vec3{});
  EXPECT_TRUE(L->move_grains(p.x, zero, Packing::box(), {false, false, false}, {}, 1e-6).holds());
  L->relax();
  ASSERT_EQ(L->clusters().size(), 1u);
  EXPECT_EQ(L->clusters()[0].volume, before.volume);
  // (the solve starts from the same radius; measured: identical)
  EXPECT_NEAR(L->clusters()[0].pressure, before.pressure, 1e-12 * std::abs(before.pressure));
  EXPECT_EQ(L->liquid_volume(), total);
}

// A network triangulated anew at the same positions takes every cluster with its volume.
TEST(FunicularMotion, RebuildAtTheSamePositionsCarriesTheClusterOver) {
  const Packing p = trimer(30);
  auto L = wet_trimer(p);
  const auto before = L->clusters();
  const double total = L->liquid_volume();
  L->adopt_network(p.network(), p.x, Packing::box());
  L->relax();
  const auto after = L->clusters();
  ASSERT_EQ(after.size(), before.size());
  EXPECT_EQ(after[0].morphology, funicular::Morphology::Trimer);
  EXPECT_EQ(after[0].volume, before[0].volume);
  EXPECT_NEAR(after[0].pressure, before[0].pressure, 1e-12 * std::abs(before[0].pressure));
  EXPECT_NEAR(L->liquid_volume(), total, 1e-15 * total);
  EXPECT_EQ(L->report().rebuilds, 1u);
}

// Grain 2 pulled away from the trimer: the network follows (or is rebuilt), the trimer decays,
// a bridge stretched past its rupture distance ruptures (d3) rather than being refused as at a
// set-up, and the liquid is conserved.
TEST(FunicularMotion, GrainPulledAwayDecaysTheTrimerAndConservesTheLiquid) {
  Packing p = trimer(30);
  auto L = wet_trimer(p);
  const double total = L->liquid_volume();
  const Vec3 away = 0.02 * (p.x[2] - p.x[0]);
  for (int step = 0; step < 40; ++step) {
    std::vector<Vec3> d(p.x.size(), Vec3{});
    d[2] = away;
    p.x[2] = p.x[2] + away;
    if (!L->move_grains(p.x, d, Packing::box(), {false, false, false}, {}, 1e-6).holds()) L->adopt_network(p.network(), p.x, Packing::box());
    L->relax();
    EXPECT_NEAR(L->liquid_volume(), total, 1e-14 * total) << "step " << step;
  }
  // grain 2 is 0.8 R from grains 0 and 1 now: far beyond the rupture distance of its bridges
  EXPECT_TRUE(L->clusters().empty());
  EXPECT_EQ(L->bridge_alive()[0], 1);  // 0-1 keeps its bridge
  EXPECT_EQ(L->bridge_alive()[1], 0);
  EXPECT_EQ(L->bridge_alive()[2], 0);
  EXPECT_GT(L->report().fired[funicular::kD3], 0u);
}

// A free bridge between two grains at a gap: equal and opposite forces along the centre line,
// of the magnitude the Young-Laplace solver gives (independent of the table the law
// interpolates: within the table's 5e-3, docs/YOUNG_LAPLACE.md).
TEST(FunicularMotion, FreeBridgeForceIsTheYoungLaplaceForce) {
  const Packing p{{{0, 0, 0}, {2.05, 0, 0}, {1, 0, 4}, {1, 0, -4}, {1, 4, 0}}, {1, 1, 0.1, 0.1, 0.1}};
  auto L = p.liquid();
  const double v = 0.02;
  L->add_bridge(p.site(0, 1), v);
  L->set_moving(true);
  L->relax();
  std::vector<double> F;
  EXPECT_EQ(L->grain_forces(p.x, Packing::box(), F), 0.0);  // no cluster
  const double expected = liquid::young_laplace_bridge(v, 0.05, kTheta).force;
  EXPECT_NEAR(force_on(F, 0).x, expected, 5e-3 * expected);
  EXPECT_EQ(force_on(F, 1).x, -force_on(F, 0).x);
  EXPECT_EQ(force_on(F, 0).y, 0.0);
  EXPECT_EQ(force_on(F, 0).z, 0.0);
}

// The trimer's forces: they sum to zero (a massless liquid body), are mirror-symmetric about
// the x axis (grains 1 and 2), and pull grain 0 towards the other two.
TEST(FunicularMotion, TrimerForcesSumToZeroAndFollowTheSymmetry) {
  const Packing p = trimer(30);
  auto L = wet_trimer(p);
  std::vector<double> F;
  const double imbalance = L->grain_forces(p.x, Packing::box(), F);
  Vec3 total{};
  double magnitude = 0;
  for (std::size_t g = 0; g < p.x.size(); ++g) total = total + force_on(F, g), magnitude += norm(force_on(F, g));
  EXPECT_LT(norm(total), 1e-13 * magnitude);
  EXPECT_GT(force_on(F, 0).x, 0.0);
  EXPECT_NEAR(force_on(F, 1).x, force_on(F, 2).x, 1e-12 * magnitude);
  EXPECT_NEAR(force_on(F, 1).y, -force_on(F, 2).y, 1e-12 * magnitude);
  // The two menisci of the equilateral trimer balance by symmetry: the closure takes nothing
  // back (measured 4.0e-16).
  EXPECT_LT(imbalance, 1e-14);
}

namespace {

// Grains 0 and 1 of radius 1 at `distance` on the x axis, three small grains closing the network
// (as in FreeBridgeForceIsTheYoungLaplaceForce), and the state a step would leave: the five
// grains, one contact 0-1 (within the search margin) with normal impulse `rn` along x.
Packing pair_at(double distance) { return {{{0, 0, 0}, {distance, 0, 0}, {1, 0, 4}, {1, 0, -4}, {1, 4, 0}}, {1, 1, 0.1, 0.1, 0.1}}; }

SimulationState step_state(const Packing& p, double rn) {
  SimulationState s;
  s.particles.resize(p.x.size());
  s.particles.owned = p.x.size();
  for (std::size_t k = 0; k < p.x.size(); ++k) {
    s.particles.id[k] = k;
    s.particles.x[k] = p.x[k].x, s.particles.y[k] = p.x[k].y, s.particles.z[k] = p.x[k].z;
    s.particles.radius[k] = p.r[k];
  }
  s.contacts.resize(1);
  s.contacts.i[0] = 0, s.contacts.j[0] = 1;
  s.contacts.nx[0] = 1, s.contacts.ny[0] = 0, s.contacts.nz[0] = 0;
  s.contacts.rx[0] = rn, s.contacts.ry[0] = 0, s.contacts.rz[0] = 0;
  return s;
}

FunicularMotion motion_of(const Packing& p, const SimulationState& s, const parallel::Communicator& comm) {
  FunicularMotion m(std::vector<std::uint64_t>{0, 1, 2, 3, 4});
  m.domain = Packing::box();
  m.radius = p.r;
  m.positions.gather(s.particles, comm);
  return m;
}

}  // namespace

// Two grains with film liquid and no bridge, pushed into contact (docs/FUNICULAR.md "Moving
// grains", the pendular rule of Sec. 3.2): apart and not pressed, no bridge; overlapping, exactly
// one, with the volume and the films that the pendular model's own formation (add_new_bridges)
// gives on the same grains; the liquid is conserved.
TEST(FunicularMotion, GrainsPushedIntoContactFormOneBridgeByThePendularRule) {
  const parallel::Communicator comm(MPI_COMM_SELF);
  Packing p = pair_at(2.05);
  auto L = p.liquid();
  L->set_moving(true);
  const std::vector<double> film = {0.004, 0.011, 0, 0, 0};
  L->set_film(film);
  L->relax();
  const double total = L->liquid_volume();
  scene::LiquidSpec spec;
  spec.formation_fraction = 0.6;  // below 1: the films keep a part (measured against the pendular model)
  spec.min_bridge_volume = 1e-150;
  {  // 0.05 apart, the contact found by the search but not pressed: no bridge
    SimulationState s = step_state(p, 0.0);
    FunicularMotion m = motion_of(p, s, comm);
    EXPECT_EQ(m.form_bridges(*L, s, comm, spec), 0u);
    EXPECT_TRUE(L->bridges().empty());
    EXPECT_EQ(L->film(), film);
  }
  // Grain 1 pushed to an overlap of 1e-3: the network follows, the contact touches.
  std::vector<Vec3> d(p.x.size(), Vec3{});
  d[1] = {-0.051, 0, 0};
  p.x[1] = p.x[1] + d[1];
  ASSERT_TRUE(L->move_grains(p.x, d, Packing::box(), {false, false, false}, {}, 1e-6).holds());
  SimulationState s = step_state(p, 0.0);
  FunicularMotion m = motion_of(p, s, comm);
  ASSERT_EQ(m.form_bridges(*L, s, comm, spec), 1u);
  ASSERT_EQ(L->bridges().size(), 1u);
  EXPECT_EQ(L->bridges()[0].lo, 0u);
  EXPECT_EQ(L->bridges()[0].hi, 1u);
  EXPECT_EQ(L->bridge_alive()[0], 1);
  EXPECT_EQ(L->report().formed, 1u);
  // The pendular model on the same grains and films.
  SimulationState ps = step_state(p, 0.0);
  ps.particles.film = film;
  std::vector<pendular::Pair> fresh;
  std::vector<double> per_grain;
  pendular::new_bridge_pairs(ps, Packing::box(), fresh, per_grain);
  ASSERT_EQ(fresh.size(), 1u);
  pendular::add_new_bridges(ps.particles, ps.bridges, fresh, per_grain, nullptr, spec.formation_fraction);
  EXPECT_EQ(L->bridge_volume()[0], ps.bridges.volume[0]);
  EXPECT_NEAR(ps.bridges.volume[0], 0.6 * (0.004 + 0.011), 1e-17);  // the analytic film share
  EXPECT_EQ(L->film()[0], ps.particles.film[0]);
  EXPECT_EQ(L->film()[1], ps.particles.film[1]);
  EXPECT_NEAR(L->liquid_volume(), total, 1e-14 * total);
  // A formed bridge is not formed again; the relaxation hands the rest of the films to it.
  EXPECT_EQ(m.form_bridges(*L, s, comm, spec), 0u);
  L->relax();
  EXPECT_EQ(L->film_volume(), 0.0);
  EXPECT_NEAR(L->bridge_volume()[0], total, 1e-14 * total);
  EXPECT_NEAR(L->liquid_volume(), total, 1e-14 * total);
}

// A contact pressed over the step (normal impulse > 0) forms a bridge at a small positive gap,
// as in the pendular model.
TEST(FunicularMotion, PressedContactFormsABridgeAtAGap) {
  const parallel::Communicator comm(MPI_COMM_SELF);
  const Packing p = pair_at(2.0 + 1e-7);
  auto L = p.liquid();
  L->set_moving(true);
  L->set_film({0.01, 0, 0, 0, 0});
  L->relax();
  scene::LiquidSpec spec;
  spec.formation_fraction = 1;
  spec.min_bridge_volume = 1e-150;
  SimulationState s = step_state(p, 0.0);
  FunicularMotion m = motion_of(p, s, comm);
  EXPECT_EQ(m.form_bridges(*L, s, comm, spec), 0u);  // not pressed, apart
  s.contacts.rx[0] = 1e-3;
  EXPECT_EQ(m.form_bridges(*L, s, comm, spec), 1u);
  EXPECT_EQ(L->bridge_volume()[0], 0.01);  // all of grain 0's film (one new bridge)
  EXPECT_EQ(L->film()[0], 0.0);
  // Below the formation floor nothing forms and the films keep their liquid.
  auto L2 = p.liquid();
  L2->set_moving(true);
  L2->set_film({1e-9, 0, 0, 0, 0});
  L2->relax();
  spec.min_bridge_volume = 1e-8;
  EXPECT_EQ(m.form_bridges(*L2, s, comm, spec), 0u);
  EXPECT_EQ(L2->film()[0], 1e-9);
}

// Two grains of a wet throat come into contact: the trimer 0-1-2 (alpha 30 deg) formed by the
// bridges 0-2 and 1-2 alone (i1), its edge 0-1 dry. Grain 0 carries film liquid; the new bridge
// 0-1 sorts before the others in the bridge set and joins the trimer's cluster, whose volume
// takes the film share exactly; the liquid is conserved.
TEST(FunicularMotion, NewBridgeOnAWetThroatJoinsItsCluster) {
  const parallel::Communicator comm(MPI_COMM_SELF);
  const Packing p = trimer(30);
  auto L = p.liquid();
  const double v = liquid::young_laplace_bridge_at_filling_angle(31 * kPi / 180, 0, kTheta).volume;
  L->add_bridge(p.site(0, 2), v);
  L->add_bridge(p.site(1, 2), v);
  L->set_moving(true);
  L->relax();
  ASSERT_EQ(L->clusters().size(), 1u);
  ASSERT_EQ(L->clusters()[0].morphology, funicular::Morphology::Trimer);
  ASSERT_EQ(L->clusters()[0].bridges, 2u);
  const double cluster = L->clusters()[0].volume;
  const double film0 = 0.003;
  std::vector<double> film(p.x.size(), 0.0);
  film[0] = film0;
  L->set_film(film);
  const double total = L->liquid_volume();
  SimulationState s;
  s.particles.resize(p.x.size());
  s.particles.owned = p.x.size();
  for (std::size_t k = 0; k < p.x.size(); ++k)
    s.particles.id[k] = k, s.particles.x[k] = p.x[k].x, s.particles.y[k] = p.x[k].y, s.particles.z[k] = p.x[k].z,
    s.particles.radius[k] = p.r[k];
  s.contacts.resize(1);
  s.contacts.i[0] = 0, s.contacts.j[0] = 1;
  const Vec3 n = (1 / norm(p.x[1])) * p.x[1];
  s.contacts.nx[0] = n.x, s.contacts.ny[0] = n.y, s.contacts.nz[0] = n.z;
  s.contacts.rx[0] = 1e-3 * n.x, s.contacts.ry[0] = 1e-3 * n.y, s.contacts.rz[0] = 0;  // pressed
  FunicularMotion m = motion_of(p, s, comm);
  scene::LiquidSpec spec;
  spec.formation_fraction = 1;
  spec.min_bridge_volume = 1e-150;
  ASSERT_EQ(m.form_bridges(*L, s, comm, spec), 1u);
  ASSERT_EQ(L->bridges().size(), 3u);
  EXPECT_EQ(L->bridges()[0].lo, 0u);  // ascending (lo, hi)
  EXPECT_EQ(L->bridges()[0].hi, 1u);
  EXPECT_EQ(L->bridges()[1].hi, 2u);
  ASSERT_EQ(L->clusters().size(), 1u);
  EXPECT_EQ(L->clusters()[0].bridges, 3u);
  EXPECT_EQ(L->bridge_cluster(), (std::vector<std::int32_t>{0, 0, 0}));
  EXPECT_EQ(L->clusters()[0].volume, film0 + cluster);
  EXPECT_EQ(L->film_volume(), 0.0);
  EXPECT_NEAR(L->liquid_volume(), total, 1e-14 * total);
  L->relax();
  EXPECT_NEAR(L->liquid_volume(), total, 1e-14 * total);
}

// d3 where no bridge of the table spans the gap (issue 13): grain 2 of the trimer turned about
// grain 0 (their contact kept) in one step until its gap to grain 1 lies just beyond or just
// inside g* = rupture_gap(V_table), the largest gap any bridge of the table spans. Beyond it the
// smallest stable bridge is infinite: the cluster holds that bridge at no volume and d3 ruptures
// it (the chapter's Sec. 3.3: a cluster's bridges are the stable ones at its pressure, and none
// spans the gap), conserving the liquid; no bridge volume or table lookup is non-finite.
TEST(FunicularMotion, BridgeBeyondEveryStableSpanRupturesInItsCluster) {
  const double g_star = table_law()->rupture_gap(table_law()->table_volume_limit(1), 1);
  for (double f : {1 + 1e-3, 1 - 1e-3}) {
    Packing p = trimer(30);
    auto L = wet_trimer(p);
    ASSERT_EQ(L->clusters().size(), 1u);
    ASSERT_EQ(L->clusters()[0].bridges, 3u);
    const double total = L->liquid_volume();
    const auto fired = L->report().fired;
    // grain 2 at angle 30 deg - Theta, with 4 sin(Theta / 2) = 2 + g: its gap to grain 1 is g
    const double theta = 2 * std::asin((2 + f * g_star) / 4), a = 30 * kPi / 180 - theta;
    std::vector<Vec3> d(p.x.size(), Vec3{});
    const Vec3 to{2 * std::cos(a), 2 * std::sin(a), 0};
    d[2] = to - p.x[2];
    p.x[2] = to;
    ASSERT_NEAR(p.gap(1, 2), f * g_star, 1e-12);
    ASSERT_NEAR(p.gap(0, 2), 0, 1e-12);
    ASSERT_NO_THROW({
      if (!L->move_grains(p.x, d, Packing::box(), {false, false, false}, {}, 1e-6).holds())
        L->adopt_network(p.network(), p.x, Packing::box());
    }) << f;
    // The cluster's bridges at its pressure, before any criterion: finite, and the table lookups
    // of the source stage (each bridge's surface) succeed.
    for (double v : L->bridge_volume()) EXPECT_TRUE(std::isfinite(v)) << f;
    ASSERT_NO_THROW(L->condense(0.0)) << f;
    ASSERT_NO_THROW(L->relax()) << f;
    for (double v : L->bridge_volume()) EXPECT_TRUE(std::isfinite(v)) << f;
    EXPECT_NEAR(L->liquid_volume(), total, 1e-14 * total) << f;
    // Beyond g* d3 ruptures the bridge 1-2 (after d1 has drained the opened throat: the trimer
    // decays); just inside, the bridge 1-2 stays, a free bridge that spans its gap.
    const std::uint64_t d3 = L->report().fired[funicular::kD3] - fired[funicular::kD3];
    EXPECT_EQ(L->bridge_alive()[2], f > 1 ? 0 : 1) << f;
    EXPECT_EQ(d3, f > 1 ? 1u : 0u) << f;
    EXPECT_EQ(L->bridge_alive()[0], 1) << f;
    EXPECT_EQ(L->bridge_alive()[1], 1) << f;
  }
}
