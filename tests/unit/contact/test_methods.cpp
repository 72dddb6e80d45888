// The contact solve's methods (solver.method nlgs, nncg, apgd; nlgs over-relaxed; cold start)
// on small hand-built problems with known answers. Every method iterates on the same local
// solve's bounds, so each must reach the static solution of the problem and NLGS's own.
//
// Problems (dt = 0.01, g = 1 along -z, so the weight's impulse over a step is m g dt):
//  * a column of N = 8 equal grains (m = 1, R = 0.5) standing on a floor, just touching, at
//    rest: the static solution holds every grain at rest, contact k (from the floor) carries the
//    weight of the N - k grains above it: r_n = (N - k) m g dt, and the floor gets N m g dt;
//  * a grain without rotation (inv_inertia = 0, a block) on a slope of angle a, mu = 0.3
//    (friction angle 16.7 deg): at a = 10 deg it sticks (r = m g dt e_z, the grain stays at
//    rest); at a = 30 deg it slides: r_n = m g dt cos a, |r_t| = mu r_n, and its end velocity
//    is g dt (sin a - mu cos a) down the slope;
//  * the column again with rotation and a lateral kick on its top grain, friction on: no
//    closed form, the methods are compared with NLGS's converged answer.
//
// Tolerances: the solves run to a constraint violation of 1e-13 (a length per step over R:
// dt |velocity error| / R), i.e. a velocity error of 5e-12 and an impulse error of the same
// order times the grains' masses (1); kAnswer = 1e-9 on impulses of order 1e-2 to 1e-1 and
// velocities of order 1e-2 leaves room for that and for the rounding of 8 grains' sums, while a
// wrong bound, sign or missed contact is off by 1e-3 or more.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "wetcd/contact/contact_detection.hpp"
#include "wetcd/contact/nlgs_solver.hpp"

using namespace wetcd;

namespace {

constexpr double kDt = 0.01, kG = 1, kR = 0.5, kMu = 0.3;
constexpr double kViolation = 1e-13, kAnswer = 1e-9;
constexpr int kColumn = 8;

struct Problem {
  Particles p;
  ContactSet c;
  WallContactSet w;
  std::vector<Wall> walls;
};

struct Variant {
  std::string name;
  SolverMethod method;
  double relaxation;
  bool warm_start;
};

const std::vector<Variant> kVariants = {
    {"nlgs", SolverMethod::Nlgs, 1.0, true},       {"nlgs_sor1.3", SolverMethod::Nlgs, 1.3, true},
    {"nlgs_sor0.7", SolverMethod::Nlgs, 0.7, true}, {"nncg", SolverMethod::Nncg, 1.0, true},
    {"nncg_sor1.3", SolverMethod::Nncg, 1.3, true}, {"apgd", SolverMethod::Apgd, 1.0, true},
    {"nlgs_cold", SolverMethod::Nlgs, 1.0, false}, {"apgd_cold", SolverMethod::Apgd, 1.0, false},
};

NlgsParameters params(const Variant& v) {
  NlgsParameters prm;
  prm.dt = kDt;
  prm.friction = kMu;
  prm.tolerance = 1e-5;
  prm.max_iterations = 20000;
  prm.seed = 7;
  prm.block_size = 2;  // several blocks: the shuffled order matters
  prm.criterion = StopCriterion::Violation;
  prm.violation_tolerance = kViolation;
  prm.check_every = 1;
  prm.method = v.method;
  prm.relaxation = v.relaxation;
  prm.warm_start = v.warm_start;
  return prm;
}

void set_grain(Particles& p, int k, Vec3 x, Vec3 v, bool rotating) {
  p.id[k] = std::uint64_t(k);
  p.x[k] = x.x, p.y[k] = x.y, p.z[k] = x.z;
  p.vx[k] = v.x, p.vy[k] = v.y, p.vz[k] = v.z;
  p.wx[k] = p.wy[k] = p.wz[k] = 0;
  p.radius[k] = kR;
  p.inv_mass[k] = 1;
  p.inv_inertia[k] = rotating ? 1 / (0.4 * kR * kR) : 0;
  p.film[k] = 0;
}

Wall plane(Vec3 normal) {
  Wall w;
  w.name = "floor";
  w.point = {0, 0, 0};
  w.normal = normal;
  w.friction = kMu;
  return w;
}

// The column at rest after the prediction v* = -g dt e_z; a start impulse `warm` per contact
// (a wrong warm start the solve must undo). kick: the top grain's free velocity along x.
Problem column(bool rotating, double kick, double warm) {
  Problem s;
  s.walls.push_back(plane({0, 0, 1}));
  s.p.resize(kColumn);
  s.p.owned = kColumn;
  for (int k = 0; k < kColumn; ++k)
    set_grain(s.p, k, {0, 0, kR + 2 * kR * k}, {k == kColumn - 1 ? kick : 0.0, 0, -kG * kDt}, rotating);
  s.c.resize(kColumn - 1);
  for (int k = 0; k + 1 < kColumn; ++k) {
    s.c.i[k] = std::uint32_t(k), s.c.j[k] = std::uint32_t(k + 1);
    s.c.nx[k] = 0, s.c.ny[k] = 0, s.c.nz[k] = 1;
    s.c.gap[k] = 0;
    s.c.rx[k] = s.c.ry[k] = 0, s.c.rz[k] = warm;
    s.c.cohesion[k] = 0;
  }
  s.w.resize(1);
  s.w.wall[0] = 0, s.w.particle[0] = 0;
  // (the contact carries its normal: a plane copies its own, contact/wall_shapes.hpp)
  s.w.nx[0] = s.walls[0].normal.x, s.w.ny[0] = s.walls[0].normal.y, s.w.nz[0] = s.walls[0].normal.z;
  s.w.gap[0] = 0;
  s.w.rx[0] = s.w.ry[0] = 0, s.w.rz[0] = warm;
  compute_delassus(s.p, s.walls, s.c, s.w);
  return s;
}

// One block on a slope of angle a (its normal tilted towards +x), touching, at rest.
Problem slope(double a) {
  Problem s;
  const Vec3 n{std::sin(a), 0, std::cos(a)};
  s.walls.push_back(plane(n));
  s.p.resize(1);
  s.p.owned = 1;
  set_grain(s.p, 0, kR * n, {0, 0, -kG * kDt}, false);
  s.w.resize(1);
  s.w.wall[0] = 0, s.w.particle[0] = 0;
  // (the contact carries its normal: a plane copies its own, contact/wall_shapes.hpp)
  s.w.nx[0] = s.walls[0].normal.x, s.w.ny[0] = s.walls[0].normal.y, s.w.nz[0] = s.walls[0].normal.z;
  s.w.gap[0] = 0;
  s.w.rx[0] = s.w.ry[0] = s.w.rz[0] = 0;
  compute_delassus(s.p, s.walls, s.c, s.w);
  return s;
}

NlgsReport solve(Problem& s, const Variant& v) {
  NlgsSolver solver;
  return solver.solve(s.p, s.walls, s.c, s.w, params(v), 3);
}

}  // namespace

TEST(SolverMethods, ColumnFloorCarriesTheWeight) {
  for (const Variant& v : kVariants) {
    SCOPED_TRACE(v.name);
    Problem s = column(true, 0.0, 0.5 * kG * kDt);
    const NlgsReport rep = solve(s, v);
    EXPECT_TRUE(rep.converged) << rep.iterations << " sweeps, violation " << rep.violation.largest();
    EXPECT_LE(rep.violation.largest(), kViolation);
    EXPECT_NEAR(-s.walls[0].force.z, kColumn * kG, kAnswer / kDt);  // the force: impulse / dt
    EXPECT_NEAR(s.w.rz[0], kColumn * kG * kDt, kAnswer);
    for (int k = 0; k + 1 < kColumn; ++k) EXPECT_NEAR(s.c.rz[k], (kColumn - 1 - k) * kG * kDt, kAnswer) << k;
    for (int k = 0; k < kColumn; ++k) {
      EXPECT_NEAR(s.p.vz[k], 0, kAnswer) << k;
      EXPECT_NEAR(s.p.vx[k], 0, kAnswer) << k;
    }
  }
}

TEST(SolverMethods, BlockSticksBelowTheFrictionAngle) {
  const double a = 10 * M_PI / 180;  // tan a = 0.176 < mu
  for (const Variant& v : kVariants) {
    SCOPED_TRACE(v.name);
    Problem s = slope(a);
    const NlgsReport rep = solve(s, v);
    EXPECT_TRUE(rep.converged);
    EXPECT_NEAR(s.w.rx[0], 0, kAnswer);
    EXPECT_NEAR(s.w.rz[0], kG * kDt, kAnswer);
    EXPECT_NEAR(s.p.vx[0], 0, kAnswer);
    EXPECT_NEAR(s.p.vz[0], 0, kAnswer);
  }
}

TEST(SolverMethods, BlockSlidesAboveTheFrictionAngle) {
  const double a = 30 * M_PI / 180;  // tan a = 0.577 > mu
  const Vec3 n{std::sin(a), 0, std::cos(a)}, down{std::cos(a), 0, -std::sin(a)};  // down the slope (+x side)
  const double rn = kG * kDt * std::cos(a), speed = kG * kDt * (std::sin(a) - kMu * std::cos(a));
  for (const Variant& v : kVariants) {
    SCOPED_TRACE(v.name);
    Problem s = slope(a);
    const NlgsReport rep = solve(s, v);
    EXPECT_TRUE(rep.converged);
    const Vec3 r{s.w.rx[0], s.w.ry[0], s.w.rz[0]};
    EXPECT_NEAR(dot(r, n), rn, kAnswer);
    EXPECT_NEAR(dot(r, down), -kMu * rn, kAnswer);  // friction up the slope, on the cone
    const Vec3 vel{s.p.vx[0], s.p.vy[0], s.p.vz[0]};
    EXPECT_NEAR(dot(vel, n), 0, kAnswer);
    EXPECT_NEAR(dot(vel, down), speed, kAnswer);
  }
}

TEST(SolverMethods, KickedColumnAgreesWithNlgs) {
  // friction engaged along the column by a kick of the top grain; reference: NLGS
  Problem ref = column(true, 0.02, 0.0);
  ASSERT_TRUE(solve(ref, kVariants[0]).converged);
  double largest_rx = 0;
  for (int k = 0; k + 1 < kColumn; ++k) largest_rx = std::max(largest_rx, std::abs(ref.c.rx[k]));
  ASSERT_GT(largest_rx, 1e-4);  // the kick does load friction
  for (const Variant& v : kVariants) {
    SCOPED_TRACE(v.name);
    Problem s = column(true, 0.02, 0.0);
    EXPECT_TRUE(solve(s, v).converged);
    for (int k = 0; k + 1 < kColumn; ++k) {
      EXPECT_NEAR(s.c.rx[k], ref.c.rx[k], kAnswer) << k;
      EXPECT_NEAR(s.c.rz[k], ref.c.rz[k], kAnswer) << k;
    }
    for (int k = 0; k < kColumn; ++k) EXPECT_NEAR(s.p.vx[k], ref.p.vx[k], kAnswer) << k;
  }
}

TEST(SolverMethods, CohesionBoundHoldsAndLimits) {
  // Two grains pulled apart (j at +0.1 along n) with a bridge of cohesive impulse 0.02: the pair
  // separates only if the pull beats the bond. m = 1 each: W_nn = 2, so holding it together
  // needs r_n = -0.1 / 2 = -0.05; with cohesion 0.02 it gets exactly -0.02 and opens at
  // 0.1 - 2 * 0.02 = 0.06; with cohesion 0.08 it holds at -0.05 (velocities equal).
  for (const Variant& v : kVariants) {
    SCOPED_TRACE(v.name);
    for (const double coh : {0.02, 0.08}) {
      Problem s;
      s.p.resize(2);
      s.p.owned = 2;
      set_grain(s.p, 0, {0, 0, 0}, {0, 0, 0}, true);
      set_grain(s.p, 1, {2 * kR, 0, 0}, {0.1, 0, 0}, true);
      s.c.resize(1);
      s.c.i[0] = 0, s.c.j[0] = 1;
      s.c.nx[0] = 1, s.c.ny[0] = 0, s.c.nz[0] = 0;
      s.c.gap[0] = 0;
      s.c.rx[0] = s.c.ry[0] = s.c.rz[0] = 0;
      s.c.cohesion[0] = coh;
      compute_delassus(s.p, s.walls, s.c, s.w);
      EXPECT_TRUE(solve(s, v).converged);
      const double rn = coh < 0.05 ? -coh : -0.05;
      EXPECT_NEAR(s.c.rx[0], rn, kAnswer);
      EXPECT_NEAR(s.p.vx[1] - s.p.vx[0], 0.1 + 2 * rn, kAnswer);
    }
  }
}
