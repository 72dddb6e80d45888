#pragma once
// Wall shapes by name (`walls[].shape: NAME`), one file each under src/contact/wall_shapes/ and
// one line each in src/contact/wall_shapes.cpp. A shape gives the contact detection one call
// per wall (never per contact): it appends that wall's contacts with the owned grains, each with
// its normal (from the wall into the grain), the wall's material velocity at the contact from
// its rotation about its axis, and the lever of the contact about that axis. The contact solve
// then treats every wall contact alike (contact/nlgs_solver.hpp).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "wetcd/core/contacts.hpp"
#include "wetcd/core/particles.hpp"
#include "wetcd/core/wall.hpp"
#include "wetcd/scene/scene.hpp"

namespace wetcd {

// fail(key suffix after "walls.K.", what): throws the scene's InputError naming file and key.
using WallKeyFail = std::function<void(const std::string& key, const std::string& what)>;

struct WallShapeEntry {
  std::string name;
  std::string summary;  // one line for `wetcd docs`
  // Checks the shape's keys of one walls[] item (defaults filled); calls fail on a bad one.
  void (*check)(const scene::WallSpec& spec, const WallKeyFail& fail) = nullptr;
  // Sets the shape's fields of a wall whose common fields are set (app/wall_controls.cpp).
  void (*configure)(const scene::WallSpec& spec, Wall& wall) = nullptr;
  // Appends to `out`, ascending in the grain, the contacts of wall `index` with the owned
  // grains whose surface gap is below `margin` (gap, normal, rotation velocity and lever; the
  // impulse zero). Pairs of an immobile grain and an immobile wall are left out.
  void (*detect)(const Wall& wall, std::uint32_t index, const Particles& p, double margin, WallContactSet& out) =
      nullptr;
  // Largest overlap (>= 0) at the present positions of the contacts of `out` with wall `index`.
  double (*max_overlap)(const Wall& wall, std::uint32_t index, const Particles& p, const WallContactSet& w) = nullptr;
  // Signed surface gap of a sphere (centre x, radius r) to the wall; +inf where it cannot touch
  // it (outside an annulus). The packing generator keeps its grains on the walls' sides.
  double (*gap)(const Wall& wall, const Vec3& x, double r) = nullptr;
  // The series' columns wall.NAME.position and wall.NAME.force (app/state_output.cpp).
  double (*series_position)(const Wall& wall) = nullptr;
  double (*series_load)(const Wall& wall) = nullptr;
};

// In registration order; entry 0 is the plane (Wall::shape's default).
const std::vector<WallShapeEntry>& wall_shapes();
// The index of the shape called `name`, or -1.
int find_wall_shape(const std::string& name);

// The shapes that have a file of their own, src/contact/wall_shapes/NAME.cpp.
WallShapeEntry plane_wall_shape();
WallShapeEntry cylinder_wall_shape();

}  // namespace wetcd
