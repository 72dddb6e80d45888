#pragma once
// wetcd's C++ API for programs outside this repository (docs/ECOSYSTEM.md): open a session
// (MPI and PETSc), build a run from a scene's YAML text, advance it N steps, read its series
// and its grains. A thin layer over wetcd::Simulation (wetcd/app/simulation.hpp), which the
// `wetcd run` command drives; Run::simulation() hands out that driver for anything more.
//
//   #include <wetcd/api.hpp>
//   int main(int argc, char** argv) {
//     wetcd::api::Session session;                 // MPI + PETSc, finalised at the end of scope
//     wetcd::api::Run run(session, yaml_text);     // validated like `wetcd check`
//     run.advance(100);                            // 100 steps, no files written
//     double e = run.series().last("kinetic_energy");
//   }
//
// Errors are the exceptions of wetcd/core/errors.hpp: wetcd::InputError for a bad scene (the
// message names the key), wetcd::RuntimeFailure for a failure inside a step (a non-finite
// value; the run cannot go on after it). Every call that takes or gives data across ranks is
// collective: on several ranks, every rank makes it.
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "wetcd/core/errors.hpp"
#include "wetcd/parallel/communicator.hpp"

namespace wetcd {
class PetscSession;
class Simulation;
namespace scene {
struct Scene;
}
}  // namespace wetcd

namespace wetcd::api {

// The library's version ("0.1.0").
std::string version();

// Scoped MPI and PETSc initialisation (wetcd::PetscSession): PETSc starts MPI and reads
// `petsc_options` (single-dash options, e.g. {"-log_view"}); both are finalised when the session
// ends. If PETSc is already running (the calling program initialised it), the session starts and
// finalises nothing. One session per process at a time, and it must outlive every Run.
class Session {
 public:
  explicit Session(const std::vector<std::string>& petsc_options = {}, const std::string& program = "wetcd");
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  const parallel::Communicator& world() const { return world_; }  // every process of the job
  int rank() const { return world_.rank(); }
  int size() const { return world_.size(); }

 private:
  std::unique_ptr<PetscSession> petsc_;
  parallel::Communicator world_;
};

// The series of a run: the columns of series.csv (docs/SCENES.md, "Output") and one row per
// output.every steps, the first at the run's start (step 0), as `wetcd run` writes them. The same
// on every rank.
struct Series {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;

  // The position of a column; InputError if the series has no such column.
  std::size_t index(const std::string& column) const;
  // A column over all rows, and its value in the last row.
  std::vector<double> column(const std::string& name) const;
  double last(const std::string& name) const;
};

// The grains this rank owns, in ascending id order (on one rank: all of them), as a snapshot
// file holds them: N ids, N*3 positions, velocities and angular velocities (row-major), N radii.
struct Grains {
  std::vector<std::uint64_t> id;
  std::vector<double> position, velocity, angular_velocity, radius;
  std::size_t size() const { return id.size(); }
};

struct RunSettings {
  // Dotted KEY=VALUE overrides, as `--set` gives them (e.g. "time.dt=0.001").
  std::vector<std::string> overrides;
  // What error messages call the scene; its directory is where relative paths in the scene
  // (particles.file, liquid.bridge_table) are looked up.
  std::string label = "scene.yaml";
};

// One run of a scene, on every rank of the session. The scene is read, validated and set up
// in the constructor (everything `wetcd run` checks before it writes anything); a scene with a
// protocol is refused (run it with `wetcd run`, which follows its phases).
class Run {
 public:
  Run(const Session& session, const std::string& yaml_text, RunSettings settings = {});
  // The same from a scene file (label: the file's path).
  static Run from_file(const Session& session, const std::string& path, std::vector<std::string> overrides = {});
  ~Run();
  Run(Run&&) noexcept;
  Run& operator=(Run&&) noexcept;

  // Advances n steps (collective), whatever the scene's time.steps, writing no files; appends a
  // series row after every step that is a multiple of output.every. RuntimeFailure: the step
  // failed, and this Run cannot be advanced again.
  void advance(std::uint64_t n);

  const Series& series() const { return series_; }
  std::uint64_t step() const;  // steps done since the scene's start
  double time() const;         // simulated time
  Grains grains() const;       // collective

  const scene::Scene& scene() const;
  // The driver itself (include wetcd/app/simulation.hpp to use it): the state, the pipeline's
  // context, the liquid model.
  Simulation& simulation() { return *sim_; }
  const Simulation& simulation() const { return *sim_; }

 private:
  void append_row();
  std::unique_ptr<Simulation> sim_;
  Series series_;
  std::chrono::steady_clock::time_point started_;  // construction, for the wall_seconds column
  bool failed_ = false;
};

}  // namespace wetcd::api
