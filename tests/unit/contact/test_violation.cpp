// The constraint violation of an NLGS iterate (NlgsSolver::violation, the measure behind
// solver.criterion: violation and the series column constraint_violation) on hand-built
// contacts with known answers. Per contact it is dt |W (r' - r)| / R_min, with r' the exact local
// solution at the present velocities: the normal part is the end-of-step normal velocity's
// shortfall below -gap/dt (or, for a contact that opens while it carries a force, the smaller of
// the opening and W_nn (r_n + cohesion)); the friction part the slip Coulomb forbids.
//
// Two grains as in test_local_solve.cpp: i (m = 2, R = 0.5) at the origin, j (m = 3, R = 1) on
// the +x side, n = +x, dt = 0.01, solid spheres:
//   W_nn = 1/2 + 1/3 = 5/6 (1/W_nn = 6/5), W_tt = 35/12 (1/W_tt = 12/35), R_min = 0.5,
//   so a velocity error e reads dt e / R_min = 0.02 e.
// The impulses are set after begin() (so they are not applied to the velocities): the measure
// reads the velocities and impulses as they stand, whatever produced them.
//
// Tolerance kTight = 1e-14: each expected value is a few operations on numbers of order 1; a
// wrong scale (dt, R_min, W) or branch changes it at the 1e-2 level or more.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "wetcd/contact/contact_detection.hpp"
#include "wetcd/contact/nlgs_solver.hpp"

using namespace wetcd;

namespace {

constexpr double kTight = 1e-14;
constexpr double kMi = 2, kRi = 0.5, kMj = 3, kRj = 1, kDt = 0.01;
constexpr double kScale = kDt / kRi;  // dt / R_min

struct Problem {
  Particles p;
  ContactSet c;
  WallContactSet w;
  std::vector<Wall> walls;
  NlgsSolver solver;
};

NlgsParameters params(double mu) {
  NlgsParameters prm;
  prm.dt = kDt;
  prm.friction = mu;
  prm.tolerance = 1e-5;
  prm.max_iterations = 100;
  prm.seed = 1;
  prm.block_size = 128;
  return prm;
}

void set_grain(Particles& p, int k, double m, double r, Vec3 x, Vec3 v) {
  p.id[k] = std::uint64_t(k);
  p.x[k] = x.x, p.y[k] = x.y, p.z[k] = x.z;
  p.vx[k] = v.x, p.vy[k] = v.y, p.vz[k] = v.z;
  p.wx[k] = p.wy[k] = p.wz[k] = 0;
  p.radius[k] = r;
  p.inv_mass[k] = 1 / m;
  p.inv_inertia[k] = 1 / (0.4 * m * r * r);
  p.film[k] = 0;
}

// Grain j moves at vj, grain i rests; the contact has gap `gap`, impulse r (set after begin).
void make_pair(Problem& s, double gap, Vec3 vj, Vec3 r, double cohesion = 0) {
  s.p.resize(2);
  s.p.owned = 2;
  set_grain(s.p, 0, kMi, kRi, {0, 0, 0}, {0, 0, 0});
  set_grain(s.p, 1, kMj, kRj, {kRi + kRj + gap, 0, 0}, vj);
  s.c.resize(1);
  s.c.i[0] = 0, s.c.j[0] = 1;
  s.c.nx[0] = 1, s.c.ny[0] = 0, s.c.nz[0] = 0;
  s.c.gap[0] = gap;
  s.c.rx[0] = s.c.ry[0] = s.c.rz[0] = 0;
  s.c.cohesion[0] = cohesion;
  compute_delassus(s.p, s.walls, s.c, s.w);
  s.solver.begin(s.p, s.walls, s.c, s.w);
  s.c.rx[0] = r.x, s.c.ry[0] = r.y, s.c.rz[0] = r.z;
}

}  // namespace

// j approaches at 1 with gap 0.001 (gap/dt = 0.1): u_n + gap/dt = -0.9, the step would overlap by
// 0.009 = 0.018 R_min. No impulse, no slip: no friction error. One sweep (the exact local solve
// of the only contact) removes it to round-off.
TEST(Violation, InterpenetrationOfAnApproachingPair) {
  Problem s;
  make_pair(s, 0.001, {-1, 0, 0}, {0, 0, 0});
  const NlgsParameters prm = params(0.3);
  Violation v = s.solver.violation(s.p, s.walls, s.c, s.w, prm);
  EXPECT_NEAR(v.normal, kScale * 0.9, kTight);
  EXPECT_EQ(v.friction, 0.0);
  EXPECT_NEAR(v.largest(), 0.018, kTight);
  s.solver.sweep(s.p, s.walls, s.c, s.w, prm, 0, 1);
  v = s.solver.violation(s.p, s.walls, s.c, s.w, prm);
  EXPECT_LT(v.normal, kTight);
  EXPECT_LT(v.friction, kTight);
}

// A contact that opens (u_n = 2 at gap 0) while it carries r_n = 0.6: the local solve would drop
// the impulse, changing u_n by W_nn r_n = 0.5 < 2, so the error is 0.5 (0.01). Opening at 0.2
// instead, the error is the opening itself, 0.2 (0.004). Without force, an opening is no error.
TEST(Violation, ForceOnAnOpeningContact) {
  const NlgsParameters prm = params(0.3);
  {
    Problem s;
    make_pair(s, 0, {2, 0, 0}, {0.6, 0, 0});
    const Violation v = s.solver.violation(s.p, s.walls, s.c, s.w, prm);
    EXPECT_NEAR(v.normal, kScale * 0.5, kTight);
    EXPECT_EQ(v.friction, 0.0);
  }
  {
    Problem s;
    make_pair(s, 0, {0.2, 0, 0}, {0.6, 0, 0});
    EXPECT_NEAR(s.solver.violation(s.p, s.walls, s.c, s.w, prm).normal, kScale * 0.2, kTight);
  }
  {
    Problem s;
    make_pair(s, 0, {2, 0, 0}, {0, 0, 0});
    const Violation v = s.solver.violation(s.p, s.walls, s.c, s.w, prm);
    EXPECT_EQ(v.normal, 0.0);
    EXPECT_EQ(v.friction, 0.0);
  }
}

// A closed contact (gap 0, u_n = 0) with r_n = 1 whose points slip at 0.3 along y: with mu = 0.5
// the sticking trial |r_t| = 0.3 * 12/35 = 0.103 lies inside the disc (0.5), so the contact
// should stick: the error is the slip 0.3 (0.006), and the normal part is 0.
TEST(Violation, SlipOfAStickingContact) {
  Problem s;
  make_pair(s, 0, {0, 0.3, 0}, {1, 0, 0});
  const Violation v = s.solver.violation(s.p, s.walls, s.c, s.w, params(0.5));
  EXPECT_EQ(v.normal, 0.0);
  EXPECT_NEAR(v.friction, kScale * 0.3, kTight);
}

// The same slip against a tangential impulse on the cone but along +z (|r_t| = mu r_n = 0.5):
// Coulomb's impulse is not violated (|r_t| - mu r_n = 0), yet it points the wrong way. The local
// solve projects the trial t = (0, -0.3 * 12/35, 0.5) onto the disc of radius 0.5; the error is
// W_tt |r'_t - r_t| = (35/12) |0.5 t/|t| - (0, 0, 0.5)|.
TEST(Violation, MisalignedSlidingContact) {
  Problem s;
  make_pair(s, 0, {0, 0.3, 0}, {1, 0, 0.5});
  const Violation v = s.solver.violation(s.p, s.walls, s.c, s.w, params(0.5));
  const double ty = -0.3 * 12.0 / 35.0, tz = 0.5, t = std::hypot(ty, tz);
  const double dy = 0.5 * ty / t, dz = 0.5 * tz / t - 0.5;
  EXPECT_EQ(v.normal, 0.0);
  EXPECT_NEAR(v.friction, kScale * (35.0 / 12.0) * std::hypot(dy, dz), kTight);
  EXPECT_GT(v.friction, 1e-3);
}

// A liquid bridge (cohesion 0.06) on a pair 0.1 apart at rest (u_n + gap/dt = 10): the bridge
// pulls with r_n = -cohesion, and that satisfies the shifted Signorini bound (violation 0). With
// r_n = 0 instead the local solve would pull with -0.06, changing u_n by W_nn 0.06 = 0.05 < 10:
// error 0.05 (0.001). The same pair dry (cohesion 0, r_n = 0) is exact.
TEST(Violation, CohesionShiftsTheBound) {
  const NlgsParameters prm = params(0.3);
  {
    Problem s;
    make_pair(s, 0.1, {0, 0, 0}, {-0.06, 0, 0}, 0.06);
    const Violation v = s.solver.violation(s.p, s.walls, s.c, s.w, prm);
    EXPECT_EQ(v.normal, 0.0);
    EXPECT_EQ(v.friction, 0.0);
  }
  {
    Problem s;
    make_pair(s, 0.1, {0, 0, 0}, {0, 0, 0}, 0.06);
    EXPECT_NEAR(s.solver.violation(s.p, s.walls, s.c, s.w, prm).normal, kScale * 0.05, kTight);
  }
  {
    Problem s;
    make_pair(s, 0.1, {0, 0, 0}, {0, 0, 0}, 0.0);
    EXPECT_EQ(s.solver.violation(s.p, s.walls, s.c, s.w, prm).normal, 0.0);
  }
}

// A grain (m = 2, R = 0.5) falling at 1 onto a floor it touches: u_n = -1, error 1 over R = 0.5:
// 0.02. A sweep removes it; the solve under criterion violation then stops at its first check
// (check_every 3: after 3 sweeps), reporting the measure and no cap.
TEST(Violation, GrainOnAFloorAndTheSolveStopsOnIt) {
  Problem s;
  Wall floor;
  floor.normal = {0, 0, 1};
  floor.friction = 0.5;
  s.walls.push_back(floor);
  s.p.resize(1);
  s.p.owned = 1;
  set_grain(s.p, 0, kMi, kRi, {0, 0, kRi}, {0, 0, -1});
  s.w.resize(1);
  s.w.wall[0] = 0, s.w.particle[0] = 0;
  // (the contact carries its normal: a plane copies its own, contact/wall_shapes.hpp)
  s.w.nx[0] = s.walls[0].normal.x, s.w.ny[0] = s.walls[0].normal.y, s.w.nz[0] = s.walls[0].normal.z;
  s.w.gap[0] = 0;
  s.w.rx[0] = s.w.ry[0] = s.w.rz[0] = 0;
  compute_delassus(s.p, s.walls, s.c, s.w);
  Particles start = s.p;
  NlgsParameters prm = params(0.3);
  s.solver.begin(s.p, s.walls, s.c, s.w);
  const Violation v = s.solver.violation(s.p, s.walls, s.c, s.w, prm);
  EXPECT_NEAR(v.normal, kDt * 1.0 / kRi, kTight);
  EXPECT_EQ(v.friction, 0.0);

  prm.criterion = StopCriterion::Violation;
  prm.violation_tolerance = 1e-12;
  prm.check_every = 3;
  const NlgsReport rep = s.solver.solve(start, s.walls, s.c, s.w, prm, 0);
  EXPECT_TRUE(rep.converged);
  EXPECT_FALSE(rep.capped);
  EXPECT_TRUE(rep.violation_measured);
  EXPECT_EQ(rep.iterations, 3u);
  EXPECT_EQ(rep.checks, 1u);
  EXPECT_LT(rep.violation.largest(), 1e-12);
  EXPECT_NEAR(start.vz[0], 0.0, kTight);
}
