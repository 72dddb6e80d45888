// One sphere on turning walls (contact/wall_shapes.hpp) against closed forms, as the incline
// tests of test_dynamics.cpp: a turntable (an annular floor with angular_velocity) and the inside
// of a turning cylinder; rolling without slip with high friction, sliding at mu with low friction.
// A solid sphere: I = 2/5 m R^2.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "simulation_from_yaml.hpp"  // tests/support
#include "wetcd/app/simulation.hpp"

namespace {

using wetcd::Simulation;
using wetcd::test_support::simulation_from_yaml;

constexpr double kG = 9.81, kR = 0.5, kDensity = 2500, kDt = 1e-3;
const double kMass = kDensity * 4.0 / 3.0 * std::numbers::pi * kR * kR * kR;

// A sphere of radius 0.5 on the floor z = 0, an annulus r < 20 about the z axis turning at omega,
// centre at (x0, 0, 0.5) with velocity (0, vy0, 0).
std::string turntable_scene(double omega, double mu, double x0, double vy0) {
  std::ostringstream s;
  s.precision(17);
  s << "name: turntable\n"
    << "domain: {min: [-50, -50, -5], max: [50, 50, 50]}\n"
    << "gravity: [0, 0, " << -kG << "]\n"
    << "particles: {density: " << kDensity << ", list: [[" << x0 << ", 0, " << kR << ", " << kR << ", 0, " << vy0
    << ", 0]]}\n"
    << "walls: [{name: disk, point: [0, 0, 0], normal: [0, 0, 1], r_max: 20, angular_velocity: " << omega
    << ", friction: " << mu << "}]\n"
    << "solver: {tolerance: 1e-12, max_iterations: 200}\n"
    << "time: {dt: " << kDt << ", steps: 100000}\n";
  return s.str();
}

// The sphere's contact point (centre - R e_z) slips on the disk by this velocity, the disk's
// omega e_z x r taken where the step's contact was found: at the centre (x, y) of the step's start.
double turntable_slip(const wetcd::Particles& p, double omega, double x, double y) {
  // contact point velocity v + w x (-R e_z) = (vx - R wy, vy + R wx)
  const double ux = p.vx[0] - kR * p.wy[0] - (-omega * y);
  const double uy = p.vy[0] + kR * p.wx[0] - omega * x;
  return std::hypot(ux, uy);
}

// Rolling without slip on a turntable: m a = F, I dw/dt = (-R e_z) x F and the contact point
// moving with the disk give a = (2/7) Omega e_z x v, so the centre runs on a circle at angular
// velocity 2 Omega / 7 at constant speed. Started at x0 e_x with the disk's velocity there,
// Omega x0 e_y, and no spin (which is rolling already), the circle has radius 3.5 x0 and its
// centre at -2.5 x0 e_x.
TEST(Turntable, HighFrictionRollsOnTheCircleOfTwoSeventhsOmega) {
  const double omega = 2, x0 = 2, mu = 0.9;
  Simulation sim = simulation_from_yaml(turntable_scene(omega, mu, x0, omega * x0));
  const auto& st = sim.state();
  const auto& p = st.particles;
  const int steps = 1000;
  double worst_slip = 0, torque_sum = 0;
  const double l0 = kMass * (p.x[0] * p.vy[0] - p.y[0] * p.vx[0]);
  for (int k = 0; k < steps; ++k) {
    const double x = p.x[0], y = p.y[0];
    sim.step();
    worst_slip = std::max(worst_slip, turntable_slip(p, omega, x, y));
    torque_sum += st.walls[0].torque * kDt;
  }
  const double t = steps * kDt, w2 = 2 * omega / 7, rc = 3.5 * x0, cx = -2.5 * x0;
  const double ex = cx + rc * std::cos(w2 * t), ey = rc * std::sin(w2 * t);
  const double err = std::hypot(p.x[0] - ex, p.y[0] - ey);
  std::printf("turntable rolling: centre (%.6f, %.6f), expected (%.6f, %.6f): off by %.3g (%.3g of the path %.3g); "
              "speed %.6f (expected %.6f); largest slip %.3g\n",
              p.x[0], p.y[0], ex, ey, err, err / (omega * x0 * t), omega * x0 * t, std::hypot(p.vx[0], p.vy[0]),
              omega * x0, worst_slip);
  // implicit Euler in time: the position is first order in dt; 0.1 % of the 4 m travelled
  EXPECT_LT(err, 1e-3 * omega * x0 * t);
  EXPECT_NEAR(std::hypot(p.vx[0], p.vy[0]), omega * x0, 1e-3 * omega * x0);
  // the contact point moves with the disk (the solver's tolerance, relative to the disk's 4 m/s)
  EXPECT_LT(worst_slip, 1e-8 * omega * x0);
  EXPECT_NEAR(p.z[0], kR, 1e-9);
  // angular momentum about the axis: the friction's torque on the sphere is minus the wall's
  // (gravity and the normal force are parallel to the axis); the lever is the centre's at the
  // step's start, so the balance is exact to rounding
  const double l1 = kMass * (p.x[0] * p.vy[0] - p.y[0] * p.vx[0]);
  std::printf("turntable rolling: L_z change %.12g, -sum(torque dt) %.12g\n", l1 - l0, -torque_sum);
  EXPECT_NEAR(l1 - l0, -torque_sum, 1e-9 * std::abs(l0));
  EXPECT_GT(std::abs(l1 - l0), 0.01 * std::abs(l0));  // (the test is not empty: L_z changes)
}

// Low friction (the rolling above needs m a = (2/7) Omega |v| m = 0.23 m g): from rest on the
// disk the sphere slides, the friction force mu m g along the disk's velocity at the contact
// (Omega x0 e_y, turning little while the sphere has moved little): a = mu g, dw/dt = 5/2 mu g / R.
TEST(Turntable, LowFrictionSlidesAtMu) {
  const double omega = 2, x0 = 2, mu = 0.1;
  Simulation sim = simulation_from_yaml(turntable_scene(omega, mu, x0, 0));
  const auto& st = sim.state();
  const auto& p = st.particles;
  const int steps = 100;
  double worst_ratio = 0;
  for (int k = 0; k < steps; ++k) {
    sim.step();
    ASSERT_EQ(st.wall_contacts.size(), 1u);
    const double ft = std::hypot(st.walls[0].force.x, st.walls[0].force.y), fn = -st.walls[0].force.z;
    worst_ratio = std::max(worst_ratio, std::abs(ft / (mu * kMass * kG) - 1));
    EXPECT_NEAR(fn, kMass * kG, 1e-8 * kMass * kG);
  }
  const double t = steps * kDt;
  std::printf("turntable sliding: v_y %.6f (expected %.6f), w_x %.6f (expected %.6f); |F_t| / (mu m g) - 1 at most %.3g\n",
              p.vy[0], mu * kG * t, p.wx[0], 2.5 * mu * kG * t / kR, worst_ratio);
  // the friction force is mu m g on every step (the Coulomb cone's edge, to the solver tolerance)
  EXPECT_LT(worst_ratio, 1e-8);
  // a and dw/dt: the direction of the slip turns by the sphere's 5 mm over x0 = 2 m (0.3 %)
  EXPECT_NEAR(p.vy[0], mu * kG * t, 5e-3 * mu * kG * t);
  EXPECT_NEAR(p.wx[0], 2.5 * mu * kG * t / kR, 5e-3 * 2.5 * mu * kG * t / kR);
  EXPECT_GT(turntable_slip(p, omega, p.x[0], p.y[0]), 0.9 * omega * x0);  // still sliding
}

// A sphere pressed against the inside of a cylinder (radius 1000, turning at 0.002 rad/s: 2 m/s
// at the wall) by gravity g e_x along the radius. From rest it slides at a_t = mu g with
// dw_z/dt = 5/2 mu g / R, so its contact point reaches the wall's speed V at t* = 2 V / (7 mu g)
// = 0.194 s; then it rolls with the wall: v_t + R w_z = V, v_t = 2/7 V. The normal force is
// m (g cos(phi) + v_t^2 / rho) (phi = y / rho, rho = 999.5, the centre's distance from the axis);
// gravity's tangential part g sin(phi) stays below 2e-4 g over the run.
std::string drum_scene(double mu) {
  std::ostringstream s;
  s.precision(17);
  s << "name: drum\n"
    << "domain: {min: [-1010, -1010, -5], max: [1010, 1010, 5]}\n"
    << "gravity: [" << kG << ", 0, 0]\n"
    << "particles: {density: " << kDensity << ", list: [[" << 1000 - kR << ", 0, 0, " << kR << "]]}\n"
    << "walls: [{name: drum, shape: cylinder, point: [0, 0, 0], radius: 1000, side: inside, angular_velocity: 0.002, "
    << "friction: " << mu << "}]\n"
    << "solver: {tolerance: 1e-12, max_iterations: 200}\n"
    << "time: {dt: " << kDt << ", steps: 100000}\n";
  return s.str();
}

TEST(TurningCylinder, SlidesAtMuUntilItRollsWithTheWall) {
  const double mu = 0.3, wall_speed = 2, cyl = 1000;
  Simulation sim = simulation_from_yaml(drum_scene(mu));
  const auto& st = sim.state();
  const auto& p = st.particles;
  // tangential frame at the sphere's centre
  auto tangential = [&](double& vt, double& slip) {
    const double rho = std::hypot(p.x[0], p.y[0]), ex = p.x[0] / rho, ey = p.y[0] / rho;
    vt = -ey * p.vx[0] + ex * p.vy[0];
    slip = vt + kR * p.wz[0] - wall_speed;  // contact point at +R e_rho: w x (R e_rho) = R w_z e_theta
  };
  const int sliding_steps = 100;
  double vt, slip;
  for (int k = 0; k < sliding_steps; ++k) {
    sim.step();
    ASSERT_EQ(st.wall_contacts.size(), 1u);
    tangential(vt, slip);
    const double rho = std::hypot(p.x[0], p.y[0]), normal = kMass * (kG * p.x[0] / rho + vt * vt / rho);
    // (the step's centripetal impulse lags the velocity by about a step: 2 v_t a_t dt / rho is
    // 2e-7 of g here)
    EXPECT_NEAR(st.walls[0].normal_load, normal, 1e-6 * normal);
    // the wall is dragged back by the friction mu N at its radius (the Coulomb cone's edge)
    EXPECT_NEAR(st.walls[0].torque, -mu * st.walls[0].normal_load * cyl, 1e-8 * mu * normal * cyl);
  }
  tangential(vt, slip);
  const double t = sliding_steps * kDt;
  std::printf("cylinder sliding: v_t %.6f (expected %.6f), w_z %.6f (expected %.6f)\n", vt, mu * kG * t, p.wz[0],
              2.5 * mu * kG * t / kR);
  EXPECT_NEAR(vt, mu * kG * t, 1e-3 * mu * kG * t);
  EXPECT_NEAR(p.wz[0], 2.5 * mu * kG * t / kR, 1e-3 * 2.5 * mu * kG * t / kR);
  for (int k = sliding_steps; k < 300; ++k) sim.step();
  tangential(vt, slip);
  const double gap = cyl - kR - std::hypot(p.x[0], p.y[0]);
  std::printf("cylinder rolling: v_t %.6f (expected %.6f), slip %.3g, gap %.3g\n", vt, 2.0 / 7.0 * wall_speed, slip,
              gap);
  EXPECT_LT(std::abs(slip), 1e-8 * wall_speed);
  EXPECT_NEAR(vt, 2.0 / 7.0 * wall_speed, 1e-3 * wall_speed);
  // the step's linearised contact leaves the centre off the curved wall by (v dt)^2 / (2 rho)
  EXPECT_NEAR(gap, 0.0, 1e-9);
}

// A sphere near a cylinder at rest, pulled towards it by gravity g_x = 2 along the radius
// (inside: away from the axis; outside: towards it): it comes to rest at gap 0 with the normal
// force m g_x, the series' wall.NAME.force of a cylinder.
void settles_on_cylinder(const std::string& side) {
  const double gx = side == "inside" ? 2.0 : -2.0, x0 = side == "inside" ? 5 - kR - 0.01 : 5 + kR + 0.01;
  std::ostringstream s;
  s.precision(17);
  s << "name: settle\ndomain: {min: [-10, -10, -5], max: [10, 10, 5]}\ngravity: [" << gx << ", 0, 0]\n"
    << "particles: {density: " << kDensity << ", list: [[" << x0 << ", 0, 0, " << kR << "]]}\n"
    << "walls: [{name: drum, shape: cylinder, point: [0, 0, 0], radius: 5, side: " << side << "}]\n"
    << "solver: {tolerance: 1e-12, max_iterations: 200}\ntime: {dt: 1e-3, steps: 1000}\n";
  Simulation sim = simulation_from_yaml(s.str());
  for (int k = 0; k < 300; ++k) sim.step();
  const auto& st = sim.state();
  const auto& p = st.particles;
  const double gap = side == "inside" ? 5 - kR - std::hypot(p.x[0], p.y[0]) : std::hypot(p.x[0], p.y[0]) - 5 - kR;
  std::printf("cylinder %s: gap %.3g, normal force / (m g) = %.12f\n", side.c_str(), gap,
              st.walls[0].normal_load / (kMass * std::abs(gx)));
  EXPECT_NEAR(gap, 0.0, 1e-9);
  EXPECT_NEAR(st.walls[0].normal_load, kMass * std::abs(gx), 1e-9 * kMass * std::abs(gx));
  // the force on the wall points along the grain's push: outwards inside, inwards outside
  EXPECT_NEAR(st.walls[0].force.x, kMass * gx, 1e-9 * kMass * std::abs(gx));
  EXPECT_LT(std::hypot(p.vx[0], p.vy[0]), 1e-9);
  EXPECT_EQ(st.walls[0].torque, 0.0);  // frictionless push along the radius
}

TEST(CylinderAtRest, GrainInsideSettlesAtGapZeroCarryingItsWeight) { settles_on_cylinder("inside"); }
TEST(CylinderAtRest, GrainOutsideSettlesAtGapZeroCarryingItsWeight) { settles_on_cylinder("outside"); }

// An annulus holds only the grains whose centre lies in [r_min, r_max) from its axis: a grain
// over the hole falls through, one over the ring rests on it.
TEST(Annulus, HoldsOnlyTheGrainsOverItsRing) {
  Simulation sim = simulation_from_yaml(
      "name: ring\ndomain: {min: [-10, -10, -10], max: [10, 10, 10]}\ngravity: [0, 0, -9.81]\n"
      "particles: {density: 2500, list: [[0.5, 0, 0.5, 0.5], [3, 0, 0.5, 0.5], [6, 0, 0.5, 0.5]]}\n"
      "walls: [{name: ring, point: [0, 0, 0], normal: [0, 0, 1], r_min: 1, r_max: 5}]\n"
      "solver: {tolerance: 1e-12, max_iterations: 200}\ntime: {dt: 1e-3, steps: 1000}\n");
  for (int k = 0; k < 200; ++k) sim.step();
  const auto& p = sim.state().particles;
  const double fall = 0.5 * 9.81 * 0.2 * 0.2;  // 0.196 in 0.2 s, to first order in dt
  for (std::size_t k = 0; k < 3; ++k) {
    const bool held = std::abs(p.x[k] - 3) < 1e-9;
    EXPECT_NEAR(p.z[k], held ? 0.5 : 0.5 - fall, held ? 1e-9 : 0.01 * fall) << "grain at x = " << p.x[k];
  }
}

}  // namespace
