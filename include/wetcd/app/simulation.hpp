#pragma once
// The driver: builds the state and the pipeline a scene needs, then runs the steps and writes
// what the scene asks for (series, snapshots, checkpoints, profile). Everything that can be
// wrong with the input is checked in the constructor, before anything is written. The liquid
// is the business of the scene's liquid model (liquid/liquid_model.hpp); the driver knows
// none by name.
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "wetcd/app/non_finite_guard.hpp"
#include "wetcd/app/pipeline.hpp"
#include "wetcd/app/protocol_eta.hpp"
#include "wetcd/app/state.hpp"
#include "wetcd/app/walled_sample.hpp"
#include "wetcd/io/series_writer.hpp"
#include "wetcd/io/state_record.hpp"
#include "wetcd/io/xdmf.hpp"
#include "wetcd/liquid/liquid_model.hpp"
#include "wetcd/parallel/context.hpp"
#include "wetcd/scene/scene.hpp"

namespace wetcd {

struct RunOptions {
  std::string output_dir;  // empty: out/NAME
  std::string restart;     // checkpoint to continue from, or empty
  bool progress = true;    // progress lines on rank 0
};

enum ExitCode { kDone = 0, kBadInput = 1, kRuntimeFailure = 2, kStoppedBySignal = 3 };
// Not an exit code: Simulation::run() ended a protocol phase that another follows (main goes
// on with the next phase's Simulation from the phase's end checkpoint).
constexpr int kPhaseEnded = 100;

// SIGTERM and SIGUSR1 set a flag that the run checks between steps (checkpoint, exit 3).
// main installs them as early as it can, so that a signal during set-up is not lost.
void install_stop_signal_handlers();

class Simulation {
 public:
  // A scene with a protocol runs the phase that options.restart's checkpoint is in (the first
  // without a restart), on that phase's scene (scene::phase_scene).
  Simulation(scene::Scene scene, RunOptions options, const parallel::Communicator& comm);

  // Runs to the scene's last step or the end of the protocol phase; returns the exit code (0,
  // 2 or 3) or kPhaseEnded.
  int run();
  // The checkpoint written where the phase ended (after run() returned kPhaseEnded).
  const std::string& phase_end_checkpoint() const { return phase_end_checkpoint_; }
  // One step without output (tests, benchmarks).
  void step();

  const SimulationState& state() const { return state_; }
  const parallel::Context& parallel_context() const { return *ctx_; }
  const scene::Scene& scene() const { return scene_; }
  const LiquidModel& liquid_model() const { return *liquid_; }
  const std::string& output_dir() const { return options_.output_dir; }
  // Collective: this rank's rows of the file, in global id order across ranks. at_failure: the
  // state was reset to the failed step's start (its partition is written, not a new one).
  io::StateRecord record(bool at_failure = false) const;
  std::vector<std::string> series_columns() const;
  std::vector<double> series_row(double wall_seconds);  // collective

 private:
  // The state a new run starts from, or the checkpoint's; returns the checkpoint's partition
  // when it was written on this rank count.
  std::optional<std::vector<std::int32_t>> initial_state();
  // The protocol phase to run, from the restart's checkpoint; replaces scene_ by its scene.
  void enter_phase();
  // Whether the present phase's end condition holds after the step (collective).
  bool phase_end_reached() const;
  // Opens series.csv (a restart continues it and lists the snapshots it keeps), writes the
  // first row and scene.resolved.yaml; the series writer lives on rank 0.
  std::unique_ptr<io::SeriesWriter> begin_output();
  void write_due_output(io::SeriesWriter* series, bool phase_end);
  void write_checkpoint(bool at_failure);
  void write_snapshot();
  void write_profile() const;
  // Collective: runs write on rank 0 (the text files: series, XDMF, scene.resolved.yaml,
  // profile.json) and tells every rank whether it failed, so that all stop together instead of
  // the others waiting forever in the next step's exchanges. Rethrows as InputError or
  // RuntimeFailure on every rank, with rank 0's message.
  void on_rank0(const std::function<void()>& write) const;
  // The run stops because an output file could not be written (a full disk, a file-size limit):
  // prints why, at which step and which checkpoint a restart can continue from; returns 2.
  int output_failed(const std::string& why);
  // steps: since the previous row (the warning on capped solves counts over them); last: the
  // run's last row (on a terminal the line, updated in place until then, ends there).
  void progress_line(const std::vector<double>& row, double wall_seconds, std::uint64_t steps, bool last);
  // Ends a progress line left open on a terminal, before any other message.
  void end_progress_line();

  scene::Scene scene_;
  RunOptions options_;
  parallel::Communicator comm_;
  int rank_ = 0, ranks_ = 1;
  SimulationState state_;
  std::unique_ptr<LiquidModel> liquid_;
  std::optional<WalledSample> sample_;  // where the walls close a box around the grains
  Pipeline pipeline_;
  SimulationState step_start_state_;             // the state the current step started from
  std::vector<std::int32_t> step_start_owners_;  // and its partition (several ranks)
  std::unique_ptr<NonFiniteGuard> guard_;
  std::shared_ptr<parallel::Context> ctx_;
  std::vector<io::XdmfEntry> snapshots_;
  std::uint64_t first_step_ = 0;  // of this run (restart step or 0)
  std::uint64_t last_row_step_ = 0;  // of the last series row (this run)
  std::optional<io::StateRecord> restart_record_;  // read once, until the state is restored
  bool spread_restart_ = false;  // the checkpoint was read in blocks (io::StateRows::Blocks)
  // This rank's bytes read from the checkpoint: of the tables read in blocks, of all datasets.
  std::uint64_t restart_block_bytes_read_ = 0, restart_bytes_read_ = 0;
  // The protocol phase of this run (-1: no protocol; the protocol's length: all phases ended)
  // and where it began; phase_ended_ once its condition held (the files then name the next).
  std::int64_t phase_ = -1;
  std::uint64_t phase_start_step_ = 0;
  double phase_start_time_ = 0;
  bool phase_ended_ = false;
  double phase_wall_side_ = 0;  // until a wall's position: the side of it the wall started on
  // The progress line's ETA to the protocol's end (app/protocol_eta.hpp): the steps of each phase
  // after this one (nullopt: it ends on a condition), the series column the present phase's
  // condition watches (-1: none) and its values at this run's recent rows (rank 0).
  std::vector<std::optional<std::uint64_t>> later_phase_steps_;
  std::ptrdiff_t condition_column_ = -1;
  std::vector<ConditionSample> condition_rows_;
  std::string phase_end_checkpoint_;
  std::string last_checkpoint_;  // the newest complete checkpoint this run knows (or its restart's)
  bool progress_in_place_ = false;  // stdout is a terminal: the progress line is rewritten in place
  std::size_t progress_open_ = 0;   // length of the line left open on the terminal (0: none)
  std::chrono::steady_clock::time_point started_;
};

}  // namespace wetcd
