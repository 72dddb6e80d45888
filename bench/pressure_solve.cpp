// Pressure solve benchmark: the pore pressure system (pores::PressureSystem) on the Delaunay
// graph of random points in the unit cube, one unknown per finite cell, a coupling across every
// finite face, conductances log-uniform over five decades; cells touching the bottom 5 % in z
// are Dirichlet cells at p = 0, those touching the top 5 % at p = 1. For each target cell count,
// times assembly, solver setup and solve for (a) the defaults, CG + BoomerAMG, and (b) the same
// with -pressure_pc_type gamg. Every rank triangulates the same points and owns a contiguous
// slice of the unknowns.
//   mpirun -n R build/bench_pressure_solve [CELLS ...] [PETSc options, e.g. -log_view]
// CELLS defaults to 1e4 1e5 1e6 (targets; a random Delaunay graph has about 6.4 cells a point).
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <mpi.h>
#include <petscsys.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "wetcd/pores/pressure_system.hpp"

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CellBase = CGAL::Triangulation_cell_base_with_info_3<std::int64_t, Kernel>;
using Tds = CGAL::Triangulation_data_structure_3<CGAL::Triangulation_vertex_base_3<Kernel>, CellBase>;
using Delaunay = CGAL::Delaunay_triangulation_3<Kernel, Tds>;

// A throat's conductance from its two cells' indices: the same on both sides and on every rank.
double face_uniform(std::int64_t a, std::int64_t b, std::uint64_t salt) {  // in [0, 1)
  std::uint64_t h = (std::uint64_t(std::min(a, b)) * 0x9E3779B97F4A7C15ull ^ std::uint64_t(std::max(a, b))) + salt;
  h ^= h >> 30, h *= 0xBF58476D1CE4E5B9ull, h ^= h >> 27, h *= 0x94D049BB133111EBull, h ^= h >> 31;
  return double(h >> 11) * 0x1.0p-53;
}
double face_conductance(std::int64_t a, std::int64_t b) { return std::pow(10.0, -5.0 * face_uniform(a, b, 0)); }
// The next step's conductance: the same throat, its meniscus geometry changed by a factor in [0.5, 2].
double changed_conductance(std::int64_t a, std::int64_t b) {
  return face_conductance(a, b) * std::pow(2.0, 2.0 * face_uniform(a, b, 77) - 1.0);
}

struct Problem {
  std::int64_t finite_cells = 0, unknowns = 0, begin = 0, owned = 0;
  std::vector<wetcd::pores::Coupling> couplings;
  std::vector<double> changed_g;  // per coupling, for the second (pattern-reusing) solve
  double triangulation_seconds = 0;
};

Problem build_problem(std::int64_t target_cells, MPI_Comm comm) {
  int rank = 0, ranks = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &ranks);
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t points = std::size_t(std::max<std::int64_t>(target_cells / 6.4, 8));
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Kernel::Point_3> p;
  p.reserve(points);
  for (std::size_t i = 0; i < points; ++i) {
    const double x = u(rng), y = u(rng), z = u(rng);
    p.emplace_back(x, y, z);
  }
  Delaunay dt(p.begin(), p.end());

  // Cell kinds: 0 unknown, 1 Dirichlet p = 0 (bottom), 2 Dirichlet p = 1 (top).
  Problem pr;
  std::vector<Delaunay::Cell_handle> unknown_cell;
  std::vector<std::uint8_t> kind;
  std::vector<std::int64_t> unknown_of;  // finite cell index -> unknown index or -1
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) {
    double zmin = 1, zmax = 0;
    for (int k = 0; k < 4; ++k) {
      zmin = std::min(zmin, c->vertex(k)->point().z());
      zmax = std::max(zmax, c->vertex(k)->point().z());
    }
    c->info() = pr.finite_cells++;
    const std::uint8_t k = zmin < 0.05 ? 1 : zmax > 0.95 ? 2 : 0;
    kind.push_back(k);
    unknown_of.push_back(k == 0 ? std::int64_t(unknown_cell.size()) : -1);
    if (k == 0) unknown_cell.push_back(c);
  }
  pr.unknowns = std::int64_t(unknown_cell.size());
  pr.begin = pr.unknowns * rank / ranks;
  pr.owned = pr.unknowns * (rank + 1) / ranks - pr.begin;
  for (std::int64_t i = pr.begin; i < pr.begin + pr.owned; ++i) {
    const auto c = unknown_cell[std::size_t(i)];
    for (int k = 0; k < 4; ++k) {
      const auto n = c->neighbor(k);
      if (dt.is_infinite(n)) continue;  // hull face: no flow
      const double g = face_conductance(c->info(), n->info());
      const std::uint8_t nk = kind[std::size_t(n->info())];
      if (nk == 0)
        pr.couplings.push_back({i, unknown_of[std::size_t(n->info())], g, 0});
      else
        pr.couplings.push_back({i, wetcd::pores::kDirichletNeighbour, g, nk == 2 ? 1.0 : 0.0});
      pr.changed_g.push_back(changed_conductance(c->info(), n->info()));
    }
  }
  pr.triangulation_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return pr;
}

void run(const Problem& pr, const char* label, int ranks, int rank) {
  wetcd::pores::PressureSystem system(MPI_COMM_WORLD);
  system.assemble(pr.begin, pr.owned, pr.couplings);
  std::vector<double> p(std::size_t(pr.owned), 0.0);
  const auto r = system.solve(p);
  // Same throats, new conductances (a following time step): the pattern is reused, the
  // hierarchy rebuilt, the solve warm started from the previous pressures.
  std::vector<wetcd::pores::Coupling> changed = pr.couplings;
  for (std::size_t k = 0; k < changed.size(); ++k) changed[k].g = pr.changed_g[k];
  system.assemble(pr.begin, pr.owned, changed);
  const auto again = system.solve(p);
  double assemble = r.assemble_seconds, reassemble = again.assemble_seconds;
  MPI_Allreduce(MPI_IN_PLACE, &assemble, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, &reassemble, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  if (rank == 0)
    std::printf("%-10s %5d %9lld %9lld %8.3f %8.3f %8.3f %5d %9.1e | %8.3f %8.3f %8.3f %5d\n", label, ranks,
                (long long)pr.finite_cells, (long long)pr.unknowns, assemble, r.setup_seconds, r.solve_seconds,
                r.iterations, r.residual_norm / r.rhs_norm, reassemble, again.setup_seconds, again.solve_seconds,
                again.iterations);
}

}  // namespace

int main(int argc, char** argv) {
  PetscInitialize(&argc, &argv, nullptr, nullptr);
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  std::vector<std::int64_t> targets;
  for (int i = 1; i < argc && argv[i][0] != '-'; ++i) targets.push_back(std::int64_t(std::atof(argv[i])));
  if (targets.empty()) targets = {10000, 100000, 1000000};
  if (rank == 0)
    std::printf("%-10s %5s %9s %9s %8s %8s %8s %5s %9s | %8s %8s %8s %5s\n", "config", "ranks", "cells", "unknowns",
                "assem_s", "setup_s", "solve_s", "its", "rel_res", "reasm_s", "setup_s", "solve_s", "its");
  for (const std::int64_t target : targets) {
    const Problem pr = build_problem(target, MPI_COMM_WORLD);
    if (rank == 0) std::printf("# %lld target cells: triangulation %.2f s\n", (long long)target, pr.triangulation_seconds);
    run(pr, "cg+boomer", ranks, rank);
    PetscOptionsSetValue(nullptr, "-pressure_pc_type", "gamg");
    run(pr, "cg+gamg", ranks, rank);
    PetscOptionsClearValue(nullptr, "-pressure_pc_type");
    std::fflush(stdout);
  }
  PetscFinalize();
  return 0;
}
