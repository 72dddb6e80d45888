#pragma once
// The pore network of moving grains (issue 4; docs/PORES.md, "Moving grains"). Between rebuilds
// the network keeps its cells and follows the grains: every vertex moves with its grain (a
// mirror mirrored, a wall foot within its wall plane). Once some face is no longer locally
// Delaunay, or a cell has turned over, the network is rebuilt from the grains' positions and the
// liquid state is carried onto the new cells by locating the old cells' centroids in them.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "wetcd/core/domain.hpp"
#include "wetcd/core/vec3.hpp"
#include "wetcd/pores/pore_network.hpp"

namespace wetcd::pores {

// Moves every vertex by its grain's displacement (indexed like vertex_grain): along an axis on
// which the vertex is a mirror image the displacement changes sign, along an axis on which it
// is a wall foot it is dropped (walls do not move). `wall_axis[a]`: axis a is closed by walls.
// Vertex labels on other axes are periodic image indices, which move with the grain.
void displace_vertices(PoreNetwork& net, std::span<const Vec3> grain_displacement, std::array<bool, 3> wall_axis);

struct DelaunayCheck {
  std::size_t inverted = 0;  // cells whose signed volume is no longer positive
  std::size_t violated = 0;  // inner faces whose far vertex lies inside the cell's circumsphere
  double worst = 0;          // largest (R^2 - |q - c|^2) / R^2 over the faces
  bool holds() const { return inverted == 0 && violated == 0; }
};

// Local Delaunay test of every inner face (which, over a whole triangulation, is the global one):
// the vertex of the far cell opposite the face, brought next to the near cell by the shift
// between the face's two copies (periodic faces), must not be inside the near cell's
// circumsphere by more than `tolerance` R^2. Faces on a wall (kNoCell) are not tested: their
// far side is the mirror, which the feet keep symmetric.
DelaunayCheck check_delaunay(const PoreNetwork& net, double tolerance);

// Finds the cell of a network that contains a point (barycentric coordinates >= -1e-12), over
// the periodic copies of the point; where no cell contains it (a point off the network, e.g.
// beyond a wall after the grains moved), the cell whose barycentric coordinates are least
// negative among the cells binned near it, then the cell of the nearest centre. Built once per
// network; nothing allocates in locate().
class CellLocator {
 public:
  CellLocator(const PoreNetwork& net, const Domain& domain);
  std::uint32_t locate(Vec3 x) const;

 private:
  double min_barycentric(std::uint32_t c, Vec3 x) const;
  const PoreNetwork& net_;
  Domain domain_;
  Vec3 lo_;
  double inv_bin_ = 1;
  std::array<long, 3> bins_{1, 1, 1};
  std::vector<std::uint32_t> bin_start_, bin_cells_;  // CSR: cells overlapping each bin
};

// The centroid of cell c (mean of its four vertices).
inline Vec3 cell_centroid(const PoreNetwork& net, std::size_t c) {
  Vec3 s{};
  for (std::uint32_t v : net.cell_vertex[c]) s = s + net.vertex(v);
  return 0.25 * s;
}

}  // namespace wetcd::pores
