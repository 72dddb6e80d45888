#pragma once
// Builds the pore network (Delaunay triangulation of the sphere centres, CGAL) of a set of
// spheres in a box. Periodic axes: image points within `image_shell` of each periodic face are
// added, and of every periodic class of cells exactly one is kept (its centroid inside the box),
// so no cell is a flat sliver on a convex hull. Walls: grains within `image_shell` of a wall are
// mirrored across its plane, and the feet of the grains next to the wall are added on the plane
// (mirrors alone leave cospherical polytopes that straddle the wall, docs/PORES.md); the cells on
// the grains' side are kept, those with a foot flagged kWallAdjacent, and they tile the box
// between the walls exactly. Their faces on a wall plane are outside faces (kNoCell).
#include <cstddef>
#include <span>
#include <vector>

#include "wetcd/core/domain.hpp"
#include "wetcd/core/vec3.hpp"
#include "wetcd/pores/pore_network.hpp"

namespace wetcd::pores {

struct WallPlane {
  Vec3 point;
  Vec3 normal;  // unit, pointing into the grains' side
};

struct TriangulationInput {
  std::span<const double> x, y, z, radius;  // sphere centres (inside the box) and radii
  Domain domain;                            // box and periodic axes
  std::vector<WallPlane> walls;             // planar walls (each normal to an axis)
  double image_shell = 0;                   // width of the image / mirror layer (length units)
  int front_axis = 2;                       // axis of the kBoundaryBottom/Top flags
  double boundary_layer = 0;                // cells with a vertex this close to the lowest /
                                            // highest grain along front_axis get the flags
};

// Triangulates and fills every geometric field of the network (volumes, areas, radii, centres,
// lengths). Throws InputError when the points are degenerate (fewer than four, all coplanar).
PoreNetwork build_pore_network(const TriangulationInput& in);

}  // namespace wetcd::pores
