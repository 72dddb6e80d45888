#pragma once
// A pore-pressure test problem on the Delaunay cell graph of random points, shared by the
// pressure-solve benchmark (bench/pressure_solve.cpp) and the iteration-count test
// (tests/unit/test_pressure_scaling.cpp).
//
// `points` points uniform in the unit cube (std::mt19937_64 seeded with `seed`) are triangulated
// with CGAL. Every finite cell is a pore; a cell with a vertex below z = 0.05 is held at p = 0, one
// with a vertex above z = 0.95 at p = 1 (bottom wins when both hold), every other cell is an
// unknown, numbered as `order` says. Each finite face of an unknown cell is a throat (hull faces carry no flow); its
// conductance is log-uniform in [1e-5, 1], a hash of the two cells' indices, so that both sides
// and every rank see the same value. Every rank builds the same graph and owns a contiguous slice
// of the unknowns (unknowns * rank / ranks onwards).
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <mpi.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "wetcd/pores/pressure_system.hpp"

namespace wetcd::test_support {

// A number in [0, 1) from a throat's two cell indices (order-independent) and a salt.
inline double throat_uniform(std::int64_t a, std::int64_t b, std::uint64_t salt = 0) {
  std::uint64_t h = (std::uint64_t(std::min(a, b)) * 0x9E3779B97F4A7C15ull ^ std::uint64_t(std::max(a, b))) + salt;
  h ^= h >> 30, h *= 0xBF58476D1CE4E5B9ull, h ^= h >> 27, h *= 0x94D049BB133111EBull, h ^= h >> 31;
  return double(h >> 11) * 0x1.0p-53;
}

// Conductance in (1e-5, 1], log-uniform over five decades.
inline double throat_conductance(std::int64_t a, std::int64_t b) {
  return std::pow(10.0, -5.0 * throat_uniform(a, b));
}

struct RandomCellGraph {
  std::int64_t cells = 0;     // finite cells
  std::int64_t unknowns = 0;  // cells of unknown pressure (global)
  std::int64_t begin = 0, owned = 0;  // this rank's slice of the unknowns
  std::vector<pores::Coupling> couplings;  // of the owned rows, four (or fewer at the hull) a row
  // Per coupling, the finite-cell indices of its two cells (row's cell first): lets a caller derive
  // other conductances for the same throats.
  std::vector<std::array<std::int64_t, 2>> coupling_cells;
};

// How the unknowns are numbered (and so which cells a rank's contiguous slice holds):
//   triangulation: in CGAL's finite-cell iteration order, which is not spatially coherent: a
//     rank's slice is scattered over the cube (at 1e6 cells on two ranks 13 % of the couplings
//     between unknowns cross ranks, measured by bench_pressure_solve);
//   spatial: along a Z-order (Morton) curve of the cell centroids, so that a slice is a compact
//     region (0.5 % cross ranks; what a caller of PressureSystem should do, docs/PRESSURE_SOLVER.md).
enum class UnknownOrder { triangulation, spatial };

// Z-order key of a point of the unit cube, 20 bits per axis.
inline std::uint64_t morton_key(const double (&x)[3]) {
  std::uint64_t q[3], key = 0;
  for (int d = 0; d < 3; ++d) q[d] = std::uint64_t(std::clamp(x[d], 0.0, 1.0 - 1e-9) * double(1 << 20));
  for (int bit = 19; bit >= 0; --bit)
    for (int d = 2; d >= 0; --d) key = (key << 1) | ((q[d] >> bit) & 1u);
  return key;
}

inline RandomCellGraph random_cell_graph(std::size_t points, std::uint64_t seed, MPI_Comm comm,
                                         UnknownOrder order = UnknownOrder::spatial) {
  using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Tds = CGAL::Triangulation_data_structure_3<CGAL::Triangulation_vertex_base_3<Kernel>,
                                                   CGAL::Triangulation_cell_base_with_info_3<std::int64_t, Kernel>>;
  using Delaunay = CGAL::Delaunay_triangulation_3<Kernel, Tds>;

  int rank = 0, ranks = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &ranks);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Kernel::Point_3> pts;
  pts.reserve(points);
  for (std::size_t i = 0; i < points; ++i) {
    const double x = u(rng), y = u(rng), z = u(rng);  // named, so the draw order is fixed
    pts.emplace_back(x, y, z);
  }
  const Delaunay dt(pts.begin(), pts.end());

  RandomCellGraph g;
  std::vector<std::int8_t> fixed;        // per finite cell: -1 unknown, 0 at p = 0, 1 at p = 1
  std::vector<std::int64_t> unknown_of;  // per finite cell: unknown index or -1
  std::vector<typename Delaunay::Cell_handle> unknown_cell;
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) {
    double zmin = 1, zmax = 0;
    for (int k = 0; k < 4; ++k) {
      zmin = std::min(zmin, c->vertex(k)->point().z());
      zmax = std::max(zmax, c->vertex(k)->point().z());
    }
    c->info() = g.cells++;
    fixed.push_back(zmin < 0.05 ? 0 : zmax > 0.95 ? 1 : -1);
    unknown_of.push_back(fixed.back() < 0 ? std::int64_t(unknown_cell.size()) : -1);
    if (fixed.back() < 0) unknown_cell.push_back(c);
  }
  if (order == UnknownOrder::spatial) {
    std::vector<std::pair<std::uint64_t, typename Delaunay::Cell_handle>> keyed;
    keyed.reserve(unknown_cell.size());
    for (const auto& c : unknown_cell) {
      double centre[3] = {0, 0, 0};
      for (int k = 0; k < 4; ++k)
        for (int d = 0; d < 3; ++d) centre[d] += 0.25 * c->vertex(k)->point()[d];
      keyed.emplace_back(morton_key(centre), c);
    }
    std::stable_sort(keyed.begin(), keyed.end(), [](const auto& l, const auto& r) { return l.first < r.first; });
    for (std::size_t i = 0; i < keyed.size(); ++i) {
      unknown_cell[i] = keyed[i].second;
      unknown_of[std::size_t(keyed[i].second->info())] = std::int64_t(i);
    }
  }
  g.unknowns = std::int64_t(unknown_cell.size());
  g.begin = g.unknowns * rank / ranks;
  g.owned = g.unknowns * (rank + 1) / ranks - g.begin;
  g.couplings.reserve(std::size_t(4 * g.owned));
  g.coupling_cells.reserve(std::size_t(4 * g.owned));
  for (std::int64_t i = g.begin; i < g.begin + g.owned; ++i) {
    const auto c = unknown_cell[std::size_t(i)];
    for (int k = 0; k < 4; ++k) {
      const auto n = c->neighbor(k);
      if (dt.is_infinite(n)) continue;  // hull face: no flow
      const std::size_t j = std::size_t(n->info());
      const double cond = throat_conductance(c->info(), n->info());
      if (fixed[j] < 0)
        g.couplings.push_back({i, unknown_of[j], cond, 0.0});
      else
        g.couplings.push_back({i, pores::kDirichletNeighbour, cond, double(fixed[j])});
      g.coupling_cells.push_back({c->info(), n->info()});
    }
  }
  return g;
}

}  // namespace wetcd::test_support
