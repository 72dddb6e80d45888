#pragma once
// Geometry of one pore body (tetrahedron of four spheres) and one pore throat (triangle of three
// circles), for unequal radii (chapter Sec. 3.3.1 and 3.4). Free functions so that each formula
// can be tested on hand-made cells; compute_geometry() applies them to a whole network.
#include "wetcd/core/vec3.hpp"
#include "wetcd/pores/pore_network.hpp"

namespace wetcd::pores {

double tetrahedron_volume(Vec3 a, Vec3 b, Vec3 c, Vec3 d);  // unsigned
// Solid angle of the tetrahedron at vertex a (Van Oosterom & Strackee 1983).
double solid_angle(Vec3 a, Vec3 b, Vec3 c, Vec3 d);
// Tetrahedron minus the four sphere sectors cut by the solid angles at the vertices.
double free_pore_volume(const std::array<Vec3, 4>& p, const std::array<double, 4>& r);
// Triangle minus the three circular sectors of the spheres' great circles in the face plane.
double throat_free_area(const std::array<Vec3, 3>& p, const std::array<double, 3>& r);
// Radius of the inscribed circle of the throat: the circle in the face plane tangent to the three
// circles (radius r_i about p_i) from outside. `fallback` is set where no such circle exists and
// the documented substitute is returned.
double throat_inscribed_radius(const std::array<Vec3, 3>& p, const std::array<double, 3>& r, bool& fallback);
// The point equidistant from the four centres, projected onto the nearest face if outside.
Vec3 cell_centre(const std::array<Vec3, 4>& p);

// Face f seen from its two cells: its local index in face_cell[f][0] (ka) and in face_cell[f][1]
// (kb; a cell beside its own periodic image holds the face twice, kb is then the other index),
// and the lattice shift that brings the far cell's copy of the face onto the near cell's (the
// difference of the two copies' centroids; 0 away from periodic faces). kb = -1 on the outside.
struct FaceSides {
  int ka = -1, kb = -1;
  Vec3 shift;
};
FaceSides face_sides(const PoreNetwork& net, std::size_t f);

// The geometry of throat f (the cell centres must be set): the one computation both
// compute_geometry() and the distributed build use.
struct ThroatGeometry {
  double area = 0, free_area = 0, r_c = 0, r_e = 0, r_eff = 0;
  double length = 0;  // between the cell centres (0 on the outside)
  bool rc_fallback = false;
};
ThroatGeometry throat_geometry(const PoreNetwork& net, std::size_t f);
// Sizes the per-face geometry arrays to net.faces() and zeroes closed_throats.
void resize_throat_arrays(PoreNetwork& net);
// Stores g as face f's geometry (counting a closed throat, free area <= 0).
void set_throat_geometry(PoreNetwork& net, std::size_t f, const ThroatGeometry& g);

// Fills cell_volume, pore_volume, cx/cy/cz, face_area, free_area, r_c, r_e, r_eff, length,
// rc_fallback for every cell and face of the network (vertex positions and radii given).
void compute_geometry(PoreNetwork& net);

}  // namespace wetcd::pores
