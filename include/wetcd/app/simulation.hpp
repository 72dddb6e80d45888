#pragma once
// The driver: builds the state and the pipeline a scene needs, then runs the steps and writes
// what the scene asks for (series, snapshots, checkpoints, profile). Everything that can be
// wrong with the input is checked in the constructor, before anything is written.
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <mpi.h>

#include "wetcd/app/dry_stages.hpp"
#include "wetcd/app/non_finite_guard.hpp"
#include "wetcd/app/pipeline.hpp"
#include "wetcd/app/state.hpp"
#include "wetcd/io/state_record.hpp"
#include "wetcd/io/xdmf.hpp"
#include "wetcd/liquid/bridge_law.hpp"
#include "wetcd/parallel/context.hpp"
#include "wetcd/app/pressure_stages.hpp"
#include "wetcd/pores/imbibition.hpp"
#include "wetcd/pores/triangulation.hpp"
#include "wetcd/scene/scene.hpp"

namespace wetcd {

struct RunOptions {
  std::string output_dir;  // empty: out/NAME
  std::string restart;     // checkpoint to continue from, or empty
  bool progress = true;    // progress lines on rank 0
};

enum ExitCode { kDone = 0, kBadInput = 1, kRuntimeFailure = 2, kStoppedBySignal = 3 };

// SIGTERM and SIGUSR1 set a flag that the run checks between steps (checkpoint, exit 3).
// main installs them as early as it can, so that a signal during set-up is not lost.
void install_stop_signal_handlers();

class Simulation {
 public:
  Simulation(scene::Scene scene, RunOptions options, MPI_Comm comm);

  // Runs to the scene's last step; returns the exit code (0, 2 or 3).
  int run();
  // One step without output (tests, benchmarks).
  void step();

  const SimulationState& state() const { return state_; }
  const parallel::Context& parallel_context() const { return *ctx_; }
  const scene::Scene& scene() const { return scene_; }
  const pores::PressureImbibition* imbibition() const { return imbibition_.get(); }  // pressure scenes
  const std::string& output_dir() const { return options_.output_dir; }
  // Collective: this rank's rows of the file, in global id order across ranks. at_failure: the
  // state was reset to the failed step's start (its partition is written, not a new one).
  io::StateRecord record(bool at_failure = false) const;
  std::vector<std::string> series_columns() const;
  std::vector<double> series_row(double wall_seconds);  // collective
  // Sums over all ranks (collective).
  double kinetic_energy() const;     // translation and rotation
  double rotational_energy() const;  // its rotational part
  // Love-Weber stress of the contact network over the domain volume (compression > 0).
  Vec3 stress_diagonal() const;

 private:
  void build_particles();
  void restore(const io::StateRecord& r);
  // Keeps this rank's share of the (replicated) set-up particles, partitioning first unless a
  // checkpoint's partition was adopted.
  void distribute(bool partition);
  void validate_initial_state() const;
  double liquid_reach(double rmax) const;
  void glue_to_walls();
  // Restart: the glued set the checkpoint holds (or, for an older file, glue_to_walls()).
  void restore_glue(const io::StateRecord& r);
  void write_checkpoint(bool at_failure);
  void write_snapshot();
  void write_profile() const;
  void progress_line(const std::vector<double>& row, double wall_seconds) const;

  scene::Scene scene_;
  RunOptions options_;
  MPI_Comm comm_;
  int rank_ = 0, ranks_ = 1;
  SimulationState state_;
  Pipeline pipeline_;
  SimulationState step_start_state_;           // the state the current step started from
  std::vector<std::int32_t> step_start_owners_;  // and its partition (several ranks)
  std::unique_ptr<NonFiniteGuard> guard_;
  std::shared_ptr<const liquid::BridgeLaw> law_;  // pendular scenes
  // Liquid sums over all ranks (collective): films, bridges.
  std::pair<double, double> liquid_volumes() const;
  // counts up to the last series row (this rank)
  std::uint64_t ruptures_reported_ = 0, formations_reported_ = 0, slowed_reported_ = 0;
  bool pendular() const { return scene_.liquid.model == scene::LiquidSpec::Model::Pendular; }
  bool pressure_model() const { return scene_.liquid.model == scene::LiquidSpec::Model::Pressure; }
  // Pressure scenes: the pore network of the (fixed, replicated) packing and its liquid.
  void build_pore_liquid();
  void restore_pore_liquid(const io::StateRecord& r);
  void fill_pore_record(io::StateRecord& r) const;  // rank 0's /pores rows
  // Triangulates the grains at x (slot order) with the scene's domain and walls.
  pores::PoreNetwork triangulate_grains(std::span<const Vec3> x);
  std::shared_ptr<pores::PressureImbibition> imbibition_;
  std::shared_ptr<PoreGrainCoupling> pore_coupling_;  // moving grains only
  pores::TriangulationInput pore_input_;
  std::vector<double> pore_slot_x_, pore_slot_y_, pore_slot_z_, pore_slot_radius_;
  std::vector<std::uint64_t> pore_slot_id_;  // grain id of each grain slot (ascending)
  std::vector<io::PoreXdmfEntry> pore_snapshots_;
  std::uint64_t filled_reported_ = 0, drained_reported_ = 0;
  std::uint64_t rebuilds_reported_ = 0;
  std::shared_ptr<parallel::Context> ctx_;
  std::vector<io::XdmfEntry> snapshots_;
  std::uint64_t first_step_ = 0;  // of this run (restart step or 0)
  std::chrono::steady_clock::time_point started_;
};

}  // namespace wetcd
