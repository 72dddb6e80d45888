#include "wetcd/contact/wall_shapes.hpp"

namespace wetcd {

const std::vector<WallShapeEntry>& wall_shapes() {
  // One line per shape; the plane first (the default of Wall::shape).
  static const std::vector<WallShapeEntry> shapes = {
      plane_wall_shape(),
      cylinder_wall_shape(),
  };
  return shapes;
}

int find_wall_shape(const std::string& name) {
  const auto& s = wall_shapes();
  for (std::size_t k = 0; k < s.size(); ++k)
    if (s[k].name == name) return int(k);
  return -1;
}

}  // namespace wetcd
