// Tests of the funicular liquid on moving grains (src/liquid/funicular/funicular_motion.cpp,
// docs/FUNICULAR.md "Moving grains"): the network following the grains, the carry-over of the
// liquid onto a network triangulated anew, and the liquid's forces on the grains.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "funicular_fixtures.hpp"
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
