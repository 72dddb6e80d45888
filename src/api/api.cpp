#include "wetcd/api.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <sstream>

#include "wetcd/app/petsc_session.hpp"
#include "wetcd/app/simulation.hpp"
#include "wetcd/scene/scene.hpp"

#ifndef WETCD_VERSION
#error "WETCD_VERSION must be defined by the build (CMakeLists.txt)"
#endif

namespace wetcd::api {

std::string version() { return WETCD_VERSION; }

namespace {

// The session's PETSc is started before its communicator is made (MPI must be running).
std::unique_ptr<PetscSession> start(const std::string& program, const std::vector<std::string>& options) {
  return std::make_unique<PetscSession>(program, options);
}

}  // namespace

Session::Session(const std::vector<std::string>& petsc_options, const std::string& program)
    : petsc_(start(program, petsc_options)), world_(petsc_->world()) {}

Session::~Session() = default;

std::size_t Series::index(const std::string& column) const {
  const auto it = std::find(columns.begin(), columns.end(), column);
  if (it == columns.end()) throw InputError("series: no column '" + column + "'");
  return std::size_t(it - columns.begin());
}

std::vector<double> Series::column(const std::string& name) const {
  const std::size_t k = index(name);
  std::vector<double> v;
  v.reserve(rows.size());
  for (const auto& row : rows) v.push_back(row[k]);
  return v;
}

double Series::last(const std::string& name) const {
  const std::size_t k = index(name);
  if (rows.empty()) throw InputError("series: no rows");
  return rows.back()[k];
}

Run::Run(const Session& session, const std::string& yaml_text, RunSettings settings) {
  scene::Scene s = scene::parse_scene(yaml_text, settings.label, settings.overrides);
  if (!s.protocol.empty())
    throw InputError(settings.label + ": key 'protocol': the API runs scenes without a protocol (use wetcd run)");
  RunOptions options;
  options.progress = false;
  started_ = std::chrono::steady_clock::now();
  sim_ = std::make_unique<Simulation>(std::move(s), options, session.world());
  series_.columns = sim_->series_columns();
  append_row();
}

Run Run::from_file(const Session& session, const std::string& path, std::vector<std::string> overrides) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read the scene file");
  std::stringstream text;
  text << in.rdbuf();
  RunSettings settings;
  settings.overrides = std::move(overrides);
  settings.label = path;
  return Run(session, text.str(), std::move(settings));
}

Run::~Run() = default;
Run::Run(Run&&) noexcept = default;
Run& Run::operator=(Run&&) noexcept = default;

void Run::append_row() {
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  series_.rows.push_back(sim_->series_row(seconds));
}

void Run::advance(std::uint64_t n) {
  if (failed_) throw RuntimeFailure("the run failed in an earlier step and cannot be advanced");
  const std::uint64_t every = sim_->scene().output.every;
  for (std::uint64_t k = 0; k < n; ++k) {
    try {
      sim_->step();
    } catch (...) {
      failed_ = true;
      throw;
    }
    if (every && sim_->state().step % every == 0) append_row();
  }
}

std::uint64_t Run::step() const { return sim_->state().step; }
double Run::time() const { return sim_->state().time(); }
const scene::Scene& Run::scene() const { return sim_->scene(); }

Grains Run::grains() const {
  io::StateRecord r = sim_->record();
  Grains g;
  g.id = std::move(r.id);
  g.position = std::move(r.position);
  g.velocity = std::move(r.velocity);
  g.angular_velocity = std::move(r.angular_velocity);
  g.radius = std::move(r.radius);
  return g;
}

}  // namespace wetcd::api
