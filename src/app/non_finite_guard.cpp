#include "wetcd/app/non_finite_guard.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <initializer_list>

#include "wetcd/core/errors.hpp"

namespace wetcd {

std::size_t first_non_finite(std::span<const double> values) {
  // All exponent bits set: infinity or NaN. Integer ops, so that the compiler vectorises the pass.
  constexpr std::uint64_t exponent = 0x7ff0000000000000ull;
  std::uint64_t bad = 0;
  for (double v : values) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    bad |= (bits & exponent) == exponent;
  }
  if (!bad) return values.size();
  for (std::size_t k = 0; k < values.size(); ++k)
    if (!std::isfinite(values[k])) return k;
  return values.size();
}

namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

std::string NonFiniteGuard::find(const SimulationState& s) const {
  const Particles& p = s.particles;
  auto grain = [&](std::size_t k) {
    return "grain " + std::to_string(p.id[k]) + (k >= p.owned ? " (ghost copy)" : "");
  };
  auto pair = [&](std::uint32_t i, std::uint32_t j) {
    return "grains " + std::to_string(p.id[i]) + " and " + std::to_string(p.id[j]);
  };
  // The first non-finite value over a list of (name, array); `where(k)` names entry k's owner.
  using Fields = std::initializer_list<std::pair<const char*, const std::vector<double>*>>;
  auto first_in = [](Fields fields, auto&& where) -> std::string {
    for (const auto& [name, values] : fields) {
      const std::size_t k = first_non_finite(*values);
      if (k < values->size()) return std::string(name) + " " + number((*values)[k]) + " of " + where(k);
    }
    return "";
  };
  const ContactSet& c = s.contacts;
  const WallContactSet& w = s.wall_contacts;
  const BridgeSet& b = s.bridges;
  std::string found = first_in({{"x position", &p.x}, {"y position", &p.y}, {"z position", &p.z},
                                {"x velocity", &p.vx}, {"y velocity", &p.vy}, {"z velocity", &p.vz},
                                {"x angular velocity", &p.wx}, {"y angular velocity", &p.wy},
                                {"z angular velocity", &p.wz}, {"film volume", &p.film}},
                               grain);
  if (found.empty())
    found = first_in({{"contact gap", &c.gap}, {"contact normal (x)", &c.nx}, {"contact normal (y)", &c.ny},
                      {"contact normal (z)", &c.nz}, {"contact impulse (x)", &c.rx}, {"contact impulse (y)", &c.ry},
                      {"contact impulse (z)", &c.rz}, {"cohesive impulse", &c.cohesion}},
                     [&](std::size_t k) { return pair(c.i[k], c.j[k]); });
  if (found.empty())
    found = first_in({{"wall contact gap", &w.gap}, {"wall contact normal (x)", &w.nx},
                      {"wall contact normal (y)", &w.ny}, {"wall contact normal (z)", &w.nz},
                      {"wall contact impulse (x)", &w.rx},
                      {"wall contact impulse (y)", &w.ry}, {"wall contact impulse (z)", &w.rz}},
                     [&](std::size_t k) { return grain(w.particle[k]) + " on wall '" + s.walls[w.wall[k]].name + "'"; });
  if (found.empty())
    found = first_in({{"bridge volume", &b.volume}, {"bridge gap", &b.gap}, {"capillary force", &b.force},
                      {"bridge pressure", &b.pressure}},
                     [&](std::size_t k) { return "the bridge between " + pair(b.i[k], b.j[k]); });
  if (!found.empty()) return found;
  for (const Wall& wall : s.walls) {
    const std::pair<const char*, Vec3> wall_fields[] = {
        {"position", wall.point}, {"velocity", wall.velocity}, {"force", wall.force}};
    for (const auto& [name, v] : wall_fields)
      for (int a = 0; a < 3; ++a)
        if (!std::isfinite(v[a])) return std::string(name) + " " + number(v[a]) + " of wall '" + wall.name + "'";
  }
  for (const ExtraFiniteCheck& extra : extra_) {
    std::string found = extra();
    if (!found.empty()) return found;
  }
  return "";
}

void NonFiniteGuard::check(const SimulationState& s, const std::string& stage) const {
  const std::string found = comm_.first_non_empty(find(s));
  if (!found.empty())
    throw RuntimeFailure("non-finite " + found + " after stage " + stage + " of step " + std::to_string(s.step + 1));
}

}  // namespace wetcd
