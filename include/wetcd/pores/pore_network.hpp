#pragma once
// The pore network of a sphere packing (chapter Sec. 3.3.1): the Delaunay triangulation of the
// sphere centres. Each tetrahedral cell is a pore body, each triangular face a pore throat.
// Stored as structures of arrays; cells and faces are open to per-cell / per-face liquid state
// (the pressure model keeps its own arrays indexed like these).
//
// Vertices are the triangulated points: a grain's centre, a periodic image of it (shifted by a
// multiple of the box lengths), or its mirror image across a wall plane. A cell references its
// four vertices; every vertex knows the grain (local particle index) it stands for.
#include <array>
#include <cstdint>
#include <vector>

#include "wetcd/core/vec3.hpp"

namespace wetcd::pores {

// WallFoot: the foot of a grain's perpendicular on a wall plane (radius 0), the vertex through
// which cells touch a wall (docs/PORES.md, Geometry: walls). Mirrors never belong to kept cells.
enum class VertexKind : std::uint8_t { Grain = 0, PeriodicImage = 1, WallMirror = 2, WallFoot = 3 };

// Cell flags (bit set).
enum CellFlag : std::uint8_t {
  kWallAdjacent = 1,    // one vertex at least is a wall foot (the cell touches a wall)
  kLocallyOwned = 2,    // this rank built the cell (build_pore_network(in, comm); on one rank:
                        // every cell; every rank holds the whole network)
  kBoundaryBottom = 4,  // touches the lowest layer along the front axis (entry or exit cells)
  kBoundaryTop = 8,     // touches the highest layer along the front axis
};

constexpr std::int64_t kNoCell = -1;  // face on the outside of the network (a wall, the hull)

struct PoreNetwork {
  // --- vertices (points of the triangulation)
  std::vector<std::uint32_t> vertex_grain;  // local particle index the vertex stands for
  std::vector<VertexKind> vertex_kind;
  std::vector<double> vx, vy, vz;  // vertex position (image or mirror positions included)
  std::vector<double> vradius;     // sphere radius at the vertex (= the grain's radius; 0 at a
                                   // wall foot)
  // How the vertex derives from its grain's centre, per axis (what moving grains need):
  // vertex_label[v][a] is the copy along axis a: on a periodic axis the image index k
  // (x + k L), on an axis closed by walls the reflection index j (even j: x + j H, odd j:
  // mirrored, 2 lo - x + (j + 1) H; one wall: -1 / +1 mirrored across the lower / upper wall),
  // 0 on the grain itself. vertex_projection[v][a] is -1 / +1 where the vertex is the grain's
  // foot on the lower / upper wall of axis a (the coordinate is then the wall's), 0 elsewhere.
  std::vector<std::array<std::int8_t, 3>> vertex_label;
  std::vector<std::array<std::int8_t, 3>> vertex_projection;

  // --- cells (pore bodies), every kept cell of the network (on every rank)
  std::vector<std::array<std::uint32_t, 4>> cell_vertex;  // vertex indices, positively oriented
  // cell_face[c][k]: the face opposite vertex k of cell c (index into the face arrays)
  std::vector<std::array<std::uint32_t, 4>> cell_face;
  std::vector<double> cell_volume;  // tetrahedron volume
  std::vector<double> pore_volume;  // free volume: tetrahedron minus the four sphere sectors
  std::vector<double> cx, cy, cz;   // cell centre: equidistant point of the four centres,
                                    // projected onto the nearest face when outside the cell
  std::vector<std::uint8_t> cell_flags;

  // --- faces (pore throats)
  // face_cell[f] = {a, b}: the two cells sharing the face, b = kNoCell on the outside.
  std::vector<std::array<std::int64_t, 2>> face_cell;
  std::vector<std::array<std::uint32_t, 3>> face_vertex;  // vertex indices of the triangle
  std::vector<double> face_area;  // triangle area
  std::vector<double> free_area;  // triangle minus the three circular sectors
  std::vector<double> r_c;        // inscribed circle radius (see docs/PORES.md for the reading)
  std::vector<double> r_e;        // radius of the circle of equal free area, sqrt(free_area/pi)
  std::vector<double> r_eff;      // (r_c + r_e) / 2  (Bryant et al.)
  std::vector<double> length;     // l_ij: distance between the two cell centres (0 on the outside)
  std::vector<std::uint8_t> rc_fallback;  // 1 where the inscribed circle had no solution
  std::size_t closed_throats = 0;  // faces with free_area <= 0 (overlapping circles): r_e = 0

  std::size_t cells() const { return cell_vertex.size(); }
  std::size_t faces() const { return face_cell.size(); }
  std::size_t vertices() const { return vertex_grain.size(); }
  Vec3 vertex(std::uint32_t v) const { return {vx[v], vy[v], vz[v]}; }
  Vec3 centre(std::size_t c) const { return {cx[c], cy[c], cz[c]}; }
};

// Hagen-Poiseuille conductance of a throat, Eq. 12: g = pi r_eff^4 / (8 eta l).
inline double conductance(double r_eff, double viscosity, double length) {
  constexpr double kPi = 3.14159265358979323846;
  const double r2 = r_eff * r_eff;
  return kPi * r2 * r2 / (8.0 * viscosity * length);
}

}  // namespace wetcd::pores
