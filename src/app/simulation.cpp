#include "wetcd/app/simulation.hpp"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cinttypes>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <optional>

#include "wetcd/app/dry_stages.hpp"
#include "wetcd/app/initial_state.hpp"
#include "wetcd/app/state_output.hpp"
#include "wetcd/core/errors.hpp"
#include "wetcd/io/atomic_file.hpp"
#include "wetcd/io/output_dir.hpp"
#include "wetcd/io/profile_json.hpp"
#include "wetcd/io/state_file.hpp"
#include "wetcd/liquid/model_registry.hpp"

namespace wetcd {

namespace fs = std::filesystem;

namespace {

volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }

std::string numbered(const std::string& dir, const char* stem, std::uint64_t step) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s_%08" PRIu64 ".h5", stem, step);
  return (fs::path(dir) / buf).string();
}

}  // namespace

void install_stop_signal_handlers() {
  std::signal(SIGTERM, on_stop_signal);
  std::signal(SIGUSR1, on_stop_signal);
  // A file-size limit (ulimit -f) would kill the process at the write that passes it; ignored,
  // the write fails with EFBIG and the run stops as on a full disk (exit 2, the path named).
  std::signal(SIGXFSZ, SIG_IGN);
}

Simulation::Simulation(scene::Scene scene, RunOptions options, const parallel::Communicator& comm)
    : scene_(std::move(scene)), options_(std::move(options)), comm_(comm) {
  rank_ = comm_.rank();
  ranks_ = comm_.size();
  if (options_.output_dir.empty()) options_.output_dir = (fs::path("out") / scene_.name).string();
  last_checkpoint_ = options_.restart;
  progress_in_place_ = rank_ == 0 && ::isatty(STDOUT_FILENO);
  // Before anything runs (the packing generator may take hours): an output directory that
  // cannot be made or written is bad input. Rank 0 makes the directory and writes the text files.
  std::string dir_problem = rank_ == 0 ? io::output_dir_problem(options_.output_dir) : std::string();
  comm_.broadcast(dir_problem);
  if (!dir_problem.empty()) throw InputError(dir_problem);
  if (!options_.restart.empty()) {
    // Where the liquid model restores from each rank's rows, every rank reads only its block of
    // the grains, contacts and bridges (O(N / P) a rank); the rows go to their owners in
    // distribute_spread(). Otherwise (a pore network built from every grain) all of the file.
    const LiquidModelEntry* entry = find_liquid_model(scene_.liquid_model);
    const bool blocks = entry && entry->restores_from_blocks;
    restart_record_ = io::read_state_file(options_.restart, comm_, blocks ? io::StateRows::Blocks : io::StateRows::Whole);
    restart_block_bytes_read_ = restart_record_->block_bytes_read;
    restart_bytes_read_ = restart_record_->bytes_read;
  }
  if (!scene_.protocol.empty()) enter_phase();
  const LiquidModelEntry* model = find_liquid_model(scene_.liquid_model);
  if (!model) throw InputError(scene_.file + ": key 'liquid.model': no liquid model '" + scene_.liquid_model + "'");
  liquid_ = model->make({scene_, comm_, options_.restart});

  const std::optional<std::vector<std::int32_t>> saved_owners = initial_state();
  // Bins of the decomposition: the interaction range plus a skin (parallel.skin largest radii),
  // the most a grain may travel (relative to a neighbour) in one step.
  double rmin = INFINITY, rmax = 0;
  for (double r : state_.particles.radius) rmin = std::min(rmin, r), rmax = std::max(rmax, r);
  const parallel::Communicator* spread = spread_restart_ ? &comm_ : nullptr;
  if (spread) rmin = -comm_.max(-rmin), rmax = comm_.max(rmax);  // (exact in any order)
  const double reach = liquid_->reach(rmax);
  validate_initial_state(scene_, state_, reach, !options_.restart.empty(), spread);
  const double skin = scene_.skin * rmax;
  const double bin_edge = 2 * rmax + std::max(scene_.search_margin * rmin, reach) + skin;
  ctx_ = std::make_shared<parallel::Context>(comm_.comm(), state_.domain, bin_edge);
  ctx_->imbalance_threshold = scene_.imbalance_threshold;
  ctx_->rebalance_every = scene_.rebalance_every;
  if (scene_.all_to_all) ctx_->ghosts.set_routing(parallel::NeighbourGraph::Routing::AllToAll);
  guard_ = std::make_unique<NonFiniteGuard>(ctx_->comm);
  // A restart on the rank count that wrote the checkpoint continues with its partition.
  const bool same_partition = saved_owners && ctx_->decomposition.adopt(*saved_owners);
  if (spread)
    distribute_spread(state_, *ctx_, !same_partition, options_.restart);
  else
    distribute(state_, *ctx_, !same_partition);
  add_dry_stages(pipeline_, scene_, state_, ctx_, rmax, bin_edge - 2 * rmax);
  liquid_->add_stages(pipeline_, state_, ctx_);
  if (phase_ >= 0 && std::size_t(phase_) < scene_.protocol.size()) {
    const scene::Phase& phase = scene_.protocol[phase_];
    // At the phase's start (a new run, or the checkpoint of the previous phase's end).
    if (phase.zero_strain && state_.step == phase_start_step_)
      for (Wall& w : state_.walls) w.initial_point = w.point;
    if (phase.until.kind == scene::PhaseEnd::Kind::WallPosition)
      for (const Wall& w : state_.walls)
        if (w.name == phase.until.wall) phase_wall_side_ = w.normal_position() < phase.until.value ? -1 : 1;
    // The series column of the quantity the phase's condition watches (the same quantity:
    // kinetic_energy is translation plus rotation, as the condition's).
    std::string watched;
    switch (phase.until.kind) {
      case scene::PhaseEnd::Kind::SolidFraction: watched = "solid_fraction"; break;
      case scene::PhaseEnd::Kind::KineticEnergy: watched = "kinetic_energy"; break;
      case scene::PhaseEnd::Kind::AxialStrain: watched = "axial_strain"; break;
      case scene::PhaseEnd::Kind::WallPosition: watched = "wall." + phase.until.wall + ".position"; break;
      default: break;
    }
    if (!watched.empty()) {
      const std::vector<std::string> columns = series_columns();
      const auto it = std::find(columns.begin(), columns.end(), watched);
      if (it != columns.end()) condition_column_ = it - columns.begin();
    }
  }
}

void Simulation::enter_phase() {
  const std::size_t phases = scene_.protocol.size();
  if (restart_record_) {
    const io::StateRecord& r = *restart_record_;
    // A checkpoint of another scene is refused where the state is restored, with the message
    // for every scene; here only one of this protocol's.
    if (r.scene_hash != scene_.physics_hash) {
      phase_ = 0;
    } else if (r.protocol_phase < 0 || std::size_t(r.protocol_phase) > phases) {
      throw InputError(options_.restart + ": the checkpoint names no phase of the scene's protocol");
    } else {
      phase_ = r.protocol_phase;
      phase_start_step_ = r.phase_start_step;
      phase_start_time_ = r.phase_start_time;
    }
  } else {
    phase_ = 0;
  }
  // The steps of the phases after this one, where they end on steps or time (for the ETA).
  for (std::size_t k = std::size_t(phase_) + 1; k < phases; ++k) {
    const scene::PhaseEnd& end = scene_.protocol[k].until;
    if (end.kind == scene::PhaseEnd::Kind::Steps)
      later_phase_steps_.push_back(end.steps);
    else if (end.kind == scene::PhaseEnd::Kind::Time)
      later_phase_steps_.push_back(
          std::max<std::uint64_t>(1, std::llround(end.value / scene::phase_scene(scene_, k).dt)));
    else
      later_phase_steps_.push_back(std::nullopt);
  }
  scene_ = scene::phase_scene(scene_, std::min<std::size_t>(std::size_t(phase_), phases - 1));
}

bool Simulation::phase_end_reached() const {
  const scene::PhaseEnd& end = scene_.protocol[phase_].until;
  const std::uint64_t steps = state_.step - phase_start_step_;
  switch (end.kind) {
    case scene::PhaseEnd::Kind::Steps: return steps >= end.steps;
    case scene::PhaseEnd::Kind::Time: return steps >= std::max<std::uint64_t>(1, std::llround(end.value / state_.dt));
    case scene::PhaseEnd::Kind::SolidFraction: return sample_->grain_volume / state_.box.volume(state_.walls) >= end.value;
    case scene::PhaseEnd::Kind::KineticEnergy: return kinetic_energy(state_, ctx_->comm) <= end.value;
    case scene::PhaseEnd::Kind::AxialStrain: return axial_strain(*sample_, state_.walls) >= end.value;
    case scene::PhaseEnd::Kind::WallPosition:
      for (const Wall& w : state_.walls)
        if (w.name == end.wall) return (w.normal_position() - end.value) * phase_wall_side_ <= 0;
  }
  return false;
}

std::optional<std::vector<std::int32_t>> Simulation::initial_state() {
  // (sample_ is found at the end: the protocol's conditions on the box were checked on reading)
  state_.domain = make_domain(scene_);
  state_.gravity = scene_.gravity;
  state_.dt = scene_.dt;
  state_.walls = make_walls(scene_);
  state_.box = find_wall_box(state_.walls, scene_.domain_length());
  std::optional<std::vector<std::int32_t>> saved_owners;
  if (options_.restart.empty()) {
    build_particles(scene_, state_, comm_, options_.progress && rank_ == 0 ? &std::cout : nullptr);
    glue_to_walls(scene_, state_);
    liquid_->start(state_);
  } else {
    const io::StateRecord r = std::move(*restart_record_);
    restart_record_.reset();
    spread_restart_ = r.spread;
    // Read in blocks, each rank restores its own rows, and a problem one block shows is every
    // rank's (before the collectives below, which the others would wait in).
    std::string problem;
    try {
      restore_dry_state(scene_, options_.restart, r, state_);
      state_.box.measure(state_.walls);  // at the checkpoint's wall positions
      restore_glue(scene_, options_.restart, r, state_, rank_ == 0);
      liquid_->restore(state_, r);
    } catch (const InputError& e) {
      if (!r.spread) throw;
      problem = e.what();
    }
    if (r.spread) {
      problem = comm_.first_non_empty(problem);
      if (!problem.empty()) throw InputError(problem);
      share_glue(state_, comm_);
    }
    first_step_ = r.step;
    if (r.ranks == ranks_) saved_owners = r.bin_owner;
  }
  // While every rank holds all grains in id order, or its block of them in id order.
  const parallel::Communicator* spread = spread_restart_ ? &comm_ : nullptr;
  resolve_wall_masses(scene_, state_, spread);
  sample_ = find_walled_sample(scene_, state_, spread);
  return saved_owners;
}

void Simulation::step() {
  // The state the step starts from, kept for the checkpoint of a failure (copy assignment:
  // the arrays keep their capacity, so this allocates only while the problem grows).
  step_start_state_ = state_;
  if (ranks_ > 1) {
    const auto& owners = ctx_->decomposition.owners();
    step_start_owners_.assign(owners.begin(), owners.end());
  }
  // The constraint violation is measured for the series rows' steps (under criterion violation
  // on every step anyway); a protocol's phase may end, with a row, after any step.
  const std::uint64_t next = state_.step + 1;
  state_.measure_violation = next % scene_.output.every == 0 || next >= scene_.steps || phase_ >= 0;
  pipeline_.run(state_, [this](const SimulationState& s, const std::string& stage) { guard_->check(s, stage); });
  // Reported, never clamped: the step stands as computed.
  if (state_.step_displacement > scene_.max_step_displacement) ++state_.displacement_exceeded;
  ++state_.step;
}

io::StateRecord Simulation::record(bool at_failure) const {
  // At a failure: the partition the failed step started with (its neighbour search may have
  // chosen a new one, which takes effect only at the next step's migration).
  const std::span<const std::int32_t> owners =
      at_failure && ranks_ > 1 ? std::span<const std::int32_t>(step_start_owners_) : ctx_->decomposition.owners();
  io::StateRecord r = record_state(state_, scene_, *ctx_, *liquid_, owners);
  if (phase_ >= 0) {
    // Once the phase's condition held, the file is where the next phase begins.
    r.protocol_phase = phase_ + (phase_ended_ ? 1 : 0);
    r.phase_start_step = phase_ended_ ? state_.step : phase_start_step_;
    r.phase_start_time = phase_ended_ ? state_.time() : phase_start_time_;
  }
  return r;
}

std::vector<std::string> Simulation::series_columns() const {
  std::vector<std::string> c = dry_series_columns(state_.walls);
  if (sample_)
    for (auto& name : walled_series_columns()) c.push_back(std::move(name));
  if (sample_ || phase_ >= 0) c.push_back("phase");
  for (auto& name : liquid_->series_columns()) c.push_back(std::move(name));
  return c;
}

std::vector<double> Simulation::series_row(double wall_seconds) {
  std::vector<double> row;
  append_dry_series(state_, *ctx_, wall_seconds, row);
  if (sample_) append_walled_series(*sample_, state_.walls, row);
  if (sample_ || phase_ >= 0)
    row.push_back(phase_ < 0 ? 0.0 : double(std::min<std::size_t>(std::size_t(phase_), scene_.protocol.size() - 1)));
  liquid_->append_series(state_, ctx_->comm, row);
  return row;
}

void Simulation::write_checkpoint(bool at_failure) {
  liquid_->before_checkpoint(state_, ctx_->comm, at_failure);
  const std::string path = numbered(options_.output_dir, "checkpoint", state_.step);
  io::write_state_file(path, record(at_failure), comm_, true);
  last_checkpoint_ = path;
}

void Simulation::write_snapshot() {
  const std::string path = numbered(options_.output_dir, "snap", state_.step);
  const io::StateRecord r = record();
  io::write_state_file(path, r, comm_, false);
  const std::string file = fs::path(path).filename().string();
  snapshots_.erase(std::remove_if(snapshots_.begin(), snapshots_.end(),
                                  [&](const io::XdmfEntry& e) { return e.h5_file == file; }),
                   snapshots_.end());
  snapshots_.push_back({file, state_.time(), std::size_t(ctx_->comm.sum(std::uint64_t(r.id.size())))});
  liquid_->snapshot_written(file, state_.time());
  on_rank0([&] {
    io::write_xdmf_series((fs::path(options_.output_dir) / "snapshots.xdmf").string(), snapshots_);
    liquid_->write_snapshot_index(options_.output_dir);
  });
}

void Simulation::on_rank0(const std::function<void()>& write) const {
  std::string problem;
  int kind = 0;  // 1: bad input, 2: runtime failure
  if (rank_ == 0) {
    try {
      write();
    } catch (const InputError& e) {
      problem = e.what(), kind = 1;
    } catch (const std::exception& e) {
      problem = e.what(), kind = 2;
    }
  }
  if (!comm_.any(kind != 0)) return;
  comm_.broadcast(problem);
  comm_.broadcast(&kind, 1);
  if (kind == 1) throw InputError(problem);
  throw RuntimeFailure(problem);
}

int Simulation::output_failed(const std::string& why) {
  end_progress_line();
  if (rank_ == 0) {
    // The files written before are whole (temporaries and renames, series rows cut back), so
    // the newest checkpoint still restarts.
    const std::string next = last_checkpoint_.empty()
                                 ? "no checkpoint was written yet (the run starts afresh)"
                                 : "the newest complete checkpoint is " + last_checkpoint_ + " (restart from it)";
    std::fprintf(stderr, "wetcd: runtime failure: %s; stopped at step %" PRIu64 "; %s\n", why.c_str(), state_.step,
                 next.c_str());
  }
  return kRuntimeFailure;
}

void Simulation::write_profile() const {
  const parallel::Communicator& comm = ctx_->comm;
  const std::uint64_t updates = comm.sum(state_.contact_updates);
  const std::uint64_t bytes = comm.sum(ctx_->ghosts.bytes_sent());
  const std::uint64_t messages = comm.sum(ctx_->ghosts.messages_sent());
  const std::uint64_t migrated = comm.sum(ctx_->ghosts.migrated());
  // Each rank's communication (issue 19): partners of its neighbour graph, what it sent in the
  // exchanges once per step and in those once per sweep, migrations over all ranks.
  const parallel::GhostLayer& g = ctx_->ghosts;
  const std::vector<std::uint64_t> mine{std::uint64_t(g.partners()), g.step_traffic().messages, g.step_traffic().bytes,
                                        g.sweep_traffic().messages,  g.sweep_traffic().bytes,  g.sweeps(),
                                        g.global_migrations()};
  const std::vector<std::uint64_t> all = comm.all_gather_records(mine);
  const char* names[] = {"partners", "step_messages", "step_bytes", "sweep_messages", "sweep_bytes", "sweep_exchanges",
                         "global_migrations"};
  std::vector<std::pair<std::string, std::vector<std::uint64_t>>> per_rank;
  for (std::size_t c = 0; c < mine.size(); ++c) {
    per_rank.emplace_back(names[c], std::vector<std::uint64_t>{});
    for (int r = 0; r < comm.size(); ++r) per_rank.back().second.push_back(all[std::size_t(r) * mine.size() + c]);
  }
  // The stress walls are unknowns of the contact solve (one more body each in its sweeps and
  // reductions); prescribed walls are not, and a scene without a contact solve has none.
  std::uint64_t wall_unknowns = 0;
  if (pipeline_.has("contact_solve"))
    for (const Wall& w : state_.walls) wall_unknowns += w.control == Wall::Control::Stress;
  // Each rank's bytes read from the checkpoint of a restart, in rank order (none for a new run).
  if (!options_.restart.empty()) {
    per_rank.emplace_back("restart_bytes_read", comm.all_gather(std::vector<std::uint64_t>{restart_bytes_read_}));
    per_rank.emplace_back("restart_block_bytes_read",
                          comm.all_gather(std::vector<std::uint64_t>{restart_block_bytes_read_}));
  }
  on_rank0([&] {
    io::write_profile_json((fs::path(options_.output_dir) / "profile.json").string(), ranks_,
                           state_.step - first_step_, updates, pipeline_.timings(),
                           {{"bytes_sent", bytes}, {"messages_sent", messages}, {"migrated", migrated},
                            {"partitions", ctx_->decomposition.partitions()},
                            {"wall_unknowns", wall_unknowns}},
                           per_rank);
  });
}

// The progress line warns when at least this fraction of the steps since the previous row (and
// at least one) ended at solver.max_iterations without meeting the stopping criterion.
constexpr double kCappedWarningFraction = 0.1;

void Simulation::progress_line(const std::vector<double>& row, double wall_seconds, std::uint64_t steps, bool last) {
  if (!options_.progress || rank_ != 0) return;
  const double done = double(state_.step) / double(scene_.steps);
  const std::uint64_t run_steps = state_.step - first_step_;
  const double per_step = wall_seconds / double(std::max<std::uint64_t>(1, run_steps));
  // Over this run so far, as the ETA.
  const double rate = wall_seconds > 0 ? double(run_steps) / wall_seconds : 0.0;
  // A strain-rate driven walled sample also shows its inertial number (quasi-static below ~1e-3).
  char inertial[48] = "";
  if (const auto I = sample_ ? inertial_number(*sample_, state_.walls) : std::nullopt)
    std::snprintf(inertial, sizeof inertial, " I=%.2e", *I);
  if (phase_ >= 0)
    std::snprintf(inertial + std::strlen(inertial), sizeof inertial - std::strlen(inertial), " phase=%lld",
                  static_cast<long long>(phase_));
  // A protocol: the time left to its end (or, where a later phase ends on a condition, to this
  // phase's end), at this run's cost per step; nothing where no estimate exists.
  char protocol_eta[160] = "";
  if (phase_ >= 0 && std::size_t(phase_) < scene_.protocol.size()) {
    const scene::PhaseEnd& end = scene_.protocol[phase_].until;
    const std::uint64_t elapsed = state_.step - phase_start_step_;
    std::optional<double> left;
    std::string by = "steps";
    if (end.kind == scene::PhaseEnd::Kind::Steps || end.kind == scene::PhaseEnd::Kind::Time) {
      const std::uint64_t n = end.kind == scene::PhaseEnd::Kind::Steps
                                  ? end.steps
                                  : std::max<std::uint64_t>(1, std::llround(end.value / state_.dt));
      left = double(n > elapsed ? n - elapsed : 0);
      if (end.kind == scene::PhaseEnd::Kind::Time) by = "time";
    } else if (condition_column_ >= 0) {
      condition_rows_.push_back({double(state_.step), row[std::size_t(condition_column_)]});
      constexpr std::size_t kRecentRows = 5;  // the rate over about the last few rows
      if (condition_rows_.size() > kRecentRows) condition_rows_.erase(condition_rows_.begin());
      double target = end.value;
      bool rising = true, logarithmic = false;
      switch (end.kind) {
        case scene::PhaseEnd::Kind::SolidFraction: by = "solid_fraction"; break;
        case scene::PhaseEnd::Kind::AxialStrain: by = "axial_strain"; break;
        case scene::PhaseEnd::Kind::KineticEnergy:  // decays about exponentially
          by = "kinetic_energy", rising = false, logarithmic = true;
          break;
        default:  // a wall's position, reached from the side it began on
          by = "wall " + end.wall, rising = phase_wall_side_ < 0;
          break;
      }
      left = steps_to_condition(condition_rows_, target, rising, logarithmic);
    }
    if (left && run_steps > 0) {
      const std::optional<double> total = protocol_steps_left(left, later_phase_steps_);
      std::snprintf(protocol_eta, sizeof protocol_eta, " ETA %s %s (phase %lld/%zu by %s%s)",
                    total ? "protocol" : "phase", format_duration(per_step * (total ? *total : *left)).c_str(),
                    static_cast<long long>(phase_) + 1, scene_.protocol.size(), by.c_str(),
                    total ? "" : ", later phases on conditions");
    }
  }
  // At the end of the line: a warning when many steps since the previous row were capped.
  char warning[448] = "";
  const std::uint64_t capped = state_.capped_steps;
  if (capped > 0 && double(capped) >= kCappedWarningFraction * double(steps))
    std::snprintf(warning, sizeof warning,
                  " WARNING: %" PRIu64 " of %" PRIu64 " steps capped at solver.max_iterations=%" PRIu64
                  " without meeting criterion %s",
                  capped, steps, scene_.solver.max_iterations,
                  scene_.solver.criterion == scene::SolverSpec::Criterion::Violation ? "violation" : "impulse_change");
  // Any step over the dt bound is worth a warning: it says the step is too large for the grains' speed.
  if (state_.displacement_exceeded > 0) {
    const std::size_t used = std::strlen(warning);
    std::snprintf(warning + used, sizeof warning - used,
                  " WARNING: %" PRIu64 " of %" PRIu64 " steps moved a grain more than time.max_step_displacement=%g "
                  "of its radius (last row's step: %.3g); reduce time.dt",
                  state_.displacement_exceeded, steps, scene_.max_step_displacement, state_.step_displacement);
  }
  // row[7], row[8]: contacts, wall_contacts (dry_series_columns). The rate and the ETA come
  // first, so that a terminal too narrow for the line still shows them.
  char line[1024];
  std::snprintf(line, sizeof line,
                "step %" PRIu64 "/%" PRIu64 " (%5.1f%%) %.3g steps/s ETA %.0f s%s t=%.6g iterations=%" PRIu64
                " residual=%.2e violation=%.2e contacts=%.0f%s%s",
                state_.step, scene_.steps, 100 * done, rate, per_step * double(scene_.steps - state_.step),
                protocol_eta, state_.time(), state_.last_solve.iterations, state_.last_solve.residual,
                state_.last_solve.violation.largest(), row[7] + row[8], inertial, warning);
  if (!progress_in_place_) {
    std::printf("%s\n", line);  // a batch log: one line per row
  } else {
    // A terminal: back to the line's start and over the previous line, which spaces finish
    // covering. A line wider than the terminal would wrap, and '\r' would rewrite only its last
    // part: it is cut to the width. It ends (newline) at the run's last row and where it warns,
    // so that the warning stays on the screen.
    std::string text = line;
    winsize size{};
    if (::ioctl(STDOUT_FILENO, TIOCGWINSZ, &size) == 0 && size.ws_col > 1 && text.size() >= size.ws_col)
      text.resize(size.ws_col - 1);
    const std::size_t length = text.size();
    if (length < progress_open_) text.append(progress_open_ - length, ' ');
    const bool ends = last || warning[0] != '\0';
    std::printf("\r%s%s", text.c_str(), ends ? "\n" : "");
    progress_open_ = ends ? 0 : length;
  }
  std::fflush(stdout);
}

void Simulation::end_progress_line() {
  if (progress_open_ == 0) return;
  std::fputc('\n', stdout);
  std::fflush(stdout);
  progress_open_ = 0;
}


std::unique_ptr<io::SeriesWriter> Simulation::begin_output() {
  const parallel::Communicator& comm = ctx_->comm;
  const std::string& dir = options_.output_dir;
  const std::string series_path = (fs::path(dir) / "series.csv").string();
  // Rank 0 writes the text files; what it finds wrong is an error on every rank.
  std::unique_ptr<io::SeriesWriter> series;
  const bool continue_series = comm.any(rank_ == 0 && !options_.restart.empty() && fs::exists(series_path));
  on_rank0([&] {
    if (continue_series) {
      // Rows past the restart step are dropped; a wrong header is bad input.
      series = std::make_unique<io::SeriesWriter>(series_path, series_columns(),
                                                  io::SeriesWriter::RestartFrom{state_.step});
    } else {
      std::error_code error;
      fs::create_directories(dir, error);  // checked in the constructor; this is what changed since
      if (error) throw InputError("output directory '" + dir + "': cannot be created: " + error.message());
      series = std::make_unique<io::SeriesWriter>(series_path, series_columns());
    }
  });
  if (continue_series) {
    // The snapshots the restarted run keeps in its XDMF: those up to the restart step.
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      if (name.size() == 16 && name.rfind("snap_", 0) == 0 && e.path().extension() == ".h5" &&
          std::stoull(name.substr(5, 8)) <= state_.step)
        names.push_back(name);
    }
    std::sort(names.begin(), names.end());
    for (const auto& name : names) {
      const io::StateRecord r = io::read_state_file((fs::path(dir) / name).string(), comm_);
      snapshots_.push_back({name, r.time, r.id.size()});
      liquid_->snapshot_found(name, r.time, r);
    }
  }
  const std::vector<double> first_row = series_row(0.0);
  if (!continue_series)  // a series' first row is a row: the counts start there
    state_.capped_steps = state_.displacement_exceeded = state_.neighbour_rebuilds = 0;
  on_rank0([&] {
    if (!continue_series) series->append(first_row);
    const std::string path = (fs::path(dir) / "scene.resolved.yaml").string();
    io::write_file_atomically(path, [&](std::ostream& out) {
      out << scene::emit_resolved(scene_);
      if (sample_) out << walled_sample_notes(*sample_, state_.walls);
    });
  });
  return series;
}

void Simulation::write_due_output(io::SeriesWriter* series, bool phase_end) {
  const auto& out = scene_.output;
  const std::uint64_t s = state_.step;
  // The end of the protocol's last phase ends the run as its last step does.
  const bool last = s == scene_.steps || (phase_end && std::size_t(phase_) + 1 == scene_.protocol.size());
  if (s % out.every == 0 || last || phase_end) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
    const std::vector<double> row = series_row(t);
    on_rank0([&] { series->append(row); });
    progress_line(row, t, s - last_row_step_, last);
    state_.capped_steps = state_.displacement_exceeded = state_.neighbour_rebuilds = 0;  // the counts go from row to row
    last_row_step_ = s;
  }
  if ((out.snapshot_every && s % out.snapshot_every == 0) || last) write_snapshot();
  if ((out.checkpoint_every && s % out.checkpoint_every == 0) || last || phase_end) write_checkpoint(false);
  if (phase_end) phase_end_checkpoint_ = numbered(options_.output_dir, "checkpoint", s);
}

int Simulation::run() {
  started_ = std::chrono::steady_clock::now();
  last_row_step_ = state_.step;
  // An output file that cannot be written (disk full, file-size limit) stops the run with exit 2
  // (RuntimeFailure, on every rank together); what was written before stays whole.
  std::unique_ptr<io::SeriesWriter> series;
  try {
    series = begin_output();
  } catch (const InputError&) {
    throw;
  } catch (const RuntimeFailure& e) {
    return output_failed(e.what());
  }
  // A signal that came during set-up (handlers are installed by main before it) stops the
  // run at its first step boundary.
  install_stop_signal_handlers();
  const std::size_t phases = scene_.protocol.size();
  if (phase_ >= 0 && std::size_t(phase_) >= phases) {
    if (rank_ == 0) std::printf("wetcd: the protocol's %zu phases had ended at step %" PRIu64 "\n", phases, state_.step);
    return kDone;
  }
  if (phase_ >= 0 && rank_ == 0) {
    const scene::Phase& phase = scene_.protocol[phase_];
    std::printf("wetcd: protocol phase %lld of %zu '%s' from step %" PRIu64 " until %s\n", static_cast<long long>(phase_),
                phases, phase.name.c_str(), phase_start_step_, scene::describe(phase.until).c_str());
    std::fflush(stdout);
  }
  while (state_.step < scene_.steps) {
    if (ctx_->comm.any(g_stop_signal != 0)) {
      end_progress_line();
      try {
        write_checkpoint(false);
        write_profile();
      } catch (const RuntimeFailure& e) {
        return output_failed(std::string("stopped by a signal, but ") + e.what());
      }
      if (rank_ == 0)
        std::fprintf(stderr, "wetcd: stopped by a signal at step %" PRIu64 "; checkpoint written\n", state_.step);
      return kStoppedBySignal;
    }
    try {
      step();
    } catch (const RuntimeFailure& e) {
      end_progress_line();
      state_ = step_start_state_;  // the last good step, which a restart repeats
      try {
        write_checkpoint(true);
        write_profile();
      } catch (const RuntimeFailure& output) {
        return output_failed(std::string(e.what()) + "; and then " + output.what());
      }
      if (rank_ == 0)
        std::fprintf(stderr, "wetcd: runtime failure: %s; checkpoint of step %" PRIu64 " written\n", e.what(),
                     state_.step);
      return kRuntimeFailure;
    }
    const bool phase_end = phase_ >= 0 && phase_end_reached();
    phase_ended_ = phase_end;
    try {
      write_due_output(series.get(), phase_end);
      if (phase_end) write_profile();
    } catch (const RuntimeFailure& e) {
      return output_failed(e.what());
    }
    if (phase_end) {
      end_progress_line();
      if (rank_ == 0) {
        std::printf("wetcd: protocol phase %lld '%s' ended at step %" PRIu64 " (%s)\n", static_cast<long long>(phase_),
                    scene_.protocol[phase_].name.c_str(), state_.step, scene::describe(scene_.protocol[phase_].until).c_str());
        std::fflush(stdout);
      }
      return std::size_t(phase_) + 1 < phases ? kPhaseEnded : kDone;
    }
  }
  end_progress_line();
  if (phase_ >= 0 && rank_ == 0)
    std::fprintf(stderr,
                 "wetcd: time.steps = %" PRIu64 " reached in protocol phase %lld '%s' before its end (%s); the last "
                 "checkpoint continues it (restart with a larger time.steps)\n",
                 scene_.steps, static_cast<long long>(phase_), scene_.protocol[phase_].name.c_str(),
                 scene::describe(scene_.protocol[phase_].until).c_str());
  try {
    write_profile();
  } catch (const RuntimeFailure& e) {
    return output_failed(e.what());
  }
  return kDone;
}

}  // namespace wetcd
