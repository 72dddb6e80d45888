// Moving grains on the pore network (network_motion.hpp) and the liquid's forces on the grains
// (liquid_forces.hpp): closed forms and exact identities.
#include <gtest/gtest.h>

#include "wetcd/scene/scene.hpp"
#include <petscsys.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "wetcd/pores/imbibition.hpp"
#include "wetcd/pores/liquid_forces.hpp"
#include "wetcd/pores/network_motion.hpp"
#include "wetcd/pores/triangulation.hpp"

using namespace wetcd;
using namespace wetcd::pores;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Grains {
  std::vector<double> x, y, z, r;
};

// A slab periodic in x and y between walls at z = 0 and z = 6.
Domain slab() {
  Domain d;
  d.lo = {0, 0, 0};
  d.hi = {7, 8, 6};
  d.periodic = {true, true, false};
  return d;
}

// Random grains that do not overlap (rejection), centres within [lo, hi].
Grains random_grains(std::size_t n, Vec3 lo, Vec3 hi, double radius, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Grains g;
  const Domain d = slab();
  while (g.x.size() < n) {
    const Vec3 c{lo.x + (hi.x - lo.x) * u(rng), lo.y + (hi.y - lo.y) * u(rng), lo.z + (hi.z - lo.z) * u(rng)};
    const double r = radius * (0.8 + 0.4 * u(rng));
    bool free = c.z > r && c.z < d.hi.z - r;
    for (std::size_t k = 0; free && k < g.x.size(); ++k) {
      const double dx = d.minimum_image(0, c.x - g.x[k]), dy = d.minimum_image(1, c.y - g.y[k]), dz = c.z - g.z[k];
      free = dx * dx + dy * dy + dz * dz > (r + g.r[k]) * (r + g.r[k]);
    }
    if (!free) continue;
    g.x.push_back(c.x), g.y.push_back(c.y), g.z.push_back(c.z), g.r.push_back(r);
  }
  return g;
}

TriangulationInput slab_input(const Grains& g) {
  TriangulationInput in;
  in.x = g.x, in.y = g.y, in.z = g.z, in.radius = g.r;
  in.domain = slab();
  in.image_shell = 2.5;
  in.walls = {WallPlane{{0, 0, 0}, {0, 0, 1}}, WallPlane{{0, 0, 6}, {0, 0, -1}}};
  return in;
}

// PETSc started once and left running, as in test_pressure_system.cpp.
void ensure_petsc() {
  PetscBool up = PETSC_FALSE;
  PetscInitialized(&up);
  if (!up) {
    ASSERT_EQ(PetscInitializeNoArguments(), 0);
  }
}

ImbibitionParameters parameters() {
  ImbibitionParameters p;  // the scene's defaults (liquid.*), then this test's reservoir
  p.surface_tension = scene::default_number("liquid.surface_tension");
  p.contact_angle = scene::default_number("liquid.contact_angle");
  p.viscosity = scene::default_number("liquid.viscosity");
  p.liquid_density = scene::default_number("liquid.density");
  p.entry_top = true;  // liquid.entry_side: top
  p.drainage_lambda = scene::default_number("liquid.drainage_lambda");
  p.tolerance = scene::default_number("liquid.pressure_tolerance");
  p.substep_fill = scene::default_number("liquid.substep_fill");
  p.reservoir_pressure = -3;
  p.entry_depth = 0.4;
  return p;
}

}  // namespace

TEST(LiquidForces, PatchOfAnOctantHasTheClosedFormVectorArea) {
  // Integral of n over the octant of the unit sphere: pi/4 along each axis.
  const Vec3 s = cone_patch_vector_area({0, 0, 0}, {2, 0, 0}, {0, 3, 0}, {0, 0, 0.5});
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(s[a], kPi / 4, 1e-15);
}

TEST(LiquidForces, PatchOfANarrowConeApproachesItsSolidAngleAlongItsAxis) {
  // A thin cone about z: |S| -> solid angle, S along the axis (cos of the half-angle close to 1).
  const double e = 1e-3;
  const Vec3 a{0, 0, 0}, b{e, 0, 1}, c{-0.5 * e, 0.8660254037844386 * e, 1}, d{-0.5 * e, -0.8660254037844386 * e, 1};
  const Vec3 s = cone_patch_vector_area(a, b, c, d);
  // solid angle of the thin triangular cone = area of the triangle at unit distance (to O(e^2))
  const double area = 0.5 * norm(cross(c - b, d - b));
  EXPECT_NEAR(s.z / area, 1.0, 2e-6);
  EXPECT_NEAR(std::hypot(s.x, s.y) / area, 0.0, 1e-9);
}

TEST(LiquidForces, AnImmersedGrainFeelsNoNetPoreBodyForce) {
  // Over the cells around a grain the patches close its sphere: sum S = 0 (chapter: the pore-body
  // forces of an entirely immersed grain cancel). Every grain of a periodic slab away from the walls.
  const Grains g = random_grains(400, {0, 0, 0.05}, {7, 8, 5.95}, 0.3, 31);
  const PoreNetwork net = build_pore_network(slab_input(g));
  std::vector<Vec3> sum(g.x.size());
  std::vector<char> at_wall(g.x.size(), 0);
  for (std::size_t c = 0; c < net.cells(); ++c) {
    const auto& cv = net.cell_vertex[c];
    for (int k = 0; k < 4; ++k) {
      if (net.vertex_kind[cv[k]] == VertexKind::WallFoot) continue;
      const std::uint32_t gr = net.vertex_grain[cv[k]];
      for (int m = 0; m < 4; ++m) at_wall[gr] |= net.vertex_kind[cv[m]] == VertexKind::WallFoot;
      sum[gr] = sum[gr] + cone_patch_vector_area(net.vertex(cv[k]), net.vertex(cv[(k + 1) % 4]),
                                                 net.vertex(cv[(k + 2) % 4]), net.vertex(cv[(k + 3) % 4]));
    }
  }
  double worst = 0;
  std::size_t inner = 0;
  for (std::size_t k = 0; k < sum.size(); ++k) {
    if (at_wall[k]) continue;
    ++inner;
    worst = std::max(worst, norm(sum[k]) / (4 * kPi));
  }
  EXPECT_GT(inner, 200u);  // 255 of the 400 touch no wall
  std::printf("immersed grains: largest |sum S| / 4 pi = %.1e over %zu grains\n", worst, inner);
  EXPECT_LT(worst, 1e-12);
}

TEST(LiquidForces, MenisciOfASymmetricThroatPullItsGrainsToTheCentre) {
  // Three touching equal grains: C_i is at R towards T (the centroid), A_ij the contact points,
  // 30 degrees off; A_eff = R^2 (1 - cos 30) sin 30 = R^2 (1 - sqrt3/2) / 2 for each grain.
  const double R = 1.3, p = -2.5;
  Throat t;
  t.p = {Vec3{0, 0, 0}, Vec3{2 * R, 0, 0}, Vec3{R, std::sqrt(3.0) * R, 0}};
  t.R = {R, R, R};
  t.normal_into_gas = {0, 0, 1};
  const Vec3 T = (1.0 / 3.0) * (t.p[0] + t.p[1] + t.p[2]);
  const auto f = meniscus_grain_forces(t, T, p);
  const double expected = -p * R * R * (1 - std::sqrt(3.0) / 2) / 2;
  Vec3 total{};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(norm(f[i]) / expected, 1.0, 1e-14);
    const Vec3 e = (1.0 / norm(T - t.p[i])) * (T - t.p[i]);
    EXPECT_NEAR(dot(f[i], e) / norm(f[i]), 1.0, 1e-14);  // along e_iT, towards T (suction)
    total = total + f[i];
  }
  EXPECT_LT(norm(total) / expected, 1e-14);
}

TEST(NetworkMotion, AFreshNetworkIsDelaunayAndARigidShiftKeepsIt) {
  const Grains g = random_grains(400, {0, 0, 0.05}, {7, 8, 5.95}, 0.3, 32);
  PoreNetwork net = build_pore_network(slab_input(g));
  const DelaunayCheck fresh = check_delaunay(net, 1e-9);
  EXPECT_TRUE(fresh.holds()) << fresh.violated << " faces, " << fresh.inverted << " cells";
  EXPECT_LT(fresh.worst, 1e-9);
  // Every grain shifted by the same vector parallel to the walls: a rigid motion of the network.
  std::vector<Vec3> d(g.x.size(), Vec3{0.37, -0.21, 0});
  const PoreNetwork before = net;
  displace_vertices(net, d, {false, false, true});
  for (std::size_t v = 0; v < net.vertices(); ++v) {
    EXPECT_NEAR(net.vx[v] - before.vx[v], 0.37, 1e-14);
    EXPECT_NEAR(net.vz[v] - before.vz[v], 0.0, 0.0);
  }
  EXPECT_TRUE(check_delaunay(net, 1e-9).holds());
}

TEST(NetworkMotion, MirrorsMoveMirroredAndFeetStayOnTheWall) {
  const Grains g = random_grains(200, {0, 0, 0.05}, {7, 8, 5.95}, 0.3, 33);
  const TriangulationInput in = slab_input(g);
  PoreNetwork net = build_pore_network(in);
  std::vector<Vec3> d(g.x.size());
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.01, 0.01);
  for (Vec3& v : d) v = {u(rng), u(rng), u(rng)};
  // The network moved by displacements equals the vertices the grains' new centres give.
  std::vector<double> x = g.x, y = g.y, z = g.z;
  for (std::size_t k = 0; k < x.size(); ++k) x[k] += d[k].x, y[k] += d[k].y, z[k] += d[k].z;
  displace_vertices(net, d, {false, false, true});
  std::size_t feet = 0;
  for (std::size_t v = 0; v < net.vertices(); ++v) {
    const std::uint32_t gr = net.vertex_grain[v];
    const auto& label = net.vertex_label[v];
    const auto& foot = net.vertex_projection[v];
    const double L[3] = {7, 8, 6};
    const double c[3] = {x[gr], y[gr], z[gr]};
    for (int a = 0; a < 3; ++a) {
      double want;
      if (a < 2) want = c[a] + label[a] * L[a];                           // periodic image
      else if (foot[a] != 0) want = foot[a] < 0 ? 0.0 : 6.0;              // on the wall plane
      else if (label[a] % 2 == 0) want = c[a] + label[a] * L[a];          // even reflection
      else want = 2 * 0.0 - c[a] + (label[a] + 1) * L[a];                 // mirrored
      EXPECT_NEAR(net.vertex(std::uint32_t(v))[a], want, 1e-12) << "vertex " << v << " axis " << a;
    }
    feet += net.vertex_kind[v] == VertexKind::WallFoot;
  }
  EXPECT_GT(feet, 0u);
}

TEST(NetworkMotion, ALargeMoveBreaksDelaunayAndTheLocatorFindsEveryCentroid) {
  const Grains g = random_grains(300, {0, 0, 0.05}, {7, 8, 5.95}, 0.3, 34);
  PoreNetwork net = build_pore_network(slab_input(g));
  // A grain pushed by a third of the mean spacing breaks the Delaunay property near it.
  std::vector<Vec3> d(g.x.size());
  d[7] = {0.45, 0.3, -0.2};
  displace_vertices(net, d, {false, false, true});
  EXPECT_FALSE(check_delaunay(net, 1e-6).holds());
  // Every cell's centroid (wrapped into the box) is located in the cell itself.
  const PoreNetwork fresh = build_pore_network(slab_input(g));
  const CellLocator loc(fresh, slab());
  const Domain dom = slab();
  for (std::size_t c = 0; c < fresh.cells(); ++c) {
    Vec3 x = cell_centroid(fresh, c);
    for (int a = 0; a < 3; ++a) x[a] = dom.wrap(a, x[a]);
    ASSERT_EQ(loc.locate(x), c);
  }
}

TEST(NetworkMotion, AdoptingTheSameNetworkCarriesTheLiquidExactly) {
  // A rebuild that finds the same cells must leave every cell's state and content as it was, and
  // the liquid volume with the reservoir account unchanged.
  const Grains g = random_grains(330, {0, 0, 0.05}, {7, 8, 5.95}, 0.42, 35);
  const TriangulationInput in = slab_input(g);
  ensure_petsc();
  PressureImbibition model(build_pore_network(in), parameters(), parallel::Communicator::self());
  for (int s = 0; s < 30; ++s) model.step(0.5);
  const std::vector<PoreState> state = model.state();
  const std::vector<double> content = model.content();
  const double volume = model.liquid_volume(), inflow = model.reservoir_inflow();
  ASSERT_GT(model.saturated_pores(), 20u);
  model.adopt_network(build_pore_network(in), slab());
  std::size_t changed = 0;
  double worst = 0;
  for (std::size_t c = 0; c < state.size(); ++c) {
    changed += state[c] != model.state()[c];
    if (state[c] != PoreState::Reservoir)
      worst = std::max(worst, std::abs(content[c] - model.content()[c]) / model.network().pore_volume[c]);
  }
  EXPECT_EQ(changed, 0u);
  std::printf("same network adopted: largest content change / pore volume = %.1e\n", worst);
  EXPECT_LT(worst, 1e-15);  // five parts of 0.2: round-off only
  EXPECT_NEAR(model.liquid_volume() - model.reservoir_inflow(), volume - inflow, 1e-12 * volume);
}

TEST(NetworkMotion, ARebuildAfterMotionConservesTheLiquid) {
  // Grains jiggled until the network is no longer Delaunay; the new triangulation's liquid plus
  // the reservoir's account is the old one's to round-off.
  Grains g = random_grains(330, {0, 0, 0.05}, {7, 8, 5.95}, 0.42, 36);
  ensure_petsc();
  PressureImbibition model(build_pore_network(slab_input(g)), parameters(), parallel::Communicator::self());
  for (int s = 0; s < 30; ++s) model.step(0.5);
  const double before = model.liquid_volume() - model.reservoir_inflow();
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-0.08, 0.08);
  std::vector<Vec3> d(g.x.size());
  for (std::size_t k = 0; k < d.size(); ++k) {
    d[k] = {u(rng), u(rng), u(rng)};
    const double zn = std::clamp(g.z[k] + d[k].z, 0.4, 5.6);
    d[k].z = zn - g.z[k];
    g.x[k] = slab().wrap(0, g.x[k] + d[k].x), g.y[k] = slab().wrap(1, g.y[k] + d[k].y), g.z[k] = zn;
  }
  const DelaunayCheck check = model.move_grains(d, {false, false, true}, 1e-6);
  EXPECT_FALSE(check.holds());
  const double moved = model.liquid_volume() - model.reservoir_inflow();
  EXPECT_NEAR(moved, before, 1e-13 * model.liquid_volume());  // moving alone moves no liquid
  model.adopt_network(build_pore_network(slab_input(g)), slab());
  const double after = model.liquid_volume() - model.reservoir_inflow();
  std::printf("rebuild after random moves: |change of volume - inflow| / volume = %.1e, %llu rebuilds\n",
              std::abs(after - before) / model.liquid_volume(), (unsigned long long)model.report().rebuilds);
  EXPECT_NEAR(after, before, 1e-12 * model.liquid_volume());
  for (int s = 0; s < 5; ++s) model.step(0.5);
  EXPECT_NEAR(model.liquid_volume() - model.reservoir_inflow(), before, 1e-11 * model.liquid_volume());
}

TEST(PressureModel, APoreBeingFilledNeverGivesLiquid) {
  // A Filling cell takes liquid at its filling pressure or, where its neighbours cannot give that
  // much, passes liquid on at zero net inflow (imbibition.cpp, solve_pressures): from one step to
  // the next its content never falls, beyond the pressure solve's residual.
  const Grains g = random_grains(330, {0, 0, 0.05}, {7, 8, 5.95}, 0.42, 37);
  ensure_petsc();
  PressureImbibition model(build_pore_network(slab_input(g)), parameters(), parallel::Communicator::self());
  double worst = 0;
  std::size_t compared = 0;
  for (int s = 0; s < 60; ++s) {
    const std::vector<PoreState> state = model.state();
    const std::vector<double> content = model.content();
    model.step(0.5);
    for (std::size_t c = 0; c < state.size(); ++c) {
      if (state[c] != PoreState::Filling || model.state()[c] != PoreState::Filling) continue;
      ++compared;
      worst = std::max(worst, (content[c] - model.content()[c]) / model.network().pore_volume[c]);
    }
  }
  std::printf("%zu Filling cells compared over 60 steps: largest loss / pore volume = %.1e; filled %llu, drained %llu\n",
              compared, worst, (unsigned long long)model.report().filled, (unsigned long long)model.report().drained);
  ASSERT_GT(compared, 100u);
  EXPECT_LT(worst, 1e-9);
}
