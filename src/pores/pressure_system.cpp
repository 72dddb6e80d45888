#include "wetcd/pores/pressure_system.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstring>
#include <limits>

#include "wetcd/core/errors.hpp"

namespace wetcd::pores {
namespace {

void petsc_check(PetscErrorCode code, const char* call) {
  if (code != 0) throw RuntimeFailure(std::string("PETSc call failed (error ") + std::to_string(int(code)) + "): " + call);
}
#define WETCD_PETSC(call) petsc_check((call), #call)

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// BoomerAMG settings for the Delaunay cell graph (docs/PRESSURE_SOLVER.md has the measurements).
// They replace PETSc's hypre defaults (Falgout coarsening, classical interpolation, no truncation)
// only where the options database does not name the option itself (with the solver's prefix).
struct OptionDefault {
  const char* name;  // without the leading '-' and the prefix
  const char* value;
  const char* overridden_by = nullptr;  // another option that, when given, sets this one too
};
constexpr OptionDefault kBoomerAmgDefaults[] = {
    {"pc_hypre_boomeramg_coarsen_type", "HMIS"},
    {"pc_hypre_boomeramg_interp_type", "ext+i"},
    {"pc_hypre_boomeramg_P_max", "4"},
    {"pc_hypre_boomeramg_strong_threshold", "0.5"},
    // forward hybrid Gauss-Seidel down, backward up: the V-cycle stays symmetric (CG needs that)
    // at half the smoothing cost of a symmetric sweep on each side
    {"pc_hypre_boomeramg_relax_type_down", "SOR/Jacobi", "pc_hypre_boomeramg_relax_type_all"},
    {"pc_hypre_boomeramg_relax_type_up", "backward-SOR/Jacobi", "pc_hypre_boomeramg_relax_type_all"},
};

PetscLogStage log_stage(const char* name) {
  PetscLogStage id = -1;
  WETCD_PETSC(PetscLogStageGetId(name, &id));  // one stage per name, however many systems
  if (id < 0) WETCD_PETSC(PetscLogStageRegister(name, &id));
  return id;
}

// Every rank throws the same kind of error together, so that no rank is left waiting in a
// collective call; the message is this rank's own when it found the problem.
void throw_if_any_rank_failed(const parallel::Communicator& comm, const std::string& local_error) {
  if (!comm.any(!local_error.empty())) return;
  throw InputError(local_error.empty() ? std::string("pressure system: bad input on another rank")
                                       : "pressure system: " + local_error);
}

// Push / pop of a PETSc log stage that stays balanced when an exception leaves the scope.
struct StageScope {
  explicit StageScope(PetscLogStage stage) { PetscLogStagePush(stage); }
  ~StageScope() { PetscLogStagePop(); }
  StageScope(const StageScope&) = delete;
  StageScope& operator=(const StageScope&) = delete;
};

}  // namespace

PressureSystem::PressureSystem(const parallel::Communicator& comm, std::string options_prefix,
                               double relative_tolerance)
    : comm_(comm), prefix_(std::move(options_prefix)), rtol_(relative_tolerance) {
  PetscBool up = PETSC_FALSE;
  PetscInitialized(&up);
  if (!up) throw RuntimeFailure("PressureSystem needs PETSc to be initialised");
  if (!(relative_tolerance > 0 && relative_tolerance < 1)) throw InputError("pressure system: rtol must lie in (0, 1)");
  // The reuse policy's bound from the options database (docs/PRESSURE_SOLVER.md); 0: none.
  PetscInt bound = 0;
  PetscBool given = PETSC_FALSE;
  WETCD_PETSC(PetscOptionsGetInt(nullptr, prefix_.c_str(), "-reuse_iterations", &bound, &given));
  if (given) set_preconditioner_reuse(int(bound));
  setup_stage_ = log_stage("Pressure setup");
  solve_stage_ = log_stage("Pressure solve");
}

void PressureSystem::set_preconditioner_reuse(int rebuild_iterations) {
  if (rebuild_iterations < 0) throw InputError("pressure system: the preconditioner rebuild bound must be >= 0");
  reuse_bound_ = rebuild_iterations;
}

void PressureSystem::set_relative_tolerance(double rtol) {
  if (!(rtol > 0 && rtol < 1)) throw InputError("pressure system: rtol must lie in (0, 1)");
  rtol_ = rtol;
}

void PressureSystem::assemble(std::int64_t row_begin, std::int64_t n_owned, std::span<const Coupling> couplings,
                              std::span<const double> sources) {
  const StageScope stage(setup_stage_);
  const auto t0 = std::chrono::steady_clock::now();
  std::string error;

  // Global size and the contiguity of the ranges (the PETSc layout is rank-ordered blocks).
  const std::uint64_t owned = std::uint64_t(std::max<std::int64_t>(n_owned, 0));
  const std::int64_t expected_begin = std::int64_t(comm_.exclusive_sum(owned));
  const std::int64_t global = std::int64_t(comm_.sum(owned));
  if (n_owned < 0)
    error = "negative number of owned unknowns";
  else if (row_begin != expected_begin)
    error = "owned rows start at " + std::to_string(row_begin) + ", the ranks before own " +
            std::to_string(expected_begin) + " (ranges must be contiguous in rank order)";
  else if (global > std::int64_t(std::numeric_limits<PetscInt>::max()))
    error = "too many unknowns for PetscInt";
  else if (!sources.empty() && std::int64_t(sources.size()) != n_owned)
    error = "sources must be empty or have one value per owned unknown";
  else if (couplings.size() >= std::numeric_limits<std::uint32_t>::max())
    error = "too many couplings on one rank";
  else if (!std::all_of(sources.begin(), sources.end(), [](double v) { return std::isfinite(v); }))
    error = "non-finite source term";

  // Group the couplings by row (counting sort), checking each one.
  const std::size_t n = error.empty() ? std::size_t(n_owned) : 0;
  bucket_start_.assign(n + 1, 0);
  if (error.empty()) {
    for (const Coupling& c : couplings) {
      if (c.row < row_begin || c.row >= row_begin + n_owned) {
        error = "coupling row " + std::to_string(c.row) + " is not owned by this rank";
        break;
      }
      if (c.col != kDirichletNeighbour && (c.col < 0 || c.col >= global || c.col == c.row)) {
        error = "coupling of row " + std::to_string(c.row) + " to invalid column " + std::to_string(c.col);
        break;
      }
      // g = 0 to an unknown is a structural entry (kept in the pattern); to a Dirichlet value it
      // would only hide a caller's mistake
      const bool g_ok = c.g > 0 || (c.g == 0 && c.col != kDirichletNeighbour);
      if (!g_ok || !std::isfinite(c.g) || (c.col == kDirichletNeighbour && !std::isfinite(c.dirichlet_pressure))) {
        error = "coupling of row " + std::to_string(c.row) + " has conductance " + std::to_string(c.g) +
                " (must be positive and finite, or 0 for a structural entry) or a non-finite Dirichlet pressure";
        break;
      }
      ++bucket_start_[std::size_t(c.row - row_begin) + 1];
    }
  }
  if (error.empty()) {
    for (std::size_t i = 0; i < n; ++i) bucket_start_[i + 1] += bucket_start_[i];
    bucket_.resize(couplings.size());
    std::vector<std::int64_t>& next = bucket_start_;  // advance the starts, then shift back
    for (std::uint32_t k = 0; k < couplings.size(); ++k) bucket_[next[std::size_t(couplings[k].row - row_begin)]++] = k;
    for (std::size_t i = n; i > 0; --i) next[i] = next[i - 1];
    next[0] = 0;
  }

  // Local rows in CSR: diagonal sum_j g_ij, off-diagonals -g_ij for unknown neighbours (sorted,
  // repeated pairs merged), rhs sum_{j Dirichlet} g_ij p_j + s_i.
  row_start_.assign(1, 0);
  columns_.clear();
  values_.clear();
  rhs_.assign(n, 0.0);
  for (std::size_t i = 0; i < n && error.empty(); ++i) {
    const std::int64_t row = row_begin + std::int64_t(i);
    if (bucket_start_[i] == bucket_start_[i + 1]) {
      error = "unknown " + std::to_string(row) + " has no coupling (its pressure is undetermined)";
      break;
    }
    double diagonal = 0, rhs = sources.empty() ? 0.0 : sources[i];
    scratch_.clear();
    for (std::int64_t k = bucket_start_[i]; k < bucket_start_[i + 1]; ++k) {
      const Coupling& c = couplings[bucket_[std::size_t(k)]];
      diagonal += c.g;
      if (c.col == kDirichletNeighbour)
        rhs += c.g * c.dirichlet_pressure;
      else
        scratch_.emplace_back(c.col, c.g);
    }
    std::sort(scratch_.begin(), scratch_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    bool diagonal_placed = false;
    auto place_diagonal = [&] {
      columns_.push_back(PetscInt(row));
      values_.push_back(diagonal);
      diagonal_placed = true;
    };
    for (std::size_t k = 0; k < scratch_.size(); ++k) {
      const auto [col, g] = scratch_[k];
      if (!diagonal_placed && col > row) place_diagonal();
      if (k > 0 && scratch_[k - 1].first == col)
        values_.back() -= g;
      else {
        columns_.push_back(PetscInt(col));
        values_.push_back(-g);
      }
    }
    if (!diagonal_placed) place_diagonal();
    rhs_[i] = rhs;
    row_start_.push_back(PetscInt(columns_.size()));
  }
  throw_if_any_rank_failed(comm_, error);

  // Same pattern on every rank: keep the matrix and the solver (the AMG hierarchy is rebuilt
  // from the new values at the next KSPSetUp, PETSc sees the matrix state change).
  const bool same = matrix_ && row_begin == row_begin_ && n_owned == owned_rows_ && row_start_ == previous_row_start_ &&
                    columns_ == previous_columns_;
  pattern_reused_ = comm_.all(same);
  if (!pattern_reused_) rebuild(row_begin, n_owned);
  insert_values();
  if (pattern_reused_) {
    // Under the reuse policy the preconditioner built for earlier values is kept (PCSetUp then
    // leaves it alone), unless the last solve with a kept one needed too many iterations.
    const bool keep = reuse_bound_ > 0 && pc_built_ && !rebuild_next_;
    WETCD_PETSC(KSPSetReusePreconditioner(ksp_.get(), keep ? PETSC_TRUE : PETSC_FALSE));
    // Tells the KSP that the operator changed, so that the next KSPSetUp rebuilds the
    // preconditioner from the new values (PCSetUp sees SAME_NONZERO_PATTERN) where it is not kept.
    WETCD_PETSC(KSPSetOperators(ksp_.get(), matrix_.get(), matrix_.get()));
    reusing_ = keep;
    setup_pending_ = !keep;
  }
  assemble_seconds_ = seconds_since(t0);
}

void PressureSystem::rebuild(std::int64_t row_begin, std::int64_t n_owned) {
  ksp_.reset();
  residual_.reset();
  rhs_vec_.reset();
  solution_.reset();
  matrix_.reset();
  pc_built_ = false;
  reusing_ = false;
  rebuild_next_ = false;
  setup_pending_ = true;
  row_begin_ = row_begin;
  owned_rows_ = n_owned;
  global_rows_ = std::int64_t(comm_.sum(std::uint64_t(n_owned)));
  previous_row_start_ = row_start_;
  previous_columns_ = columns_;

  // Exact preallocation: diagonal block = columns inside the owned range.
  const std::size_t n = std::size_t(n_owned);
  std::vector<PetscInt> diagonal_nnz(n), off_diagonal_nnz(n);
  for (std::size_t i = 0; i < std::size_t(n_owned); ++i) {
    PetscInt inside = 0;
    for (PetscInt k = row_start_[i]; k < row_start_[i + 1]; ++k)
      inside += columns_[std::size_t(k)] >= row_begin && columns_[std::size_t(k)] < row_begin + n_owned;
    diagonal_nnz[i] = inside;
    off_diagonal_nnz[i] = row_start_[i + 1] - row_start_[i] - inside;
  }
  Mat a = nullptr;
  WETCD_PETSC(MatCreate(comm_.comm(), matrix_.out()));
  a = matrix_.get();
  WETCD_PETSC(MatSetSizes(a, PetscInt(n_owned), PetscInt(n_owned), PetscInt(global_rows_), PetscInt(global_rows_)));
  WETCD_PETSC(MatSetType(a, MATAIJ));
  WETCD_PETSC(MatSeqAIJSetPreallocation(a, 0, diagonal_nnz.data()));
  WETCD_PETSC(MatMPIAIJSetPreallocation(a, 0, diagonal_nnz.data(), 0, off_diagonal_nnz.data()));
  WETCD_PETSC(MatSetOption(a, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));  // preallocation is exact
  WETCD_PETSC(MatSetOption(a, MAT_NO_OFF_PROC_ENTRIES, PETSC_TRUE));        // rows are set by their owner
  WETCD_PETSC(MatSetOption(a, MAT_SYMMETRIC, PETSC_TRUE));
  WETCD_PETSC(MatSetOption(a, MAT_SYMMETRY_ETERNAL, PETSC_TRUE));
  WETCD_PETSC(MatSetOption(a, MAT_SPD, PETSC_TRUE));  // lets GAMG estimate eigenvalues with CG
  WETCD_PETSC(MatSetOption(a, MAT_SPD_ETERNAL, PETSC_TRUE));
  WETCD_PETSC(MatCreateVecs(a, solution_.out(), rhs_vec_.out()));
  WETCD_PETSC(VecDuplicate(rhs_vec_.get(), residual_.out()));
  configure_solver();
}

void PressureSystem::insert_values() {
  Mat a = matrix_.get();
  for (std::size_t i = 0; i < std::size_t(owned_rows_); ++i) {
    const PetscInt row = PetscInt(row_begin_ + std::int64_t(i));
    const PetscInt start = row_start_[i], count = row_start_[i + 1] - start;
    // Every stored entry is overwritten, so the reused matrix needs no MatZeroEntries pass.
    WETCD_PETSC(MatSetValues(a, 1, &row, count, columns_.data() + start, values_.data() + start, INSERT_VALUES));
  }
  WETCD_PETSC(MatAssemblyBegin(a, MAT_FINAL_ASSEMBLY));
  WETCD_PETSC(MatAssemblyEnd(a, MAT_FINAL_ASSEMBLY));
  PetscScalar* b = nullptr;
  WETCD_PETSC(VecGetArray(rhs_vec_.get(), &b));
  std::copy(rhs_.begin(), rhs_.end(), b);
  WETCD_PETSC(VecRestoreArray(rhs_vec_.get(), &b));
}

void PressureSystem::configure_solver() {
  WETCD_PETSC(KSPCreate(comm_.comm(), ksp_.out()));
  KSP ksp = ksp_.get();
  WETCD_PETSC(KSPSetOptionsPrefix(ksp, prefix_.c_str()));
  WETCD_PETSC(KSPSetOperators(ksp, matrix_.get(), matrix_.get()));
  WETCD_PETSC(KSPSetType(ksp, KSPCG));
  // Unpreconditioned residual: the stopping test ||b - A p|| <= rtol ||b|| means the same under
  // any preconditioner (with a nonzero initial guess PETSc's default test is relative to ||b||,
  // so a warm start from a converged solution stops at once).
  WETCD_PETSC(KSPSetNormType(ksp, KSP_NORM_UNPRECONDITIONED));
  // No divergence test on the residual growth: a warm start far from the solution (a cell just
  // filled or drained) may begin many orders above ||b||, and still converges.
  WETCD_PETSC(KSPSetTolerances(ksp, rtol_, 1e-50, 1e300, 10000));
  WETCD_PETSC(KSPSetInitialGuessNonzero(ksp, PETSC_TRUE));
  PC pc = nullptr;
  WETCD_PETSC(KSPGetPC(ksp, &pc));
  WETCD_PETSC(PCSetType(pc, PCHYPRE));
  WETCD_PETSC(PCHYPRESetType(pc, "boomeramg"));
  // The BoomerAMG defaults go into the options database for KSPSetFromOptions only, and are taken
  // out again afterwards: what the user set is left alone, nothing of ours stays behind (it would
  // reach other solvers with the same prefix, or be reported unused under another preconditioner).
  std::vector<std::string> inserted;
  for (const OptionDefault& d : kBoomerAmgDefaults) {
    PetscBool given = PETSC_FALSE, overridden = PETSC_FALSE;
    const std::string name = "-" + prefix_ + d.name;
    WETCD_PETSC(PetscOptionsHasName(nullptr, nullptr, name.c_str(), &given));
    if (d.overridden_by)
      WETCD_PETSC(PetscOptionsHasName(nullptr, nullptr, ("-" + prefix_ + d.overridden_by).c_str(), &overridden));
    if (given || overridden) continue;
    WETCD_PETSC(PetscOptionsSetValue(nullptr, name.c_str(), d.value));
    inserted.push_back(name);
  }
  const PetscErrorCode from_options = KSPSetFromOptions(ksp);
  for (const std::string& name : inserted) PetscOptionsClearValue(nullptr, name.c_str());
  WETCD_PETSC(from_options);
}

PressureSolveResult PressureSystem::solve(std::span<double> pressures_owned) {
  if (!ksp_) throw InputError("pressure system: solve() before assemble()");
  if (std::int64_t(pressures_owned.size()) != owned_rows_)
    throw InputError("pressure system: solve() needs one pressure per owned unknown");
  PressureSolveResult result;
  result.assemble_seconds = assemble_seconds_;
  result.pattern_reused = pattern_reused_;
  Vec x = solution_.get(), b = rhs_vec_.get(), r = residual_.get();
  auto t0 = std::chrono::steady_clock::now();
  double cpu0 = process_cpu_seconds();
  for (int attempt = 0;; ++attempt) {
    PetscScalar* xs = nullptr;
    WETCD_PETSC(VecGetArray(x, &xs));
    std::copy(pressures_owned.begin(), pressures_owned.end(), xs);
    WETCD_PETSC(VecRestoreArray(x, &xs));

    t0 = std::chrono::steady_clock::now();
    cpu0 = process_cpu_seconds();
    {
      const StageScope stage(setup_stage_);
      WETCD_PETSC(KSPSetUp(ksp_.get()));
    }
    result.setup_seconds += seconds_since(t0);
    result.setup_cpu_seconds += process_cpu_seconds() - cpu0;
    if (setup_pending_) {
      ++setups_;
      result.preconditioner_built = true;
      setup_pending_ = false;
      pc_built_ = true;
      rebuild_next_ = false;
    }
    result.preconditioner_reused = reusing_;

    const StageScope stage(solve_stage_);
    t0 = std::chrono::steady_clock::now();
    cpu0 = process_cpu_seconds();
    WETCD_PETSC(KSPSolve(ksp_.get(), b, x));
    result.solve_seconds += seconds_since(t0);
    result.solve_cpu_seconds += process_cpu_seconds() - cpu0;
    KSPConvergedReason reason = KSP_CONVERGED_ITERATING;
    WETCD_PETSC(KSPGetConvergedReason(ksp_.get(), &reason));
    if (reason >= 0 || !reusing_ || attempt > 0) break;
    // A kept preconditioner that does not converge for these values: build one for them and
    // solve again from the caller's guess (the next assemble() may keep that one again).
    WETCD_PETSC(KSPSetReusePreconditioner(ksp_.get(), PETSC_FALSE));
    WETCD_PETSC(KSPSetOperators(ksp_.get(), matrix_.get(), matrix_.get()));
    reusing_ = false;
    setup_pending_ = true;
  }
  const StageScope stage(solve_stage_);
  PetscInt iterations = 0;
  WETCD_PETSC(KSPGetIterationNumber(ksp_.get(), &iterations));
  WETCD_PETSC(KSPGetConvergedReason(ksp_.get(), &result.reason));
  result.iterations = int(iterations);
  // The rebuild policy: a kept preconditioner that needed more than the bound is replaced at the
  // next solve (one for the present values converges in the fresh count again).
  if (reusing_ && result.iterations > reuse_bound_) rebuild_next_ = true;
  // The true residual, not the solver's recurrence: what the caller's fluxes will balance to.
  WETCD_PETSC(MatMult(matrix_.get(), x, r));
  WETCD_PETSC(VecAYPX(r, -1.0, b));
  WETCD_PETSC(VecNorm(r, NORM_2, &result.residual_norm));
  WETCD_PETSC(VecNorm(b, NORM_2, &result.rhs_norm));

  double times[4] = {result.setup_seconds, result.solve_seconds, result.setup_cpu_seconds,
                     result.solve_cpu_seconds};  // the slowest rank's
  comm_.max(times);
  result.setup_seconds = times[0];
  result.solve_seconds = times[1];
  result.setup_cpu_seconds = times[2];
  result.solve_cpu_seconds = times[3];
  if (result.reason < 0)
    throw RuntimeFailure(std::string("pressure solve diverged: KSP_") + KSPConvergedReasons[result.reason] +
                         " after " + std::to_string(result.iterations) + " iterations, ||b - A p|| = " +
                         std::to_string(result.residual_norm) + ", ||b|| = " + std::to_string(result.rhs_norm));
  const PetscScalar* xr = nullptr;
  WETCD_PETSC(VecGetArrayRead(x, &xr));
  std::copy(xr, xr + owned_rows_, pressures_owned.begin());
  WETCD_PETSC(VecRestoreArrayRead(x, &xr));
  return result;
}

}  // namespace wetcd::pores
