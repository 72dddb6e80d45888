#pragma once
// Packing generator (chapter Sec. 4): random sequential addition of spheres into a region,
// then, if a solid fraction is requested, growth of all radii by one common factor while
// frictionless Contact Dynamics moves the grains apart (each growth step is a quasi-static
// projection: velocities start at zero, the gap term removes the overlaps the growth made).
#include <cstdint>
#include <iosfwd>
#include <vector>

#include "wetcd/core/domain.hpp"
#include "wetcd/core/vec3.hpp"
#include "wetcd/core/wall.hpp"
#include "wetcd/scene/scene.hpp"

namespace wetcd::packing {

struct Packing {
  std::vector<Vec3> position;
  std::vector<double> radius;
  double solid_fraction = 0;         // grain volume / region volume
  double max_overlap = 0;            // largest overlap after growth, length
  std::uint64_t growth_steps = 0;    // projection steps while growing
  std::uint64_t relaxation_steps = 0;  // projection steps at the final radii
};

// Throws InputError when the spheres do not fit by random sequential addition or the
// requested solid fraction cannot be reached. `log` (rank 0 only) receives progress lines.
Packing generate_packing(const scene::GenerateSpec& spec, const Domain& domain, const std::vector<Wall>& walls,
                         const std::string& scene_file, std::ostream* log);

}  // namespace wetcd::packing
