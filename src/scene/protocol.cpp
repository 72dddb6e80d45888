#include "wetcd/scene/protocol.hpp"

#include <cstdio>

namespace wetcd::scene {

const std::vector<std::string>& phase_key_list() {
  // What drives a run rather than what the sample is: how the walls move and what they hold,
  // the friction (frictionless compaction, then mu), the time step, the solver, the output and
  // the liquid's source (condensation, evaporation, injection).
  static const std::vector<std::string> keys = {
      "contact.friction",   "walls[].velocity", "walls[].angular_velocity", "walls[].stress", "walls[].strain_rate", "walls[].mass",
      "walls[].friction",   "time.dt",          "time.max_step_displacement", "solver.*",       "output.*",            "liquid.source.*"};
  return keys;
}

bool is_phase_key(const std::string& table_path) {
  for (const std::string& key : phase_key_list()) {
    if (key.size() > 2 && key.compare(key.size() - 2, 2, ".*") == 0) {
      const std::string section = key.substr(0, key.size() - 2);
      if (table_path == section || table_path.compare(0, section.size() + 1, section + ".") == 0) return true;
    } else if (table_path == key) {
      return true;
    }
  }
  return false;
}

std::string describe(const PhaseEnd& end) {
  char buf[160];
  switch (end.kind) {
    case PhaseEnd::Kind::Steps: std::snprintf(buf, sizeof buf, "steps %llu", (unsigned long long)end.steps); break;
    case PhaseEnd::Kind::Time: std::snprintf(buf, sizeof buf, "time %.6g", end.value); break;
    case PhaseEnd::Kind::SolidFraction: std::snprintf(buf, sizeof buf, "solid_fraction >= %.6g", end.value); break;
    case PhaseEnd::Kind::KineticEnergy: std::snprintf(buf, sizeof buf, "kinetic_energy <= %.6g", end.value); break;
    case PhaseEnd::Kind::AxialStrain: std::snprintf(buf, sizeof buf, "axial_strain >= %.6g", end.value); break;
    case PhaseEnd::Kind::WallPosition:
      std::snprintf(buf, sizeof buf, "wall %s at position %.6g", end.wall.c_str(), end.value);
      break;
  }
  return buf;
}

}  // namespace wetcd::scene
