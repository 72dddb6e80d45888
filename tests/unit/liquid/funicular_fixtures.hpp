#pragma once
// Hand-built packings for the tests of the funicular liquid (test_funicular_liquid.cpp,
// test_funicular_motion.cpp): the bridge table at theta = 5 deg, the chapter's parameters, and
// grains of radius 1 whose pore network is triangulated as in a run.
#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "wetcd/liquid/bridge_law.hpp"
#include "wetcd/liquid/bridge_table.hpp"
#include "wetcd/liquid/funicular/funicular_liquid.hpp"
#include "wetcd/pores/triangulation.hpp"

namespace wetcd::test_funicular {

using funicular::FunicularLiquid;

constexpr double kPi = std::numbers::pi;
constexpr double kTheta = 5 * kPi / 180;

inline std::shared_ptr<const liquid::BridgeLaw> table_law() {
  static std::shared_ptr<const liquid::BridgeLaw> law = [] {
    scene::LiquidSpec L;
    L.surface_tension = 1;
    L.contact_angle = kTheta;
    L.table_force = true;
    L.max_bridge_volume = 0.057;
    auto table = std::make_shared<const liquid::BridgeTable>(
        liquid::BridgeTable::read(std::string(WETCD_SOURCE_DIR) + "/data/bridge_table.h5"));
    return std::make_shared<const liquid::BridgeLaw>(L, table);
  }();
  return law;
}

inline funicular::Parameters parameters() {
  funicular::Parameters p;
  p.surface_tension = 1;
  p.contact_angle = kTheta;
  p.epsilon = 0.07;
  p.drainage_lambda = 0.15;
  p.film_conductance = 0;
  p.max_events = 100000;
  return p;
}

// Grains of radius 1 (and small closing grains) in an open box; the network of their centres.
struct Packing {
  std::vector<Vec3> x;
  std::vector<double> r;
  std::unique_ptr<FunicularLiquid> liquid(funicular::Parameters par = parameters()) const {
    return std::make_unique<FunicularLiquid>(network(), r, table_law(), par);
  }
  static Domain box() {
    Domain d;
    d.lo = {-20, -20, -20}, d.hi = {20, 20, 20};
    return d;
  }
  pores::PoreNetwork network() const {
    std::vector<double> xs, ys, zs;
    for (const Vec3& p : x) xs.push_back(p.x), ys.push_back(p.y), zs.push_back(p.z);
    pores::TriangulationInput in;
    in.x = xs, in.y = ys, in.z = zs, in.radius = r;
    in.domain = box();
    in.image_shell = 8;
    return pores::build_pore_network(in);
  }
  double gap(std::uint32_t i, std::uint32_t j) const { return norm(x[j] - x[i]) - r[i] - r[j]; }
  funicular::BridgeSite site(std::uint32_t i, std::uint32_t j) const {
    return {i, j, gap(i, j), liquid::pair_radius(r[i], r[j])};
  }
};

// Grain 0 at the origin, grains 1 and 2 at distance 2 at +-alpha from the x axis, two small
// grains far above and below close the network.
inline Packing trimer(double alpha_deg) {
  const double a = alpha_deg * kPi / 180, c = 2 * std::cos(a), s = 2 * std::sin(a);
  return {{{0, 0, 0}, {c, s, 0}, {c, -s, 0}, {c / 3 * 2, 0, 4}, {c / 3 * 2, 0, -4}}, {1, 1, 1, 0.1, 0.1}};
}

}  // namespace wetcd::test_funicular
