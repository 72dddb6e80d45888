// PressureScaling: the AMG pressure solve's iteration count does not grow with the problem size
// (issue 4, test 4). The graph is the Delaunay triangulation of random points in the unit cube
// (as in bench/pressure_solve.cpp): one unknown per finite cell, a coupling across every finite
// face, conductances log-uniform over five decades, cells touching z < 0.05 held at p = 0 and
// those touching z > 0.95 at p = 1. For about 1e4, 1e5 and 1e6 cells, the default solver (CG +
// BoomerAMG, rtol 1e-10) starts from zero; the largest iteration count may be at most 1.5 times
// the smallest. Rank-count agnostic: every rank triangulates the same points and owns a
// contiguous slice of the unknowns.
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <gtest/gtest.h>
#include <mpi.h>
#include <petscsys.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "wetcd/pores/pressure_system.hpp"

namespace {

using wetcd::pores::Coupling;
using wetcd::pores::kDirichletNeighbour;
using wetcd::pores::PressureSolveResult;
using wetcd::pores::PressureSystem;

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Tds = CGAL::Triangulation_data_structure_3<CGAL::Triangulation_vertex_base_3<Kernel>,
                                                 CGAL::Triangulation_cell_base_with_info_3<std::int64_t, Kernel>>;
using Delaunay = CGAL::Delaunay_triangulation_3<Kernel, Tds>;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A throat's conductance in [1e-5, 1], from its two cells' indices: the same seen from either
// cell and on every rank.
double throat_conductance(std::int64_t a, std::int64_t b) {
  std::uint64_t h = std::uint64_t(std::min(a, b)) * 0x9E3779B97F4A7C15ull ^ std::uint64_t(std::max(a, b));
  h ^= h >> 30, h *= 0xBF58476D1CE4E5B9ull, h ^= h >> 27, h *= 0x94D049BB133111EBull, h ^= h >> 31;
  return std::pow(10.0, -5.0 * double(h >> 11) * 0x1.0p-53);
}

struct Problem {
  std::int64_t cells = 0, unknowns = 0, begin = 0, owned = 0;
  std::vector<Coupling> couplings;  // of the owned rows
};

Problem delaunay_problem(std::size_t points, MPI_Comm comm) {
  int rank = 0, ranks = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &ranks);
  std::mt19937_64 rng(20240404);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Kernel::Point_3> pts;
  pts.reserve(points);
  for (std::size_t i = 0; i < points; ++i) {
    const double x = u(rng), y = u(rng), z = u(rng);
    pts.emplace_back(x, y, z);
  }
  const Delaunay dt(pts.begin(), pts.end());

  Problem pr;
  std::vector<std::int8_t> fixed;        // per finite cell: -1 unknown, 0 at p = 0, 1 at p = 1
  std::vector<std::int64_t> unknown_of;  // per finite cell: unknown index or -1
  std::vector<Delaunay::Cell_handle> unknown_cell;
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) {
    double zmin = 1, zmax = 0;
    for (int k = 0; k < 4; ++k) {
      zmin = std::min(zmin, c->vertex(k)->point().z());
      zmax = std::max(zmax, c->vertex(k)->point().z());
    }
    c->info() = pr.cells++;
    fixed.push_back(zmin < 0.05 ? 0 : zmax > 0.95 ? 1 : -1);
    unknown_of.push_back(fixed.back() < 0 ? std::int64_t(unknown_cell.size()) : -1);
    if (fixed.back() < 0) unknown_cell.push_back(c);
  }
  pr.unknowns = std::int64_t(unknown_cell.size());
  pr.begin = pr.unknowns * rank / ranks;
  pr.owned = pr.unknowns * (rank + 1) / ranks - pr.begin;
  pr.couplings.reserve(std::size_t(4 * pr.owned));
  for (std::int64_t i = pr.begin; i < pr.begin + pr.owned; ++i) {
    const auto c = unknown_cell[std::size_t(i)];
    for (int k = 0; k < 4; ++k) {
      const auto n = c->neighbor(k);
      if (dt.is_infinite(n)) continue;  // hull face: no flow
      const std::size_t j = std::size_t(n->info());
      const double g = throat_conductance(c->info(), n->info());
      if (fixed[j] < 0)
        pr.couplings.push_back({i, unknown_of[j], g, 0.0});
      else
        pr.couplings.push_back({i, kDirichletNeighbour, g, double(fixed[j])});
    }
  }
  return pr;
}

double max_over_ranks(double v) {
  MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return v;
}

TEST(PressureScaling, AmgIterationsFlatFrom1e4To1e6Cells) {
  PetscBool up = PETSC_FALSE;
  PetscInitialized(&up);
  if (!up) {  // left running, as in test_pressure_system.cpp
    ASSERT_EQ(PetscInitializeNoArguments(), 0);
  }
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);

  // A random 3-D Delaunay triangulation has about 6.7 finite cells per point.
  std::vector<int> iterations;
  for (const double target_cells : {1e4, 1e5, 1e6}) {
    SCOPED_TRACE(target_cells);
    const auto t0 = std::chrono::steady_clock::now();
    const Problem pr = delaunay_problem(std::size_t(target_cells / 6.7), MPI_COMM_WORLD);
    const double build_s = max_over_ranks(seconds_since(t0));
    // Every rank must have built the same graph.
    std::int64_t lo = pr.unknowns, hi = pr.unknowns;
    MPI_Allreduce(MPI_IN_PLACE, &lo, 1, MPI_INT64_T, MPI_MIN, MPI_COMM_WORLD);
    MPI_Allreduce(MPI_IN_PLACE, &hi, 1, MPI_INT64_T, MPI_MAX, MPI_COMM_WORLD);
    ASSERT_EQ(lo, hi);

    PressureSystem system(MPI_COMM_WORLD);  // defaults: CG + BoomerAMG, rtol 1e-10
    system.assemble(pr.begin, pr.owned, pr.couplings);
    std::vector<double> p(std::size_t(pr.owned), 0.0);
    const PressureSolveResult r = system.solve(p);
    const double assemble_s = max_over_ranks(r.assemble_seconds), setup_s = max_over_ranks(r.setup_seconds),
                 solve_s = max_over_ranks(r.solve_seconds);
    if (rank == 0)
      std::printf("[PressureScaling] ranks %d cells %8lld unknowns %8lld: %3d iterations, rel. residual %.2e; "
                  "build %.2f s, assemble %.2f s, setup %.2f s, solve %.2f s\n",
                  ranks, (long long)pr.cells, (long long)pr.unknowns, r.iterations, r.residual_norm / r.rhs_norm,
                  build_s, assemble_s, setup_s, solve_s);
    EXPECT_GT(int(r.reason), 0);
    EXPECT_GT(r.rhs_norm, 0.0);
    EXPECT_LE(r.residual_norm, 1e-10 * r.rhs_norm * 1.0001);
    iterations.push_back(r.iterations);
  }
  const int most = *std::max_element(iterations.begin(), iterations.end());
  const int fewest = *std::min_element(iterations.begin(), iterations.end());
  if (rank == 0) std::printf("[PressureScaling] iterations max / min = %d / %d\n", most, fewest);
  ASSERT_GT(fewest, 0);
  EXPECT_LE(double(most), 1.5 * double(fewest));
}

}  // namespace
