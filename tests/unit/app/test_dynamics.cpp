// Single-body and small-system checks of Contact Dynamics against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "simulation_from_yaml.hpp"  // tests/support
#include "wetcd/app/simulation.hpp"

namespace {

using wetcd::Simulation;
using wetcd::test_support::simulation_from_yaml;

// A sphere of radius 1 resting on a plane inclined by alpha about the y axis.
std::string incline_scene(double alpha_deg, double mu) {
  const double a = alpha_deg * std::numbers::pi / 180;
  const double nx = -std::sin(a), nz = std::cos(a);
  std::ostringstream s;
  s.precision(17);
  s << "name: incline\n"
    << "domain: {min: [-500, -50, -500], max: [500, 50, 500]}\n"
    << "gravity: [0, 0, -9.81]\n"
    << "particles: {density: 2500, list: [[" << nx << ", 0, " << nz << ", 1]]}\n"
    << "walls: [{name: plane, point: [0, 0, 0], normal: [" << nx << ", 0, " << nz << "]}]\n"
    << "contact: {friction: " << mu << "}\n"
    << "solver: {tolerance: 1e-12, max_iterations: 100}\n"
    << "time: {dt: 0.001, steps: 1000}\n";
  return s.str();
}

struct InclineCase {
  double alpha_deg, mu;
};

void PrintTo(const InclineCase& c, std::ostream* os) { *os << c.alpha_deg << "deg_mu" << c.mu; }

class Incline : public ::testing::TestWithParam<InclineCase> {};

TEST_P(Incline, AccelerationMatchesRollingOrSliding) {
  const auto [alpha_deg, mu] = GetParam();
  const double a = alpha_deg * std::numbers::pi / 180, g = 9.81;
  Simulation sim = simulation_from_yaml(incline_scene(alpha_deg, mu));
  const int steps = 500;
  for (int k = 0; k < steps; ++k) sim.step();
  const double t = steps * 0.001;
  const auto& p = sim.state().particles;
  // downhill unit vector and the rotation axis of rolling downhill
  const double dx = -std::cos(a), dz = -std::sin(a);
  const double accel = (p.vx[0] * dx + p.vz[0] * dz) / t;
  const double angular_accel = p.wy[0] / t;  // rolling downhill (towards -x) turns about -y
  const bool rolls = std::tan(a) <= 3.5 * mu;
  const double expected = rolls ? 5.0 / 7.0 * g * std::sin(a) : g * (std::sin(a) - mu * std::cos(a));
  const double expected_angular = rolls ? -expected / 1.0 : -2.5 * mu * g * std::cos(a) / 1.0;
  std::printf("incline %.0f deg, mu %.1f (%s): a = %.6f (expected %.6f), alpha_dot = %.6f (expected %.6f)\n",
              alpha_deg, mu, rolls ? "rolls" : "slides", accel, expected, angular_accel, expected_angular);
  EXPECT_NEAR(accel, expected, 0.005 * expected) << (rolls ? "rolling" : "sliding");
  EXPECT_NEAR(angular_accel, expected_angular, 0.005 * std::abs(expected_angular));
  // it stays on the plane
  EXPECT_LT(sim.state().max_overlap, 1e-9);
  EXPECT_NEAR(p.x[0] * -std::sin(a) + p.z[0] * std::cos(a), 1.0, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(TwoAnglesEachRegime, Incline,
                         ::testing::Values(InclineCase{20, 0.3}, InclineCase{40, 0.3},   // tan <= 1.05: rolls
                                           InclineCase{50, 0.3}, InclineCase{65, 0.3}),  // tan > 1.05: slides
                         [](const ::testing::TestParamInfo<InclineCase>& info) {
                           return "alpha" + std::to_string(int(info.param.alpha_deg)) + "deg";
                         });

TEST(Column, ContactForcesCarryTheWeightAbove) {
  std::ostringstream s;
  s << "name: column\ndomain: {min: [-5, -5, 0], max: [5, 5, 40]}\ngravity: [0, 0, -9.81]\n"
    << "particles: {density: 1000, list: [";
  for (int k = 0; k < 10; ++k) s << (k ? ", " : "") << "[0, 0, " << 1 + 2 * k << ", 1]";
  s << "]}\nwalls: [{name: floor, point: [0, 0, 0], normal: [0, 0, 1]}]\n"
    << "solver: {tolerance: 1e-10, max_iterations: 5000}\ntime: {dt: 0.001, steps: 100}\n";
  Simulation sim = simulation_from_yaml(s.str());
  for (int k = 0; k < 50; ++k) sim.step();
  const auto& st = sim.state();
  const double m = 1000 * 4.0 / 3.0 * std::numbers::pi, g = 9.81, tol = 1e-8;
  ASSERT_EQ(st.contacts.size(), 9u);
  ASSERT_EQ(st.wall_contacts.size(), 1u);
  // grain-grain contact between heights z and z+2: it carries the grains above z+1
  for (std::size_t c = 0; c < st.contacts.size(); ++c) {
    const auto& p = st.particles;
    const double zlow = std::min(p.z[st.contacts.i[c]], p.z[st.contacts.j[c]]);
    const int above = 10 - int(std::lround((zlow - 1) / 2)) - 1;
    const double force = std::abs(st.contacts.rz[c]) / st.dt;
    std::printf("column: contact below %d grains carries %.12g m g\n", above, force / (m * g));
    EXPECT_NEAR(force, above * m * g, 10 * tol * 10 * m * g) << "contact below " << above << " grains";
  }
  EXPECT_NEAR(st.wall_contacts.rz[0] / st.dt, 10 * m * g, 10 * tol * 10 * m * g);
  for (std::size_t k = 0; k < 10; ++k) {
    EXPECT_LT(std::abs(st.particles.vz[k]), 1e-9);
    EXPECT_NEAR(st.particles.z[k], 1.0 + 2.0 * std::lround((st.particles.z[k] - 1) / 2), 1e-9);
  }
}

TEST(Drop, InelasticImpactStopsAtContact) {
  Simulation sim = simulation_from_yaml(
      "name: drop\ndomain: {min: [-5, -5, 0], max: [5, 5, 20]}\ngravity: [0, 0, -9.81]\n"
      "particles: {density: 1000, list: [[0, 0, 3.2, 1]]}\n"
      "walls: [{name: floor, point: [0, 0, 0], normal: [0, 0, 1]}]\n"
      "time: {dt: 0.001, steps: 2000}\n");
  int impact = -1;
  double worst = 0;
  for (int k = 0; k < 1500; ++k) {
    sim.step();
    const auto& st = sim.state();
    worst = std::max(worst, st.max_overlap);
    if (impact < 0 && st.wall_contacts.size() == 1 && st.wall_contacts.rz[0] > 0) impact = k;
    if (impact >= 0 && k > impact) {
      EXPECT_LT(std::abs(st.particles.vz[0]), 1e-12) << "step " << k;
    }
  }
  // free fall from 2.2 above contact takes sqrt(2 h / g) = 0.67 s
  EXPECT_NEAR(impact * 0.001, std::sqrt(2 * 2.2 / 9.81), 0.002);
  std::printf("drop: impact at step %d, max overlap %.3e R, final height %.15f\n", impact, worst,
              sim.state().particles.z[0]);
  EXPECT_LT(worst, 1e-3);
  EXPECT_NEAR(sim.state().particles.z[0], 1.0, 1e-12);
}

}  // namespace
