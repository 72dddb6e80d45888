#pragma once
// The scene keys a liquid model declares (its block of the parameter table), how it reads
// them into scene::LiquidSpec, and its part of the reference `wetcd docs` prints. Named in the
// model's line of src/liquid/model_registry.cpp.
#include <string>
#include <vector>

#include "wetcd/scene/parameter_table.hpp"
#include "wetcd/scene/scene.hpp"

namespace wetcd {

std::vector<scene::Parameter> pendular_parameters();
void read_pendular_keys(const scene::LiquidKeys& keys, scene::LiquidSpec& spec);
std::string pendular_reference();
// The bridge table (liquid.bridge_table) must cover liquid.contact_angle and liquid.max_bridge_volume:
// checked when the scene is read, so that `wetcd check` refuses what a run would. Reads the table
// (HDF5: only where MPI is up; `wetcd check` starts it for these scenes).
void check_bridge_table_covers(const scene::LiquidKeys& keys, const scene::LiquidSpec& spec);

}  // namespace wetcd
