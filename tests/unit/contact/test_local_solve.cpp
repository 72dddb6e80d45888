// The exact local solve of one contact in the NLGS (src/contact/nlgs_solver.cpp, solve_local:
// Signorini with the gap term, then the Coulomb disc; shifted by a bridge's cohesion). The
// kernel is internal to nlgs_solver.cpp, so it is driven through the smallest public entry
// point: a ContactSet (or WallContactSet) of one contact, compute_delassus for its effective
// masses, NlgsSolver::begin and one sweep. With a single contact and zero warm start one
// Gauss-Seidel sweep is the local solve itself.
//
// Every expected number is computed by hand in the comments from the masses, radii, velocities,
// gap and dt; the end-of-step relative velocity of the contact points is recomputed here from
// rigid-body kinematics (v + w x lever arm), independently of the kernel's formula.
//
// Tolerance: the impulses and velocities come out of a handful of floating-point operations on
// numbers of order 1, so they agree with the hand values to a few ulp. kTight = 1e-14 (about
// 50 ulp at 1) leaves room for that rounding and nothing else: a wrong lever arm, a missing 2/5,
// a sign or a wrong projection changes the results at the 1e-2 level or more.
#include <gtest/gtest.h>

#include "wetcd/scene/scene.hpp"

#include <cmath>
#include <vector>

#include "wetcd/contact/contact_detection.hpp"
#include "wetcd/contact/nlgs_solver.hpp"

using namespace wetcd;

namespace {

constexpr double kTight = 1e-14;

// Grain i: m = 2, R = 0.5 at the origin; grain j: m = 3, R = 1 on the +x side (n = +x from i to j).
//   1/m_i + 1/m_j = 1/2 + 1/3 = 5/6        -> normal effective mass   1/W_nn = 6/5
//   solid spheres, I = 2/5 m R^2: R^2/I = 5/(2 m) per grain, so
//   W_tt = 5/6 + 5/4 + 5/6 = 35/12          -> tangential effective mass 1/W_tt = 12/35
//   without rotation (inv_inertia = 0):   W_tt = 5/6 -> 1/W_tt = 6/5 (7/2 times the rolling one)
constexpr double kMi = 2, kRi = 0.5, kMj = 3, kRj = 1;
constexpr double kDt = 0.01;

struct Pair {
  Particles p;
  ContactSet c;
  WallContactSet w;
  std::vector<Wall> walls;
};

// Two grains, one contact of normal n (unit) and gap `gap`, relative velocity chosen by the
// caller through v and w of each grain. `rotating`: solid spheres; otherwise no rotational
// freedom (inv_inertia = 0).
Pair make_pair_contact(Vec3 n, double gap, Vec3 vi, Vec3 wi, Vec3 vj, Vec3 wj, bool rotating,
                       double cohesion = 0) {
  Pair s;
  Particles& p = s.p;
  p.resize(2);
  p.owned = 2;
  const double m[2] = {kMi, kMj}, r[2] = {kRi, kRj};
  const Vec3 x[2] = {{0, 0, 0}, (kRi + kRj + gap) * n};
  const Vec3 v[2] = {vi, vj}, w[2] = {wi, wj};
  for (int k = 0; k < 2; ++k) {
    p.id[k] = std::uint64_t(k);
    p.x[k] = x[k].x, p.y[k] = x[k].y, p.z[k] = x[k].z;
    p.vx[k] = v[k].x, p.vy[k] = v[k].y, p.vz[k] = v[k].z;
    p.wx[k] = w[k].x, p.wy[k] = w[k].y, p.wz[k] = w[k].z;
    p.radius[k] = r[k];
    p.inv_mass[k] = 1 / m[k];
    p.inv_inertia[k] = rotating ? 1 / (0.4 * m[k] * r[k] * r[k]) : 0.0;
    p.film[k] = 0;
  }
  s.c.resize(1);
  s.c.i[0] = 0, s.c.j[0] = 1;
  s.c.nx[0] = n.x, s.c.ny[0] = n.y, s.c.nz[0] = n.z;
  s.c.gap[0] = gap;
  s.c.rx[0] = s.c.ry[0] = s.c.rz[0] = 0;
  s.c.cohesion[0] = cohesion;
  compute_delassus(p, s.walls, s.c, s.w);
  return s;
}

NlgsParameters params(double mu) {
  NlgsParameters prm;
  prm.dt = kDt;
  prm.friction = mu;
  // the scene's defaults (solver.*)
  prm.tolerance = scene::default_number("solver.tolerance");
  prm.max_iterations = std::uint64_t(scene::default_number("solver.max_iterations"));
  prm.seed = std::uint64_t(scene::default_number("solver.seed"));
  prm.block_size = std::uint64_t(scene::default_number("solver.block_size"));
  return prm;
}

// begin + one sweep: the exact local solution of the single contact.
void one_sweep(Pair& s, double mu) {
  NlgsSolver solver;
  solver.begin(s.p, s.walls, s.c, s.w);
  solver.sweep(s.p, s.walls, s.c, s.w, params(mu), 0, 1);
}

Vec3 impulse(const ContactSet& c) { return {c.rx[0], c.ry[0], c.rz[0]}; }

// Relative velocity of the contact points (j's minus i's), from v + w x (lever arm): i's point
// lies at +R_i n from its centre, j's at -R_j n.
Vec3 contact_velocity(const Particles& p, Vec3 n) {
  const Vec3 pi = p.velocity(0) + cross(p.angular_velocity(0), p.radius[0] * n);
  const Vec3 pj = p.velocity(1) + cross(p.angular_velocity(1), -p.radius[1] * n);
  return pj - pi;
}

void expect_vec_near(Vec3 a, Vec3 b, double tol, const char* what) {
  EXPECT_NEAR(a.x, b.x, tol) << what;
  EXPECT_NEAR(a.y, b.y, tol) << what;
  EXPECT_NEAR(a.z, b.z, tol) << what;
}

const Vec3 kX{1, 0, 0}, kY{0, 1, 0}, kZ{0, 0, 1}, kZero{};

}  // namespace

// The effective masses the local solve divides by: 1/W_nn = 6/5, 1/W_tt = 12/35 for solid
// spheres (lever arms R_i, R_j, I = 2/5 m R^2) and 6/5 without rotation.
TEST(LocalSolve, DelassusEntriesOfSolidSpheres) {
  const Pair rolling = make_pair_contact(kX, 0, kZero, kZero, kZero, kZero, true);
  EXPECT_NEAR(rolling.c.inv_an[0], 6.0 / 5.0, kTight);
  EXPECT_NEAR(rolling.c.inv_at[0], 12.0 / 35.0, kTight);
  const Pair fixed_spin = make_pair_contact(kX, 0, kZero, kZero, kZero, kZero, false);
  EXPECT_NEAR(fixed_spin.c.inv_an[0], 6.0 / 5.0, kTight);
  EXPECT_NEAR(fixed_spin.c.inv_at[0], 6.0 / 5.0, kTight);
}

// Approaching at u_n = -1 with gap 0.02 over dt = 0.01: gap/dt = 2 > 1, the gap stays open
// (0.02 - 0.01 = 0.01 at the end of the step), so r = 0 and no velocity changes. Also a
// separating pair at contact (u_n = +1, gap 0): r = 0.
TEST(LocalSolve, SeparatingContactGetsNoImpulse) {
  {
    Pair s = make_pair_contact(kX, 0.02, {0.5, 0, 0}, kZero, {-0.5, 0.3, 0}, kZero, true);
    one_sweep(s, 0.5);
    EXPECT_EQ(impulse(s.c).x, 0.0);
    EXPECT_EQ(impulse(s.c).y, 0.0);
    EXPECT_EQ(impulse(s.c).z, 0.0);
    EXPECT_EQ(s.p.vx[0], 0.5);
    EXPECT_EQ(s.p.vx[1], -0.5);
    EXPECT_EQ(s.p.vy[1], 0.3);
  }
  {
    Pair s = make_pair_contact(kX, 0, {-0.5, 0, 0}, kZero, {0.5, 0.3, 0}, kZero, true);
    one_sweep(s, 0.5);
    EXPECT_EQ(impulse(s.c).x, 0.0);
    EXPECT_EQ(impulse(s.c).y, 0.0);
  }
}

// Frictionless approach: v_i = +0.5 x, v_j = -0.5 x (u_n = -1), gap 0.005, dt 0.01 (gap/dt = 0.5).
// The normal impulse that makes the end-of-step gap zero, u_n' = -gap/dt = -0.5:
//   r_n = -(u_n + gap/dt) / W_nn = 0.5 * 6/5 = 0.6,
//   v_i' = 0.5 - 0.6/2 = 0.2, v_j' = -0.5 + 0.6/3 = -0.3, gap' = 0.005 + 0.01 (-0.5) = 0.
// The tangential velocity (0.2 along y) is left alone with mu = 0.
TEST(LocalSolve, FrictionlessApproachClosesTheGapExactly) {
  Pair s = make_pair_contact(kX, 0.005, {0.5, 0, 0}, kZero, {-0.5, 0.2, 0}, kZero, true);
  one_sweep(s, 0.0);
  expect_vec_near(impulse(s.c), {0.6, 0, 0}, kTight, "impulse");
  EXPECT_NEAR(s.p.vx[0], 0.2, kTight);
  EXPECT_NEAR(s.p.vx[1], -0.3, kTight);
  EXPECT_NEAR(s.p.vy[1], 0.2, kTight);
  const Vec3 u = contact_velocity(s.p, kX);
  EXPECT_NEAR(s.c.gap[0] + kDt * u.x, 0.0, kTight);
  // a frictionless normal impulse through the centres exerts no torque
  for (double w : {s.p.wx[0], s.p.wy[0], s.p.wz[0], s.p.wx[1], s.p.wy[1], s.p.wz[1]}) EXPECT_EQ(w, 0.0);
}

// An overlap of 0.001 at rest: the impulse that removes it within the step,
// r_n = -(0 + (-0.001)/0.01) * 6/5 = 0.12 (u_n' = +0.1, gap' = -0.001 + 0.001 = 0).
TEST(LocalSolve, OverlapIsRemovedWithinTheStep) {
  Pair s = make_pair_contact(kX, -0.001, kZero, kZero, kZero, kZero, true);
  one_sweep(s, 0.3);
  expect_vec_near(impulse(s.c), {0.12, 0, 0}, kTight, "impulse");
  EXPECT_NEAR(contact_velocity(s.p, kX).x, 0.1, kTight);
}

// Sticking, solid spheres: as above (r_n = 0.6) with u_t = 0.2 y, mu = 0.5. The sticking trial
// r_t = -u_t / W_tt = -0.2 * 12/35 = -0.0685714... lies inside the cone (|r_t| < 0.5 * 0.6 = 0.3),
// so it is the solution and the contact points end the step with no relative velocity at all
// (tangential 0, normal -gap/dt = -0.5). The spins follow from the lever arms:
//   w_i' = -R_i/I_i (n x r) = -(0.5 / 0.2) (x x r_t) = -2.5 r_t,y z =  0.171428... z
//   w_j' = -R_j/I_j (n x r) = -(1 / 1.2) r_t,y z                =  0.0571428... z
TEST(LocalSolve, StickingContactStopsTangentialSlipWithRotation) {
  Pair s = make_pair_contact(kX, 0.005, {0.5, 0, 0}, kZero, {-0.5, 0.2, 0}, kZero, true);
  one_sweep(s, 0.5);
  const double rt = -0.2 * 12.0 / 35.0;
  expect_vec_near(impulse(s.c), {0.6, rt, 0}, kTight, "impulse");
  expect_vec_near(contact_velocity(s.p, kX), {-0.5, 0, 0}, kTight, "contact point velocity");
  EXPECT_NEAR(s.p.wz[0], -2.5 * rt, kTight);
  EXPECT_NEAR(s.p.wz[1], -rt / 1.2, kTight);
  EXPECT_NEAR(s.p.vy[0], -rt / kMi, kTight);
  EXPECT_NEAR(s.p.vy[1], 0.2 + rt / kMj, kTight);
}

// The same without rotational freedom: 1/W_tt = 6/5, r_t = -0.2 * 6/5 = -0.24 (7/2 times the
// rolling value: the lever arms of solid spheres make the tangential mass 2/7 of the normal
// one), still inside the cone (0.24 < 0.3); the slip stops by translation alone.
TEST(LocalSolve, StickingContactWithoutRotation) {
  Pair s = make_pair_contact(kX, 0.005, {0.5, 0, 0}, kZero, {-0.5, 0.2, 0}, kZero, false);
  one_sweep(s, 0.5);
  expect_vec_near(impulse(s.c), {0.6, -0.24, 0}, kTight, "impulse");
  expect_vec_near(contact_velocity(s.p, kX), {-0.5, 0, 0}, kTight, "contact point velocity");
  EXPECT_EQ(s.p.wz[0], 0.0);
  EXPECT_EQ(s.p.wz[1], 0.0);
}

// Grains that roll on each other without slipping: w_i = 0.4 z moves i's contact point at
// w_i x (R_i x) = 0.2 y, w_j = -0.2 z moves j's at w_j x (-R_j x) = 0.2 y. No slip, no tangential
// impulse, although both spin; the normal impulse is the frictionless one (0.6).
// With only i spinning (w_j = 0) the slip is u_t = 0 - 0.2 y = -0.2 y and the sticking impulse
// is +0.2 * 12/35 along y.
TEST(LocalSolve, SpinEntersTheSlipThroughTheLeverArm) {
  {
    Pair s = make_pair_contact(kX, 0.005, {0.5, 0, 0}, {0, 0, 0.4}, {-0.5, 0, 0}, {0, 0, -0.2}, true);
    one_sweep(s, 0.5);
    expect_vec_near(impulse(s.c), {0.6, 0, 0}, kTight, "rolling pair");
  }
  {
    Pair s = make_pair_contact(kX, 0.005, {0.5, 0, 0}, {0, 0, 0.4}, {-0.5, 0, 0}, kZero, true);
    one_sweep(s, 0.5);
    expect_vec_near(impulse(s.c), {0.6, 0.2 * 12.0 / 35.0, 0}, kTight, "spinning i");
    expect_vec_near(contact_velocity(s.p, kX), {-0.5, 0, 0}, kTight, "contact point velocity");
  }
}

// Sliding: as the sticking case with mu = 0.1. The trial (0.0686) leaves the cone
// (mu r_n = 0.06), so r_t = -0.06 y: on the cone boundary, opposite to the slip. The slip is
// reduced, not stopped: u_t' = 0.2 - W_tt 0.06 = 0.2 - (35/12) 0.06 = 0.025 (same direction).
TEST(LocalSolve, SlidingContactSitsOnTheConeOppositeToTheSlip) {
  Pair s = make_pair_contact(kX, 0.005, {0.5, 0, 0}, kZero, {-0.5, 0.2, 0}, kZero, true);
  one_sweep(s, 0.1);
  const Vec3 r = impulse(s.c);
  expect_vec_near(r, {0.6, -0.06, 0}, kTight, "impulse");
  EXPECT_NEAR(std::hypot(r.y, r.z), 0.1 * r.x, kTight);
  expect_vec_near(contact_velocity(s.p, kX), {-0.5, 0.025, 0}, kTight, "contact point velocity");
}

// A general frame: n = (1, 2, 2)/3 with tangents t1 = (2, 1, -2)/3, t2 = (-2, 2, -1)/3. Relative
// velocity u = -1 n + 0.3 t1 - 0.4 t2 (|u_t| = 0.5), gap 0.005 (gap/dt = 0.5), mu = 0.1:
// r_n = 0.6 as before, the trial 0.5 * 12/35 = 0.171 exceeds mu r_n = 0.06, so
// r_t = -0.06 (0.6 t1 - 0.8 t2) and u_t' = (0.5 - (35/12) 0.06) (0.6 t1 - 0.8 t2) = 0.325 (...).
TEST(LocalSolve, SlidingInAnObliqueFrame) {
  const Vec3 n{1.0 / 3, 2.0 / 3, 2.0 / 3}, t1{2.0 / 3, 1.0 / 3, -2.0 / 3}, t2{-2.0 / 3, 2.0 / 3, -1.0 / 3};
  const Vec3 u = -1.0 * n + 0.3 * t1 - 0.4 * t2;
  // split the relative velocity between the grains: v_i = -u/2, v_j = +u/2
  Pair s = make_pair_contact(n, 0.005, -0.5 * u, kZero, 0.5 * u, kZero, true);
  one_sweep(s, 0.1);
  const Vec3 dir = 0.6 * t1 - 0.8 * t2;
  expect_vec_near(impulse(s.c), 0.6 * n - 0.06 * dir, kTight, "impulse");
  expect_vec_near(contact_velocity(s.p, n), -0.5 * n + 0.325 * dir, kTight, "contact point velocity");
}

// Cohesion (a liquid bridge's dt F_cap = 0.05) shifts the bounds to r_n >= -0.05 and
// |r_t| <= mu (r_n + 0.05):
// - separated by 0.02 at rest: closing the gap would need r_n = -(0 + 2) 6/5 = -2.4 < -0.05, so
//   the pair gets exactly the attraction r_n = -0.05 (and r_t = 0 even if slipping: bound 0);
// - at contact, separating at u_n = +0.01: r_n = -0.01 * 6/5 = -0.012 > -0.05 holds it (u_n' = 0);
// - at contact, at rest in n with slip 0.2 y, mu = 0.5: r_n = 0, the friction bound is
//   0.5 * 0.05 = 0.025 < 0.2 * 12/35, so it slides with r_t = -0.025 y.
TEST(LocalSolve, CohesionShiftsSignoriniAndCoulomb) {
  {
    Pair s = make_pair_contact(kX, 0.02, kZero, kZero, {0, 0.2, 0}, kZero, true, 0.05);
    one_sweep(s, 0.5);
    expect_vec_near(impulse(s.c), {-0.05, 0, 0}, kTight, "separated bridged pair");
  }
  {
    Pair s = make_pair_contact(kX, 0, {-0.005, 0, 0}, kZero, {0.005, 0, 0}, kZero, true, 0.05);
    one_sweep(s, 0.5);
    expect_vec_near(impulse(s.c), {-0.012, 0, 0}, kTight, "held together");
    EXPECT_NEAR(contact_velocity(s.p, kX).x, 0.0, kTight);
  }
  {
    Pair s = make_pair_contact(kX, 0, kZero, kZero, {0, 0.2, 0}, kZero, true, 0.05);
    one_sweep(s, 0.5);
    expect_vec_near(impulse(s.c), {0, -0.025, 0}, kTight, "cohesive friction");
  }
}

// The local solve is exact whatever the starting impulse: warm-started with last step's
// r0 = (0.3, 0.1, 0) (applied to the free velocities by begin), one sweep lands on the same
// impulse and the same end velocities as the cold start (the sticking case above).
TEST(LocalSolve, WarmStartReachesTheSameLocalSolution) {
  Pair cold = make_pair_contact(kX, 0.005, {0.5, 0, 0}, kZero, {-0.5, 0.2, 0}, kZero, true);
  one_sweep(cold, 0.5);
  Pair warm = make_pair_contact(kX, 0.005, {0.5, 0, 0}, kZero, {-0.5, 0.2, 0}, kZero, true);
  warm.c.rx[0] = 0.3, warm.c.ry[0] = 0.1;
  one_sweep(warm, 0.5);
  expect_vec_near(impulse(warm.c), impulse(cold.c), kTight, "impulse");
  for (std::size_t k = 0; k < 2; ++k) {
    expect_vec_near(warm.p.velocity(k), cold.p.velocity(k), kTight, "velocity");
    expect_vec_near(warm.p.angular_velocity(k), cold.p.angular_velocity(k), kTight, "spin");
  }
}

// solve() on one contact: the first sweep solves it, the second changes nothing (residual at
// round-off), so it converges after exactly 2 sweeps even at a tolerance of 1e-12.
TEST(LocalSolve, SingleContactConvergesInTwoSweeps) {
  Pair s = make_pair_contact(kX, 0.005, {0.5, 0, 0}, kZero, {-0.5, 0.2, 0}, kZero, true);
  NlgsParameters prm = params(0.1);
  prm.tolerance = 1e-12;
  NlgsSolver solver;
  const NlgsReport report = solver.solve(s.p, s.walls, s.c, s.w, prm, 0);
  EXPECT_TRUE(report.converged);
  EXPECT_EQ(report.iterations, 2u);
  expect_vec_near(impulse(s.c), {0.6, -0.06, 0}, kTight, "impulse");
}

namespace {

// One grain (m = 2, R = 0.5, solid sphere) on a wall of normal n with one wall contact.
struct OnWall {
  Particles p;
  ContactSet c;
  WallContactSet w;
  std::vector<Wall> walls;
};

OnWall make_wall_contact(Wall wall, double gap, Vec3 v, Vec3 w) {
  OnWall s;
  s.walls.push_back(wall);
  Particles& p = s.p;
  p.resize(1);
  p.owned = 1;
  p.id[0] = 0;
  const Vec3 x = (kRi + gap) * wall.normal;
  p.x[0] = x.x, p.y[0] = x.y, p.z[0] = x.z;
  p.vx[0] = v.x, p.vy[0] = v.y, p.vz[0] = v.z;
  p.wx[0] = w.x, p.wy[0] = w.y, p.wz[0] = w.z;
  p.radius[0] = kRi;
  p.inv_mass[0] = 1 / kMi;
  p.inv_inertia[0] = 1 / (0.4 * kMi * kRi * kRi);
  p.film[0] = 0;
  s.w.resize(1);
  s.w.wall[0] = 0, s.w.particle[0] = 0;
  // (the contact carries its normal: a plane copies its own, contact/wall_shapes.hpp)
  s.w.nx[0] = s.walls[0].normal.x, s.w.ny[0] = s.walls[0].normal.y, s.w.nz[0] = s.walls[0].normal.z;
  s.w.gap[0] = gap;
  s.w.rx[0] = s.w.ry[0] = s.w.rz[0] = 0;
  compute_delassus(p, s.walls, s.c, s.w);
  return s;
}

}  // namespace

// A floor (normal +z) sliding at 0.1 x, kinematic, friction 0.5; the grain falls at 1 with gap
// 0.005 (gap/dt = 0.5). Effective masses: 1/W_nn = m = 2 (the wall is immovable),
// 1/W_tt = 1/(1/m + R^2/I) = m/(1 + 5/2) = 4/7.
//   r_n = 0.5 * 2 = 1; slip u_t = 0 - 0.1 = -0.1 x, trial r_t = 0.1 * 4/7 = 0.0571 x < 0.5,
//   sticking: the grain's contact point ends the step moving with the wall (0.1 x), and
//   finish() books -r/dt = (-5.714..., 0, -100) on the wall, its velocity unchanged.
// With friction 0.02 (bound 0.02 < 0.0571) it slides: r_t = +0.02 x.
TEST(LocalSolve, GrainOnKinematicWall) {
  Wall floor;
  floor.normal = kZ;
  floor.velocity = {0.1, 0, 0};
  floor.friction = 0.5;
  {
    OnWall s = make_wall_contact(floor, 0.005, {0, 0, -1}, kZero);
    EXPECT_NEAR(s.w.inv_an[0], 2.0, kTight);
    EXPECT_NEAR(s.w.inv_at[0], 4.0 / 7.0, kTight);
    NlgsSolver solver;
    solver.begin(s.p, s.walls, s.c, s.w);
    solver.sweep(s.p, s.walls, s.c, s.w, params(0.0), 0, 1);  // the pair friction must not matter
    const double rt = 0.1 * 4.0 / 7.0;
    expect_vec_near({s.w.rx[0], s.w.ry[0], s.w.rz[0]}, {rt, 0, 1}, kTight, "impulse");
    const Vec3 point = s.p.velocity(0) + cross(s.p.angular_velocity(0), -kRi * kZ);
    expect_vec_near(point, {0.1, 0, -0.5}, kTight, "contact point velocity");
    solver.finish(s.walls, s.w, kDt);
    expect_vec_near(s.walls[0].force, {-rt / kDt, 0, -1 / kDt}, 1e-12, "wall force");  // 100 * kTight
    expect_vec_near(s.walls[0].velocity, {0.1, 0, 0}, 0.0, "kinematic wall velocity");
  }
  {
    floor.friction = 0.02;
    OnWall s = make_wall_contact(floor, 0.005, {0, 0, -1}, kZero);
    NlgsSolver solver;
    solver.begin(s.p, s.walls, s.c, s.w);
    solver.sweep(s.p, s.walls, s.c, s.w, params(0.5), 0, 1);
    expect_vec_near({s.w.rx[0], s.w.ry[0], s.w.rz[0]}, {0.02, 0, 1}, kTight, "sliding impulse");
  }
}

// A stress-controlled lid (normal -z, mass M = 4) coming down at 0.5 onto a grain at rest that
// touches it (gap 0). The wall is a body of the local solve: 1/W_nn = 1/(1/2 + 1/4) = 4/3,
// u_n = (v_grain - v_wall) . n = (0 + 0.5)(-1) = -0.5, r_n = 0.5 * 4/3 = 2/3:
//   grain: v = (2/3)(-z)/2 = -1/3 z; lid: v.n = 0.5 - (2/3)/4 = 1/3, i.e. v = -1/3 z
// (both move on together; momentum 4 * 0.5 = 6 * 1/3). finish() stores the lid velocity
// (0, 0, -1/3) and the force -r/dt = (0, 0, +66.67) that the grain puts on it.
TEST(LocalSolve, GrainUnderStressControlledLid) {
  Wall lid;
  lid.normal = -1.0 * kZ;
  lid.velocity = {0, 0, -0.5};
  lid.control = Wall::Control::Stress;
  lid.mass = 4;
  lid.friction = 0.3;
  OnWall s = make_wall_contact(lid, 0, kZero, kZero);
  EXPECT_NEAR(s.w.inv_an[0], 4.0 / 3.0, kTight);
  NlgsSolver solver;
  solver.begin(s.p, s.walls, s.c, s.w);
  solver.sweep(s.p, s.walls, s.c, s.w, params(0.0), 0, 1);
  expect_vec_near({s.w.rx[0], s.w.ry[0], s.w.rz[0]}, {0, 0, -2.0 / 3.0}, kTight, "impulse");
  expect_vec_near(s.p.velocity(0), {0, 0, -1.0 / 3.0}, kTight, "grain velocity");
  EXPECT_NEAR(solver.wall_normal_velocity()[0], 1.0 / 3.0, kTight);
  solver.finish(s.walls, s.w, kDt);
  expect_vec_near(s.walls[0].velocity, {0, 0, -1.0 / 3.0}, kTight, "lid velocity");
  expect_vec_near(s.walls[0].force, {0, 0, 2.0 / 3.0 / kDt}, 1e-12, "lid force");  // 100 * kTight
}
