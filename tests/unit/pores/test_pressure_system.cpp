// PressureSystem: the distributed pore pressure system (chapter Sec. 3.4, Eq. 9-12), against
// closed forms (series resistances) and an independent sparse Cholesky solve (Eigen). Every test
// is rank-count agnostic: each rank builds the same global graph from the same seed and owns a
// contiguous slice of it, so `mpirun -n 2 unit_tests --gtest_filter='PressureSystem*'` checks the
// distributed assembly and solve against the same references.
#include <gtest/gtest.h>
#include <mpi.h>
#include <petscksp.h>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "wetcd/core/errors.hpp"
#include "wetcd/pores/pressure_system.hpp"

namespace {

using wetcd::pores::Coupling;
using wetcd::pores::kDirichletNeighbour;
using wetcd::pores::PressureSystem;

// test_main.cpp starts MPI only. PETSc is started once here and left running (PETSc does not own
// MPI then, and a later PetscFinalize by another test's session would be followed by this again).
void ensure_petsc() {
  PetscBool up = PETSC_FALSE;
  PetscInitialized(&up);
  if (!up) {
    ASSERT_EQ(PetscInitializeNoArguments(), 0);
  }
}

// Sets a PETSc option for the scope, so that a failing assertion does not leak it into later tests.
struct ScopedOption {
  ScopedOption(const char* name, const char* value) : name_(name) { PetscOptionsSetValue(nullptr, name, value); }
  ~ScopedOption() { PetscOptionsClearValue(nullptr, name_); }
  ScopedOption(const ScopedOption&) = delete;
  ScopedOption& operator=(const ScopedOption&) = delete;
  const char* name_;
};

struct Slice {
  std::int64_t begin = 0, count = 0;
  bool owns(std::int64_t i) const { return i >= begin && i < begin + count; }
};

Slice slice_of(std::int64_t n, MPI_Comm comm) {
  int rank = 0, ranks = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &ranks);
  const std::int64_t b = n * rank / ranks, e = n * (rank + 1) / ranks;
  return {b, e - b};
}

double max_over_ranks(double v, MPI_Comm comm = MPI_COMM_WORLD) {
  MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_MAX, comm);
  return v;
}
double sum_over_ranks(double v, MPI_Comm comm = MPI_COMM_WORLD) {
  MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_SUM, comm);
  return v;
}

// An undirected conductance graph with Dirichlet neighbours: what the pore network hands over.
struct Graph {
  std::int64_t nodes = 0;
  std::vector<std::array<std::int64_t, 2>> edge;  // i < j
  std::vector<double> edge_g;
  std::vector<std::int64_t> dirichlet_node;
  std::vector<double> dirichlet_g, dirichlet_p;
  std::vector<double> source;  // per node, empty = none
};

double log_uniform(std::mt19937_64& rng, double decades) {
  return std::pow(10.0, -decades * std::uniform_real_distribution<double>(0, 1)(rng));
}

// Random 3-D graph: nodes uniform in the unit cube, each linked to its 6 to 10 nearest
// neighbours (links symmetrised), conductances log-uniform over five decades; nodes with x < 0.1
// see a reservoir at p = 1, with x > 0.9 one at p = 0, and 1 % of the others a Dirichlet
// neighbour of random pressure (like front cells whose menisci fix their pressure).
Graph random_graph(std::int64_t nodes, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> x(nodes), y(nodes), z(nodes);
  for (std::int64_t i = 0; i < nodes; ++i) x[i] = u(rng), y[i] = u(rng), z[i] = u(rng);
  std::set<std::array<std::int64_t, 2>> links;
  std::vector<std::pair<double, std::int64_t>> by_distance(nodes);
  for (std::int64_t i = 0; i < nodes; ++i) {
    for (std::int64_t j = 0; j < nodes; ++j) {
      const double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
      by_distance[j] = {j == i ? 1e300 : dx * dx + dy * dy + dz * dz, j};
    }
    const int k = 6 + int(rng() % 5);
    std::partial_sort(by_distance.begin(), by_distance.begin() + k, by_distance.end());
    for (int m = 0; m < k; ++m) {
      const std::int64_t j = by_distance[m].second;
      links.insert({std::min(i, j), std::max(i, j)});
    }
  }
  Graph g;
  g.nodes = nodes;
  for (const auto& l : links) {
    g.edge.push_back(l);
    g.edge_g.push_back(log_uniform(rng, 5));
  }
  for (std::int64_t i = 0; i < nodes; ++i) {
    double p = -1;
    if (x[i] < 0.1)
      p = 1;
    else if (x[i] > 0.9)
      p = 0;
    else if (u(rng) < 0.01)
      p = u(rng);
    if (p < 0) continue;
    g.dirichlet_node.push_back(i);
    g.dirichlet_g.push_back(log_uniform(rng, 5));
    g.dirichlet_p.push_back(p);
  }
  return g;
}

// Every connected group of nodes must touch a Dirichlet neighbour, else the system is singular.
bool every_component_anchored(const Graph& g) {
  std::vector<std::int64_t> parent(g.nodes);
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](std::int64_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (const auto& e : g.edge) parent[root(e[0])] = root(e[1]);
  std::vector<char> anchored(g.nodes, 0);
  for (std::int64_t n : g.dirichlet_node) anchored[root(n)] = 1;
  for (std::int64_t i = 0; i < g.nodes; ++i)
    if (!anchored[root(i)]) return false;
  return true;
}

// The couplings of the owned rows, each throat listed from each owned side.
std::vector<Coupling> couplings_of(const Graph& g, Slice s) {
  std::vector<Coupling> c;
  for (std::size_t k = 0; k < g.edge.size(); ++k) {
    const auto [i, j] = g.edge[k];
    if (s.owns(i)) c.push_back({i, j, g.edge_g[k], 0});
    if (s.owns(j)) c.push_back({j, i, g.edge_g[k], 0});
  }
  for (std::size_t k = 0; k < g.dirichlet_node.size(); ++k)
    if (s.owns(g.dirichlet_node[k]))
      c.push_back({g.dirichlet_node[k], kDirichletNeighbour, g.dirichlet_g[k], g.dirichlet_p[k]});
  return c;
}

std::vector<double> sources_of(const Graph& g, Slice s) {
  if (g.source.empty()) return {};
  return {g.source.begin() + s.begin, g.source.begin() + s.begin + s.count};
}

// Independent reference: the same Laplacian assembled by triplets, sparse LDL^T (Eigen).
std::vector<double> reference_pressures(const Graph& g) {
  std::vector<Eigen::Triplet<double>> t;
  Eigen::VectorXd b = Eigen::VectorXd::Zero(g.nodes);
  for (std::size_t k = 0; k < g.edge.size(); ++k) {
    const auto [i, j] = g.edge[k];
    const double c = g.edge_g[k];
    t.emplace_back(i, i, c);
    t.emplace_back(j, j, c);
    t.emplace_back(i, j, -c);
    t.emplace_back(j, i, -c);
  }
  for (std::size_t k = 0; k < g.dirichlet_node.size(); ++k) {
    const std::int64_t i = g.dirichlet_node[k];
    t.emplace_back(i, i, g.dirichlet_g[k]);
    b[i] += g.dirichlet_g[k] * g.dirichlet_p[k];
  }
  for (std::size_t i = 0; i < g.source.size(); ++i) b[std::int64_t(i)] += g.source[i];
  Eigen::SparseMatrix<double> a(g.nodes, g.nodes);
  a.setFromTriplets(t.begin(), t.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(a);
  EXPECT_EQ(ldlt.info(), Eigen::Success);
  const Eigen::VectorXd p = ldlt.solve(b);
  return {p.data(), p.data() + p.size()};
}

// max |p - p_ref| over the owned slice / max |p_ref|, the largest over the ranks.
double relative_deviation(const std::vector<double>& owned, const std::vector<double>& reference, Slice s) {
  double dev = 0, scale = 0;
  for (std::int64_t i = 0; i < s.count; ++i) dev = std::max(dev, std::abs(owned[i] - reference[s.begin + i]));
  for (double r : reference) scale = std::max(scale, std::abs(r));
  return max_over_ranks(dev) / scale;
}

// Net flux out of the unknowns into the Dirichlet neighbours, and the total inflow from them.
std::pair<double, double> dirichlet_fluxes(const Graph& g, Slice s, const std::vector<double>& owned) {
  double net_out = 0, inflow = 0;
  for (std::size_t k = 0; k < g.dirichlet_node.size(); ++k) {
    const std::int64_t i = g.dirichlet_node[k];
    if (!s.owns(i)) continue;
    const double q = g.dirichlet_g[k] * (owned[i - s.begin] - g.dirichlet_p[k]);  // out of cell i
    net_out += q;
    if (q < 0) inflow -= q;
  }
  return {sum_over_ranks(net_out), sum_over_ranks(inflow)};
}

std::vector<double> solve_graph(const Graph& g, MPI_Comm comm, double rtol = 1e-10,
                                wetcd::pores::PressureSolveResult* result_out = nullptr) {
  const Slice s = slice_of(g.nodes, comm);
  PressureSystem system(wetcd::parallel::Communicator(comm), "pressure_", rtol);
  system.assemble(s.begin, s.count, couplings_of(g, s), sources_of(g, s));
  std::vector<double> p(s.count, 0.0);
  const auto result = system.solve(p);
  if (result_out) *result_out = result;
  return p;
}

// (1) A chain of cells between two reservoirs: resistances in series. With p_L on the left of
// cell 0 through g_0, g_k between cells k-1 and k, and p_R on the right of cell n-1 through g_n,
// the flux is Q = (p_L - p_R) / sum_k 1/g_k and p_i = p_L - Q sum_{k<=i} 1/g_k.
TEST(PressureSystem, ChainMatchesSeriesResistances) {
  ensure_petsc();
  const std::int64_t n = 100;
  const double p_left = 2.5, p_right = -0.5;
  std::mt19937_64 rng(11);
  std::vector<double> g(n + 1);
  for (double& c : g) c = log_uniform(rng, 5);
  const Slice s = slice_of(n, MPI_COMM_WORLD);
  std::vector<Coupling> couplings;
  for (std::int64_t i = s.begin; i < s.begin + s.count; ++i) {
    if (i == 0)
      couplings.push_back({i, kDirichletNeighbour, g[0], p_left});
    else
      couplings.push_back({i, i - 1, g[i], 0});
    if (i == n - 1)
      couplings.push_back({i, kDirichletNeighbour, g[n], p_right});
    else
      couplings.push_back({i, i + 1, g[i + 1], 0});
  }
  // The pressure error is about cond(A) * rtol, and cond(A) grows like n^2 g_max / g_min on a chain
  // (~1e9 here): ask the solver for 1e-13 (measured with the default 1e-10: 1e-8 deviation).
  PressureSystem system(wetcd::parallel::Communicator(MPI_COMM_WORLD), "pressure_", 1e-13);
  system.assemble(s.begin, s.count, couplings);
  EXPECT_EQ(system.global_unknowns(), n);
  std::vector<double> p(s.count, 0.0);
  const auto result = system.solve(p);
  double resistance = 0;
  for (double c : g) resistance += 1 / c;
  const double q = (p_left - p_right) / resistance;
  double dev = 0, cumulative = 0;
  for (std::int64_t i = 0; i < n; ++i) {
    cumulative += 1 / g[i];
    if (s.owns(i)) dev = std::max(dev, std::abs(p[i - s.begin] - (p_left - q * cumulative)));
  }
  // Measured: 7.6e-11 relative on 1 rank, 4.8e-11 on 2 ranks (11 iterations).
  EXPECT_LT(max_over_ranks(dev) / std::abs(p_left), 1e-9);
  EXPECT_LE(result.residual_norm, 1e-13 * result.rhs_norm);
}

// (2) A random 3-D graph, conductances over five decades, against sparse LDL^T.
TEST(PressureSystem, RandomGraphMatchesSparseCholesky) {
  ensure_petsc();
  const Graph g = random_graph(2000, 5);
  ASSERT_TRUE(every_component_anchored(g));
  wetcd::pores::PressureSolveResult result;
  const std::vector<double> p = solve_graph(g, MPI_COMM_WORLD, 1e-10, &result);
  const double dev = relative_deviation(p, reference_pressures(g), slice_of(g.nodes, MPI_COMM_WORLD));
  // Measured: 5.9e-11 relative on 1 rank, 8.4e-11 on 2 ranks (12 iterations on both).
  EXPECT_LT(dev, 1e-8);
  EXPECT_EQ(result.reason, KSP_CONVERGED_RTOL);
  EXPECT_LE(result.residual_norm, 1e-10 * result.rhs_norm);
  EXPECT_FALSE(result.pattern_reused);
}

// (3) Volume conservation: without sources the Dirichlet neighbours' net flux vanishes (the
// interior fluxes cancel pairwise); with sources s_i it equals sum_i s_i.
TEST(PressureSystem, InflowEqualsOutflow) {
  ensure_petsc();
  Graph g = random_graph(2000, 6);
  const Slice s = slice_of(g.nodes, MPI_COMM_WORLD);
  {
    const std::vector<double> p = solve_graph(g, MPI_COMM_WORLD);
    const auto [net_out, inflow] = dirichlet_fluxes(g, s, p);
    ASSERT_GT(inflow, 0);
    // Measured: 2.0e-11 on 1 rank, 9.8e-12 on 2 ranks.
    EXPECT_LT(std::abs(net_out) / inflow, 1e-10);
  }
  std::mt19937_64 rng(3);
  g.source.assign(g.nodes, 0.0);
  double injected = 0;
  for (double& src : g.source) injected += src = 1e-3 * std::uniform_real_distribution<double>(-0.2, 1)(rng);
  const std::vector<double> p = solve_graph(g, MPI_COMM_WORLD);
  const auto [net_out, inflow] = dirichlet_fluxes(g, s, p);
  // Measured: 1.5e-11 on 1 rank, 2.2e-12 on 2; pressures 2.9e-10 (1 rank), 7.9e-11 (2 ranks) from LDL^T.
  EXPECT_LT(std::abs(net_out - injected) / injected, 1e-10);
  EXPECT_LT(relative_deviation(p, reference_pressures(g), s), 1e-8);
}

// (4) Warm start: solving again from the converged pressures stops at once; re-assembling the
// same couplings keeps the matrix; new conductances on the same throats reuse the pattern and
// give the new solution; a changed set of throats rebuilds.
TEST(PressureSystem, WarmStartAndPatternReuse) {
  ensure_petsc();
  Graph g = random_graph(2000, 7);
  const Slice s = slice_of(g.nodes, MPI_COMM_WORLD);
  PressureSystem system(wetcd::parallel::Communicator(MPI_COMM_WORLD));
  system.assemble(s.begin, s.count, couplings_of(g, s));
  std::vector<double> p(s.count, 0.0);
  const auto cold = system.solve(p);
  EXPECT_GT(cold.iterations, 2);
  const auto warm = system.solve(p);
  // Measured: 0 iterations (the initial residual already meets rtol ||b||).
  EXPECT_LE(warm.iterations, 1);
  system.assemble(s.begin, s.count, couplings_of(g, s));
  const auto again = system.solve(p);
  EXPECT_TRUE(again.pattern_reused);
  EXPECT_LE(again.iterations, 1);

  std::mt19937_64 rng(8);
  for (double& c : g.edge_g) c *= std::pow(10.0, std::uniform_real_distribution<double>(-1, 1)(rng));
  system.assemble(s.begin, s.count, couplings_of(g, s));
  const auto new_values = system.solve(p);
  EXPECT_TRUE(new_values.pattern_reused);
  // Measured: 6.8e-11 on 1 rank, 1.3e-10 on 2 ranks (11 warm-started iterations on both).
  EXPECT_LT(relative_deviation(p, reference_pressures(g), s), 1e-8);

  Graph thinned = g;  // drop every tenth throat
  thinned.edge.clear();
  thinned.edge_g.clear();
  for (std::size_t k = 0; k < g.edge.size(); ++k)
    if (k % 10 != 3) thinned.edge.push_back(g.edge[k]), thinned.edge_g.push_back(g.edge_g[k]);
  g = thinned;
  ASSERT_TRUE(every_component_anchored(g));
  system.assemble(s.begin, s.count, couplings_of(g, s));
  const auto rebuilt = system.solve(p);
  EXPECT_FALSE(rebuilt.pattern_reused);
  // Measured: 5.4e-11 on 1 rank, 2.0e-10 on 2 ranks.
  EXPECT_LT(relative_deviation(p, reference_pressures(g), s), 1e-8);
}

// (5) The options prefix reaches the solver: -pressure_pc_type jacobi replaces BoomerAMG (and
// needs many more iterations); a system with another prefix keeps the default.
TEST(PressureSystem, OptionsPrefixSelectsPreconditioner) {
  ensure_petsc();
  const Graph g = random_graph(2000, 9);
  wetcd::pores::PressureSolveResult amg, jacobi;
  solve_graph(g, MPI_COMM_WORLD, 1e-10, &amg);
  const Slice s = slice_of(g.nodes, MPI_COMM_WORLD);
  std::vector<double> p;
  PetscBool is_hypre = PETSC_FALSE;
  {
    const ScopedOption jacobi_option("-pressure_pc_type", "jacobi");
    p = solve_graph(g, MPI_COMM_WORLD, 1e-10, &jacobi);
    PressureSystem other(wetcd::parallel::Communicator(MPI_COMM_WORLD), "other_");
    other.assemble(s.begin, s.count, couplings_of(g, s));
    PC pc = nullptr;
    KSPGetPC(other.ksp(), &pc);
    PetscObjectTypeCompare(reinterpret_cast<PetscObject>(pc), PCHYPRE, &is_hypre);
  }
  // Measured: 11 iterations with BoomerAMG, 201 with Jacobi (1 and 2 ranks); Jacobi's pressures
  // 5.1e-10 from LDL^T.
  EXPECT_GT(jacobi.iterations, 3 * amg.iterations);
  EXPECT_TRUE(is_hypre);
  EXPECT_LT(relative_deviation(p, reference_pressures(g), s), 1e-8);
}

// (6) The partition does not matter: the system solved on all ranks with contiguous slices and
// the same system renumbered by a random permutation and solved by each rank alone agree within
// the solver tolerance (on one rank this still compares two different orderings).
TEST(PressureSystem, PartitionAndNumberingIndependent) {
  ensure_petsc();
  const Graph g = random_graph(2000, 10);
  const std::vector<double> distributed = solve_graph(g, MPI_COMM_WORLD);
  std::vector<std::int64_t> perm(g.nodes);
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), std::mt19937_64(12));
  Graph renumbered = g;
  for (auto& e : renumbered.edge) e = {std::min(perm[e[0]], perm[e[1]]), std::max(perm[e[0]], perm[e[1]])};
  for (auto& n : renumbered.dirichlet_node) n = perm[n];
  const std::vector<double> alone = solve_graph(renumbered, MPI_COMM_SELF);
  const Slice s = slice_of(g.nodes, MPI_COMM_WORLD);
  double dev = 0, scale = 0;
  for (std::int64_t i = 0; i < g.nodes; ++i) {
    scale = std::max(scale, std::abs(alone[perm[i]]));
    if (s.owns(i)) dev = std::max(dev, std::abs(distributed[i - s.begin] - alone[perm[i]]));
  }
  // Measured: 2.8e-10 on 1 rank, 1.1e-10 on 2 ranks.
  EXPECT_LT(max_over_ranks(dev) / scale, 1e-8);
}

// (7) Preconditioner reuse: a hierarchy kept from other values solves the new matrix to the same
// tolerance (against LDL^T and a fresh setup); a structural entry (g = 0) keeps the pattern and
// acts as a missing throat; the rebuild policy builds anew after a solve above the bound.
TEST(PressureSystem, ReusedPreconditionerMatchesFreshSetupAndRebuildsPastBound) {
  ensure_petsc();
  Graph g = random_graph(2000, 14);
  const Slice s = slice_of(g.nodes, MPI_COMM_WORLD);
  PressureSystem system(wetcd::parallel::Communicator(MPI_COMM_WORLD));
  system.set_preconditioner_reuse(1000);
  system.assemble(s.begin, s.count, couplings_of(g, s));
  std::vector<double> p(s.count, 0.0);
  const auto first = system.solve(p);
  EXPECT_TRUE(first.preconditioner_built);
  EXPECT_FALSE(first.preconditioner_reused);

  // every conductance by a factor in [0.5, 2], every tenth throat a structural zero (a throat
  // to a cell that is no unknown this time, as the imbibition's reuse path writes it)
  std::mt19937_64 rng(15);
  Graph changed = g, reference = g;
  reference.edge.clear();
  reference.edge_g.clear();
  for (std::size_t k = 0; k < g.edge.size(); ++k) {
    double& c = changed.edge_g[k];
    c *= std::pow(2.0, std::uniform_real_distribution<double>(-1, 1)(rng));
    if (k % 10 == 4) c = 0;
    else reference.edge.push_back(g.edge[k]), reference.edge_g.push_back(c);
  }
  ASSERT_TRUE(every_component_anchored(reference));
  system.assemble(s.begin, s.count, couplings_of(changed, s));
  const auto reused = system.solve(p);
  EXPECT_TRUE(reused.pattern_reused);
  EXPECT_TRUE(reused.preconditioner_reused);
  EXPECT_FALSE(reused.preconditioner_built);
  EXPECT_EQ(system.preconditioner_setups(), 1u);
  EXPECT_LE(reused.residual_norm, 1e-10 * reused.rhs_norm);
  const std::vector<double> fresh = solve_graph(reference, MPI_COMM_WORLD);
  // both within the solver tolerance (the error is about cond(A) rtol, as in test 2)
  EXPECT_LT(relative_deviation(p, reference_pressures(reference), s), 1e-8);
  EXPECT_LT(relative_deviation(p, [&] {
              std::vector<double> all(g.nodes, 0.0);  // the fresh solve's owned slice, gathered
              for (std::int64_t i = 0; i < s.count; ++i) all[s.begin + i] = fresh[i];
              MPI_Allreduce(MPI_IN_PLACE, all.data(), int(all.size()), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
              return all;
            }(), s),
            1e-8);

  // Bound 1: the kept hierarchy needs more, so the next solve builds one for its values.
  system.set_preconditioner_reuse(1);
  for (double& c : changed.edge_g) c *= 1.5;
  system.assemble(s.begin, s.count, couplings_of(changed, s));
  const auto over = system.solve(p);
  EXPECT_TRUE(over.preconditioner_reused);
  EXPECT_GT(over.iterations, 1);
  system.assemble(s.begin, s.count, couplings_of(changed, s));
  const auto rebuilt = system.solve(p);
  EXPECT_TRUE(rebuilt.preconditioner_built);
  EXPECT_FALSE(rebuilt.preconditioner_reused);
  EXPECT_EQ(system.preconditioner_setups(), 2u);
  // Bound 0: the policy is off, every assemble's values get their own hierarchy.
  system.set_preconditioner_reuse(0);
  system.assemble(s.begin, s.count, couplings_of(changed, s));
  EXPECT_TRUE(system.solve(p).preconditioner_built);
  EXPECT_EQ(system.preconditioner_setups(), 3u);
}

// Bad input throws InputError on every rank; a solver that runs out of iterations throws
// RuntimeFailure naming the reason.
TEST(PressureSystem, ReportsBadInputAndDivergence) {
  ensure_petsc();
  const Graph g = random_graph(300, 13);
  const Slice s = slice_of(g.nodes, MPI_COMM_WORLD);
  PressureSystem system(wetcd::parallel::Communicator(MPI_COMM_WORLD));
  auto c = couplings_of(g, s);
  auto bad = c;
  bad.front().g = -1;
  EXPECT_THROW(system.assemble(s.begin, s.count, bad), wetcd::InputError);
  bad = c;
  bad.front().row = g.nodes;  // nobody owns it
  EXPECT_THROW(system.assemble(s.begin, s.count, bad), wetcd::InputError);
  EXPECT_THROW(system.assemble(s.begin + 1, s.count, c), wetcd::InputError);  // gap in the ranges
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  bad = c;
  if (rank == ranks - 1) bad.back().g = std::nan("");  // one rank's fault stops every rank
  EXPECT_THROW(system.assemble(s.begin, s.count, bad), wetcd::InputError);
  std::vector<double> p(s.count, 0.0);
  EXPECT_THROW(system.solve(p), wetcd::InputError);  // nothing assembled yet

  {
    const ScopedOption max_it("-pressure_ksp_max_it", "2"), no_pc("-pressure_pc_type", "none");
    system.assemble(s.begin, s.count, c);  // the first successful assemble reads the options
  }
  try {
    system.solve(p);
    ADD_FAILURE() << "two unpreconditioned CG iterations cannot reach rtol 1e-10";
  } catch (const wetcd::RuntimeFailure& e) {
    EXPECT_NE(std::string(e.what()).find("DIVERGED_ITS"), std::string::npos) << e.what();
  }
}

}  // namespace
