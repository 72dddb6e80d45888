#include "wetcd/app/wall_controls.hpp"

#include "wetcd/contact/wall_shapes.hpp"

namespace wetcd {

namespace {

void configure_kinematic(const scene::WallSpec&, const scene::Scene&, Wall& w) { w.control = Wall::Control::Kinematic; }

void configure_stress(const scene::WallSpec& ws, const scene::Scene&, Wall& w) {
  w.control = Wall::Control::Stress;
  w.stress = ws.stress;
  w.mass = ws.mass;  // 0: the total grain mass, resolved once the grains exist
  // w.area, the wall box's present cross-section, is set by WallBox::measure (make_walls, and
  // every step before advance_stress).
  // the normal part of the velocity is free; start it at rest
  w.velocity = w.velocity - dot(w.velocity, w.normal) * w.normal;
}

// The load's impulse over the step goes into the free normal velocity (the contact solve
// then takes the grains' reaction).
void advance_stress(Wall& w, double dt) { w.velocity = w.velocity + (dt * w.stress * w.area / w.mass) * w.normal; }

std::vector<WallControlEntry>& registry() {
  static std::vector<WallControlEntry> entries = {
      {"kinematic", "moves with walls[].velocity", [](const scene::WallSpec&) { return true; }, configure_kinematic,
       nullptr},
      {"stress", "holds walls[].stress along its normal (a body of the contact solve, walls[].mass)",
       [](const scene::WallSpec& ws) { return ws.stress_controlled; }, configure_stress, advance_stress},
      strain_rate_control(),
  };
  return entries;
}

}  // namespace

const std::vector<WallControlEntry>& wall_controls() { return registry(); }

void register_wall_control(WallControlEntry entry) { registry().push_back(std::move(entry)); }

const WallControlEntry& wall_control_for(const scene::WallSpec& spec) {
  const auto& r = registry();
  for (auto it = r.rbegin(); it != r.rend(); ++it)
    if (it->selects(spec)) return *it;
  return r.front();
}

Wall make_wall(const scene::WallSpec& ws, const scene::Scene& s) {
  Wall w;
  w.name = ws.name;
  w.point = ws.point;
  w.normal = ws.normal;
  w.velocity = ws.velocity;
  w.friction = ws.friction;
  w.initial_point = ws.point;
  w.shape = find_wall_shape(ws.shape);  // (the scene checked the name)
  wall_shapes()[w.shape].configure(ws, w);
  const WallControlEntry& control = wall_control_for(ws);
  control.configure(ws, s, w);
  w.advance = control.advance;
  return w;
}

}  // namespace wetcd
