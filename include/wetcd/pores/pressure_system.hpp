#pragma once
// The linear pressure system of the saturated pores (chapter Sec. 3.4, Eq. 9-12), distributed
// over the ranks and solved by PETSc: CG preconditioned by BoomerAMG (hypre, with settings for
// 3-D cell graphs) unless the options database says otherwise (docs/PRESSURE_SOLVER.md).
//
// Unknowns are the pressures p_i of saturated cells whose pressure is not fixed. The flux through
// throat ij is q_ij = g_ij (p_i - p_j); every unknown cell balances its fluxes against its source,
//   sum_j g_ij (p_i - p_j) = s_i,
// where j runs over unknown neighbours and over Dirichlet neighbours (reservoir cells, front cells
// whose menisci fix the pressure), whose p_j moves to the right-hand side. The matrix is the graph
// Laplacian with the Dirichlet rows eliminated: symmetric, and positive definite when every
// connected group of unknowns touches a Dirichlet neighbour.
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <petscksp.h>

#include "wetcd/parallel/communicator.hpp"
#include "wetcd/pores/petsc_handle.hpp"

namespace wetcd::pores {

using OwnedMat = UniqueHandle<PetscTraits<Mat, MatDestroy>>;
using OwnedVec = UniqueHandle<PetscTraits<Vec, VecDestroy>>;
using OwnedKsp = UniqueHandle<PetscTraits<KSP, KSPDestroy>>;

// --- input ---------------------------------------------------------------------------------------
constexpr std::int64_t kDirichletNeighbour = -1;

// One directed coupling of an owned unknown `row` (global index) through a throat of conductance
// g > 0, to the unknown `col` (global index, on any rank) or, with col = kDirichletNeighbour, to a
// cell of fixed pressure `dirichlet_pressure`. A throat between two unknowns is listed once from
// each side, by the rank owning that side. Repeated (row, col) pairs add up (parallel throats).
struct Coupling {
  std::int64_t row = 0;
  std::int64_t col = kDirichletNeighbour;
  double g = 0;
  double dirichlet_pressure = 0;
};

struct PressureSolveResult {
  int iterations = 0;
  double residual_norm = 0;  // ||b - A p||_2, recomputed from the returned pressures
  double rhs_norm = 0;       // ||b||_2 (the reference of the relative tolerance)
  KSPConvergedReason reason = KSP_CONVERGED_ITERATING;
  double assemble_seconds = 0;  // of the last assemble()
  double setup_seconds = 0;     // KSPSetUp: preconditioner (AMG hierarchy) construction
  double solve_seconds = 0;     // KSPSolve
  // The same two as CPU time of this process (the slowest rank's): less sensitive to other jobs
  // on the cores than the wall times above, which they do not replace.
  double setup_cpu_seconds = 0;
  double solve_cpu_seconds = 0;
  bool pattern_reused = false;  // the last assemble() kept the matrix and solver objects
  // This solve used a preconditioner built for earlier matrix values (set_preconditioner_reuse);
  // false when it was built for this matrix (at this solve or at an earlier one on it).
  bool preconditioner_reused = false;
  bool preconditioner_built = false;  // KSPSetUp built the preconditioner during this solve
};

// --- the system ------------------------------------------------------------------------------
class PressureSystem {
 public:
  // Collective on comm. `relative_tolerance`: ||b - A p|| <= rtol ||b|| (unpreconditioned norm, so
  // the stopping test means the same for every preconditioner); -<prefix>ksp_rtol overrides.
  explicit PressureSystem(const parallel::Communicator& comm, std::string options_prefix = "pressure_",
                          double relative_tolerance = 1e-10);
  PressureSystem(const PressureSystem&) = delete;
  PressureSystem& operator=(const PressureSystem&) = delete;
  PressureSystem(PressureSystem&&) = default;
  PressureSystem& operator=(PressureSystem&&) = default;
  ~PressureSystem() = default;

  // Takes effect at the next assemble() that rebuilds the solver, and for solves since then
  // unless the options database sets -<prefix>ksp_rtol.
  void set_relative_tolerance(double rtol);

  // Preconditioner reuse (docs/PRESSURE_SOLVER.md). 0 (the default): every solve after an
  // assemble() builds the preconditioner (AMG hierarchy) from the new values. N > 0: an
  // assemble() that keeps the nonzero pattern also keeps the preconditioner built for earlier
  // values, and CG solves the new matrix with it (to the same tolerance); after a solve with such
  // a preconditioner that took more than N iterations, the next solve builds it anew, and a solve
  // with it that does not converge is repeated at once with a new one. Takes effect at the next
  // assemble().
  void set_preconditioner_reuse(int rebuild_iterations);
  int preconditioner_reuse() const { return reuse_bound_; }
  // Preconditioner constructions (KSPSetUp that built one) since this system was made.
  std::uint64_t preconditioner_setups() const { return setups_; }

  // Collective. This rank owns the unknowns [row_begin, row_begin + n_owned); the ranges of the
  // ranks are contiguous in rank order and start at 0. Every coupling has row in the owned range.
  // `sources` is empty or has n_owned entries: volume per time injected into the cell (s_i > 0
  // pushes liquid out through its throats). Keeps the matrix and the KSP when this rank's and
  // every other rank's nonzero pattern is unchanged, rebuilds both (and rereads the options)
  // otherwise. Throws InputError (on every rank) for a coupling out of range, a non-positive or
  // non-finite conductance or source, an owned row without couplings, or non-contiguous ranges.
  // A coupling to an unknown with g = 0 is a structural entry: it holds its place in the
  // pattern (value 0), so that a caller whose set of active couplings changes can keep the
  // pattern, and with it a reused preconditioner.
  // After a throw the system keeps its previous assembly.
  void assemble(std::int64_t row_begin, std::int64_t n_owned, std::span<const Coupling> couplings,
                std::span<const double> sources = {});

  // Collective. Warm starts from `pressures_owned` (n_owned values) and overwrites them with the
  // solution. Throws RuntimeFailure naming the KSP reason when the solver diverges.
  PressureSolveResult solve(std::span<double> pressures_owned);

  std::int64_t global_unknowns() const { return global_rows_; }
  std::int64_t owned_unknowns() const { return owned_rows_; }
  KSP ksp() const { return ksp_.get(); }  // for inspection (type, monitors); null before assemble
  Mat matrix() const { return matrix_.get(); }

 private:
  void rebuild(std::int64_t row_begin, std::int64_t n_owned);
  void insert_values();
  void configure_solver();

  parallel::Communicator comm_;
  std::string prefix_;
  double rtol_;
  PetscLogStage setup_stage_ = -1, solve_stage_ = -1;

  std::int64_t row_begin_ = 0, owned_rows_ = -1, global_rows_ = 0;
  // Local rows in CSR form, global column indices, sorted, duplicates merged, diagonal included.
  std::vector<PetscInt> row_start_, columns_;
  std::vector<PetscScalar> values_, rhs_;
  std::vector<PetscInt> previous_row_start_, previous_columns_;
  std::vector<std::pair<std::int64_t, double>> scratch_;  // one row's (col, g) while merging
  std::vector<std::int64_t> bucket_start_;
  std::vector<std::uint32_t> bucket_;  // couplings grouped by row (indices into the input)

  double assemble_seconds_ = 0;
  bool pattern_reused_ = false;
  int reuse_bound_ = 0;
  bool setup_pending_ = false;   // the next KSPSetUp builds the preconditioner
  bool pc_built_ = false;        // the present KSP has built one
  bool reusing_ = false;         // the operator changed since the preconditioner was built
  bool rebuild_next_ = false;    // a reused preconditioner needed more than reuse_bound_ iterations
  std::uint64_t setups_ = 0;
  OwnedMat matrix_;
  OwnedVec solution_, rhs_vec_, residual_;
  OwnedKsp ksp_;
};

}  // namespace wetcd::pores
