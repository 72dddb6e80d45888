#include "wetcd/app/simulation.hpp"

#include <algorithm>
#include <cinttypes>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <numeric>

#include "wetcd/core/errors.hpp"
#include "wetcd/io/profile_json.hpp"
#include "wetcd/io/series_writer.hpp"
#include "wetcd/io/state_file.hpp"
#include "wetcd/packing/generator.hpp"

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

Domain make_domain(const scene::Scene& s) {
  Domain d;
  d.lo = s.domain_min;
  d.hi = s.domain_max;
  d.periodic = s.periodic;
  return d;
}

std::vector<Wall> make_walls(const scene::Scene& s) {
  std::vector<Wall> walls;
  for (const auto& ws : s.walls) {
    Wall w;
    w.name = ws.name;
    w.point = ws.point;
    w.normal = ws.normal;
    w.velocity = ws.velocity;
    w.friction = ws.friction;
    if (ws.stress_controlled) {
      w.control = Wall::Control::Stress;
      w.stress = ws.stress;
      w.mass = ws.mass;
      const int axis = std::abs(ws.normal.x) > 0.5 ? 0 : (std::abs(ws.normal.y) > 0.5 ? 1 : 2);
      const Vec3 L = s.domain_length();
      w.area = L[(axis + 1) % 3] * L[(axis + 2) % 3];
      // the normal part of the velocity is free; start it at rest
      w.velocity = w.velocity - dot(w.velocity, w.normal) * w.normal;
    }
    walls.push_back(w);
  }
  return walls;
}

}  // namespace

Simulation::Simulation(scene::Scene scene, RunOptions options, MPI_Comm comm)
    : scene_(std::move(scene)), options_(std::move(options)), comm_(comm) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &ranks_);
  if (ranks_ != 1)
    throw InputError("wetcd runs a scene on one rank in this version (the decomposition across ranks is not "
                     "implemented yet); got " + std::to_string(ranks_) + " ranks");
  if (options_.output_dir.empty()) options_.output_dir = (fs::path("out") / scene_.name).string();
  state_.domain = make_domain(scene_);
  state_.gravity = scene_.gravity;
  state_.dt = scene_.dt;
  state_.walls = make_walls(scene_);
  if (!options_.restart.empty()) {
    const io::StateRecord r = io::read_state_file(options_.restart, comm_);
    restore(r);
  } else {
    build_particles();
  }
  double grain_mass = 0;
  for (std::size_t k = 0; k < state_.particles.size(); ++k)
    grain_mass += scene_.density * 4.0 / 3.0 * std::numbers::pi * std::pow(state_.particles.radius[k], 3);
  for (std::size_t k = 0; k < state_.walls.size(); ++k) {
    Wall& w = state_.walls[k];
    if (w.control != Wall::Control::Stress) continue;
    if (w.mass == 0) {
      w.mass = grain_mass;
      scene_.resolved["walls"][k]["mass"] = grain_mass;
    }
  }
  validate_initial_state();
  step_start_ = std::make_shared<StepStart>();
  add_dry_stages(pipeline_, scene_, state_, step_start_);
}

void Simulation::build_particles() {
  Particles& p = state_.particles;
  std::vector<scene::ParticleRow> rows = scene_.rows;
  if (scene_.source == scene::Scene::Source::Generate) {
    const auto packing = packing::generate_packing(scene_.generate, state_.domain, state_.walls, scene_.file,
                                                   options_.progress && rank_ == 0 ? &std::cout : nullptr);
    rows.resize(packing.position.size());
    for (std::size_t k = 0; k < rows.size(); ++k) rows[k] = {packing.position[k], packing.radius[k], {}};
  }
  p.resize(rows.size());
  p.owned = rows.size();
  const double rho = scene_.density;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    p.id[k] = k;
    p.x[k] = rows[k].position.x;
    p.y[k] = rows[k].position.y;
    p.z[k] = rows[k].position.z;
    p.vx[k] = rows[k].velocity.x;
    p.vy[k] = rows[k].velocity.y;
    p.vz[k] = rows[k].velocity.z;
    p.wx[k] = p.wy[k] = p.wz[k] = 0;
    const double r = rows[k].radius;
    p.radius[k] = r;
    const double m = rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    p.inv_mass[k] = scene_.fixed ? 0.0 : 1.0 / m;
    p.inv_inertia[k] = scene_.fixed ? 0.0 : 1.0 / (0.4 * m * r * r);
  }
}

void Simulation::restore(const io::StateRecord& r) {
  const std::string& f = options_.restart;
  if (r.scene_hash != scene_.physics_hash)
    throw InputError(f + ": checkpoint of another scene (its physics keys differ from " + scene_.file +
                     "; only time, output and solver keys may change on restart)");
  if (r.step > scene_.steps)
    throw InputError(f + ": checkpoint at step " + std::to_string(r.step) + " lies beyond the scene's last step " +
                     std::to_string(scene_.steps));
  if (r.wall_name.size() != state_.walls.size())
    throw InputError(f + ": checkpoint has " + std::to_string(r.wall_name.size()) + " walls, the scene " +
                     std::to_string(state_.walls.size()));
  Particles& p = state_.particles;
  const std::size_t n = r.id.size();
  p.resize(n);
  p.owned = n;
  const double rho = scene_.density;
  for (std::size_t k = 0; k < n; ++k) {
    p.id[k] = r.id[k];
    if (k > 0 && r.id[k] <= r.id[k - 1]) throw InputError(f + ": particle ids are not ascending");
    p.x[k] = r.position[3 * k];
    p.y[k] = r.position[3 * k + 1];
    p.z[k] = r.position[3 * k + 2];
    p.vx[k] = r.velocity[3 * k];
    p.vy[k] = r.velocity[3 * k + 1];
    p.vz[k] = r.velocity[3 * k + 2];
    p.wx[k] = r.angular_velocity[3 * k];
    p.wy[k] = r.angular_velocity[3 * k + 1];
    p.wz[k] = r.angular_velocity[3 * k + 2];
    const double rad = r.radius[k];
    p.radius[k] = rad;
    const double m = rho * 4.0 / 3.0 * std::numbers::pi * rad * rad * rad;
    p.inv_mass[k] = scene_.fixed ? 0.0 : 1.0 / m;
    p.inv_inertia[k] = scene_.fixed ? 0.0 : 1.0 / (0.4 * m * rad * rad);
  }
  auto local = [&](std::uint64_t id) -> std::uint32_t {
    const auto it = std::lower_bound(r.id.begin(), r.id.end(), id);
    if (it == r.id.end() || *it != id)
      throw InputError(f + ": a contact names particle id " + std::to_string(id) + ", which the checkpoint lacks");
    return std::uint32_t(it - r.id.begin());
  };
  ContactSet& c = state_.contacts;
  const std::size_t m = r.contact_ids.size() / 2;
  c.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    c.i[k] = local(r.contact_ids[2 * k]);
    c.j[k] = local(r.contact_ids[2 * k + 1]);
    c.nx[k] = c.ny[k] = c.nz[k] = c.gap[k] = c.inv_an[k] = c.inv_at[k] = 0;
    c.rx[k] = r.contact_impulse[3 * k];
    c.ry[k] = r.contact_impulse[3 * k + 1];
    c.rz[k] = r.contact_impulse[3 * k + 2];
  }
  WallContactSet& w = state_.wall_contacts;
  const std::size_t mw = r.wall_contact_particle.size();
  w.resize(mw);
  for (std::size_t k = 0; k < mw; ++k) {
    w.particle[k] = local(r.wall_contact_particle[k]);
    w.wall[k] = r.wall_contact_wall[k];
    if (w.wall[k] >= state_.walls.size()) throw InputError(f + ": a wall contact names a wall that does not exist");
    w.gap[k] = w.inv_an[k] = w.inv_at[k] = 0;
    w.rx[k] = r.wall_contact_impulse[3 * k];
    w.ry[k] = r.wall_contact_impulse[3 * k + 1];
    w.rz[k] = r.wall_contact_impulse[3 * k + 2];
  }
  for (std::size_t k = 0; k < state_.walls.size(); ++k) {
    Wall& wall = state_.walls[k];
    if (r.wall_name[k] != wall.name)
      throw InputError(f + ": checkpoint wall " + std::to_string(k) + " is '" + r.wall_name[k] + "', the scene's '" +
                       wall.name + "'");
    wall.point = {r.wall_position[3 * k], r.wall_position[3 * k + 1], r.wall_position[3 * k + 2]};
    wall.velocity = {r.wall_velocity[3 * k], r.wall_velocity[3 * k + 1], r.wall_velocity[3 * k + 2]};
    wall.force = {r.wall_force[3 * k], r.wall_force[3 * k + 1], r.wall_force[3 * k + 2]};
  }
  state_.step = r.step;
  first_step_ = r.step;
}

void Simulation::validate_initial_state() const {
  const Particles& p = state_.particles;
  const std::string where = scene_.source == scene::Scene::Source::File ? "particles.file" : "particles.list";
  double rmin = INFINITY, rmax = 0;
  for (double r : p.radius) rmin = std::min(rmin, r), rmax = std::max(rmax, r);
  ContactDetection detection(state_.domain);
  if (!detection.range_fits(2 * rmax + scene_.search_margin * rmin))
    throw InputError(scene_.file + ": key 'domain.periodic': every periodic extent must be at least twice the "
                     "interaction range 2 r_max + margin = " + std::to_string(2 * rmax + scene_.search_margin * rmin));
  if (!options_.restart.empty() || scene_.source == scene::Scene::Source::Generate) return;
  // Explicit grains: no overlap between two grains or with a wall.
  ContactSet found, none;
  WallContactSet found_walls, none_walls;
  Particles probe = p;
  for (auto& m : probe.inv_mass) m = 1;  // include pairs of fixed grains in the check
  detection.detect(probe, state_.walls, 0.0, none, none_walls, found, found_walls);
  for (std::size_t k = 0; k < found.size(); ++k)
    if (found.gap[k] < -1e-9 * rmin)
      throw InputError(scene_.file + ": key '" + where + "': particles " + std::to_string(p.id[found.i[k]]) + " and " +
                       std::to_string(p.id[found.j[k]]) + " overlap by " + std::to_string(-found.gap[k]));
  for (std::size_t k = 0; k < found_walls.size(); ++k)
    if (found_walls.gap[k] < -1e-9 * rmin)
      throw InputError(scene_.file + ": key 'walls." + std::to_string(found_walls.wall[k]) + "': particle " +
                       std::to_string(p.id[found_walls.particle[k]]) + " crosses the wall");
}

void Simulation::step() {
  pipeline_.run(state_);
  ++state_.step;
}

double Simulation::rotational_energy() const {
  const Particles& p = state_.particles;
  double e = 0;
  for (std::size_t k = 0; k < p.owned; ++k)
    if (p.inv_inertia[k] != 0) e += 0.5 * (p.wx[k] * p.wx[k] + p.wy[k] * p.wy[k] + p.wz[k] * p.wz[k]) / p.inv_inertia[k];
  return e;
}

double Simulation::kinetic_energy() const {
  const Particles& p = state_.particles;
  double e = 0;
  for (std::size_t k = 0; k < p.owned; ++k)
    if (p.inv_mass[k] != 0) e += 0.5 * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k] + p.vz[k] * p.vz[k]) / p.inv_mass[k];
  return e + rotational_energy();
}

Vec3 Simulation::stress_diagonal() const {
  const Particles& p = state_.particles;
  const ContactSet& c = state_.contacts;
  Vec3 s;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const double l = p.radius[c.i[k]] + p.radius[c.j[k]] + c.gap[k];  // branch length centre to centre
    s.x += c.rx[k] * c.nx[k] * l;
    s.y += c.ry[k] * c.ny[k] * l;
    s.z += c.rz[k] * c.nz[k] * l;
  }
  const WallContactSet& w = state_.wall_contacts;
  for (std::size_t k = 0; k < w.size(); ++k) {
    const Vec3 n = state_.walls[w.wall[k]].normal;
    const double l = p.radius[w.particle[k]];  // contact point to centre
    s.x += w.rx[k] * n.x * l;
    s.y += w.ry[k] * n.y * l;
    s.z += w.rz[k] * n.z * l;
  }
  return (1.0 / (state_.dt * state_.domain.volume())) * s;
}

std::vector<std::string> Simulation::series_columns() const {
  std::vector<std::string> c = {"step", "time", "dt", "iterations", "residual", "contacts", "wall_contacts",
                                "kinetic_energy", "rotational_energy", "max_overlap", "wall_seconds"};
  for (const Wall& w : state_.walls) {
    c.push_back("wall." + w.name + ".position");
    c.push_back("wall." + w.name + ".force");
  }
  for (const char* s : {"stress_xx", "stress_yy", "stress_zz"}) c.push_back(s);
  return c;
}

std::vector<double> Simulation::series_row(double wall_seconds) const {
  std::vector<double> v = {double(state_.step),
                           state_.time(),
                           state_.dt,
                           double(state_.last_solve.iterations),
                           state_.last_solve.residual,
                           double(state_.contacts.size()),
                           double(state_.wall_contacts.size()),
                           kinetic_energy(),
                           rotational_energy(),
                           state_.max_overlap,
                           wall_seconds};
  for (const Wall& w : state_.walls) {
    v.push_back(w.normal_position());
    v.push_back(0.0 - dot(w.force, w.normal));  // (0 - x: no negative zero) compressive load the grains put on the wall
  }
  const Vec3 s = stress_diagonal();
  v.push_back(s.x);
  v.push_back(s.y);
  v.push_back(s.z);
  return v;
}

io::StateRecord Simulation::record(bool from_step_start) const {
  const Particles& p = state_.particles;
  const std::size_t n = p.owned;
  io::StateRecord r;
  r.step = state_.step;
  r.time = state_.time();
  r.dt = state_.dt;
  r.ranks = ranks_;
  r.scene_hash = scene_.physics_hash;
  r.scene_name = scene_.name;
  std::vector<std::uint32_t> by_id(n);
  std::iota(by_id.begin(), by_id.end(), 0u);
  std::sort(by_id.begin(), by_id.end(), [&](std::uint32_t a, std::uint32_t b) { return p.id[a] < p.id[b]; });
  const StepStart* b = from_step_start && step_start_ && step_start_->velocities_saved ? step_start_.get() : nullptr;
  const StepStart* bi = b && b->impulses_saved ? b : nullptr;
  r.id.resize(n);
  r.radius.resize(n);
  r.position.resize(3 * n);
  r.velocity.resize(3 * n);
  r.angular_velocity.resize(3 * n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t s = by_id[k];
    r.id[k] = p.id[s];
    r.radius[k] = p.radius[s];
    r.position[3 * k] = p.x[s], r.position[3 * k + 1] = p.y[s], r.position[3 * k + 2] = p.z[s];
    if (b) {
      r.velocity[3 * k] = b->vx[s], r.velocity[3 * k + 1] = b->vy[s], r.velocity[3 * k + 2] = b->vz[s];
      r.angular_velocity[3 * k] = b->wx[s], r.angular_velocity[3 * k + 1] = b->wy[s],
                          r.angular_velocity[3 * k + 2] = b->wz[s];
    } else {
      r.velocity[3 * k] = p.vx[s], r.velocity[3 * k + 1] = p.vy[s], r.velocity[3 * k + 2] = p.vz[s];
      r.angular_velocity[3 * k] = p.wx[s], r.angular_velocity[3 * k + 1] = p.wy[s],
                          r.angular_velocity[3 * k + 2] = p.wz[s];
    }
  }
  // Contacts as (lower id, higher id), impulse of the lower on the higher, sorted by ids.
  const ContactSet& c = state_.contacts;
  std::vector<std::uint32_t> order(c.size());
  std::iota(order.begin(), order.end(), 0u);
  auto lo = [&](std::uint32_t k) { return std::min(p.id[c.i[k]], p.id[c.j[k]]); };
  auto hi = [&](std::uint32_t k) { return std::max(p.id[c.i[k]], p.id[c.j[k]]); };
  std::sort(order.begin(), order.end(),
            [&](std::uint32_t a, std::uint32_t bb) { return lo(a) != lo(bb) ? lo(a) < lo(bb) : hi(a) < hi(bb); });
  for (const std::uint32_t k : order) {
    const double sign = p.id[c.i[k]] < p.id[c.j[k]] ? 1.0 : -1.0;
    r.contact_ids.push_back(lo(k));
    r.contact_ids.push_back(hi(k));
    r.contact_impulse.push_back(sign * (bi ? bi->rx[k] : c.rx[k]));
    r.contact_impulse.push_back(sign * (bi ? bi->ry[k] : c.ry[k]));
    r.contact_impulse.push_back(sign * (bi ? bi->rz[k] : c.rz[k]));
  }
  const WallContactSet& w = state_.wall_contacts;
  order.resize(w.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t bb) {
    return p.id[w.particle[a]] != p.id[w.particle[bb]] ? p.id[w.particle[a]] < p.id[w.particle[bb]]
                                                       : w.wall[a] < w.wall[bb];
  });
  for (const std::uint32_t k : order) {
    r.wall_contact_particle.push_back(p.id[w.particle[k]]);
    r.wall_contact_wall.push_back(w.wall[k]);
    r.wall_contact_impulse.push_back(bi ? bi->wrx[k] : w.rx[k]);
    r.wall_contact_impulse.push_back(bi ? bi->wry[k] : w.ry[k]);
    r.wall_contact_impulse.push_back(bi ? bi->wrz[k] : w.rz[k]);
  }
  const std::vector<Wall>& walls = b ? b->walls : state_.walls;
  for (const Wall& wall : walls) {
    r.wall_name.push_back(wall.name);
    for (int a = 0; a < 3; ++a) {
      r.wall_position.push_back(wall.point[a]);
      r.wall_velocity.push_back(wall.velocity[a]);
      r.wall_force.push_back(wall.force[a]);
    }
  }
  return r;
}

void Simulation::write_checkpoint(bool from_step_start) {
  io::write_state_file(numbered(options_.output_dir, "checkpoint", state_.step), record(from_step_start), comm_, true);
}

void Simulation::write_snapshot() {
  const std::string path = numbered(options_.output_dir, "snap", state_.step);
  io::write_state_file(path, record(), comm_, false);
  const std::string file = fs::path(path).filename().string();
  snapshots_.erase(std::remove_if(snapshots_.begin(), snapshots_.end(),
                                  [&](const io::XdmfEntry& e) { return e.h5_file == file; }),
                   snapshots_.end());
  snapshots_.push_back({file, state_.time(), state_.particles.owned});
  if (rank_ == 0) io::write_xdmf_series((fs::path(options_.output_dir) / "snapshots.xdmf").string(), snapshots_);
}

void Simulation::write_profile() const {
  if (rank_ != 0) return;
  io::write_profile_json((fs::path(options_.output_dir) / "profile.json").string(), ranks_,
                         state_.step - first_step_, state_.contact_updates, pipeline_.timings());
}

void Simulation::progress_line(double wall_seconds) const {
  if (!options_.progress || rank_ != 0) return;
  const double done = double(state_.step) / double(scene_.steps);
  const double per_step = wall_seconds / double(std::max<std::uint64_t>(1, state_.step - first_step_));
  std::printf("step %" PRIu64 "/%" PRIu64 " (%5.1f%%) t=%.6g iterations=%" PRIu64
              " residual=%.2e contacts=%zu ETA %.0f s\n",
              state_.step, scene_.steps, 100 * done, state_.time(), state_.last_solve.iterations,
              state_.last_solve.residual, state_.contacts.size() + state_.wall_contacts.size(),
              per_step * double(scene_.steps - state_.step));
  std::fflush(stdout);
}

int Simulation::run() {
  started_ = std::chrono::steady_clock::now();
  const std::string& dir = options_.output_dir;
  const std::string series_path = (fs::path(dir) / "series.csv").string();
  std::unique_ptr<io::SeriesWriter> series;
  if (!options_.restart.empty() && fs::exists(series_path)) {
    // Continue the series of the interrupted run: rows past the restart step are dropped.
    // Checked before anything is written, since a wrong header is bad input.
    series = std::make_unique<io::SeriesWriter>(series_path, series_columns(), io::SeriesWriter::RestartFrom{state_.step});
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      if (name.size() != 16 || name.rfind("snap_", 0) != 0 || e.path().extension() != ".h5") continue;
      const std::uint64_t s = std::stoull(name.substr(5, 8));
      if (s > state_.step) continue;
      const io::StateRecord r = io::read_state_file(e.path().string(), comm_);
      snapshots_.push_back({name, r.time, r.id.size()});
    }
    std::sort(snapshots_.begin(), snapshots_.end(),
              [](const io::XdmfEntry& a, const io::XdmfEntry& b) { return a.h5_file < b.h5_file; });
  } else {
    fs::create_directories(dir);
    series = std::make_unique<io::SeriesWriter>(series_path, series_columns());
    series->append(series_row(0.0));
  }
  if (rank_ == 0) {
    const std::string path = (fs::path(dir) / "scene.resolved.yaml").string();
    {
      std::ofstream out(path + ".tmp");
      out << scene::emit_resolved(scene_);
    }
    fs::rename(path + ".tmp", path);
  }
  g_stop_signal = 0;
  std::signal(SIGTERM, on_stop_signal);
  std::signal(SIGUSR1, on_stop_signal);
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count(); };
  const auto& out = scene_.output;
  while (state_.step < scene_.steps) {
    if (g_stop_signal) {
      write_checkpoint(false);
      write_profile();
      if (rank_ == 0)
        std::fprintf(stderr, "wetcd: stopped by signal %d at step %" PRIu64 "; checkpoint written\n",
                     int(g_stop_signal), state_.step);
      return kStoppedBySignal;
    }
    try {
      step();
    } catch (const RuntimeFailure& e) {
      write_checkpoint(true);
      write_profile();
      if (rank_ == 0)
        std::fprintf(stderr, "wetcd: runtime failure: %s; checkpoint of step %" PRIu64 " written\n", e.what(),
                     state_.step);
      return kRuntimeFailure;
    }
    const std::uint64_t s = state_.step;
    const bool last = s == scene_.steps;
    if (s % out.every == 0 || last) {
      const double t = seconds();
      series->append(series_row(t));
      progress_line(t);
    }
    if ((out.snapshot_every && s % out.snapshot_every == 0) || last) write_snapshot();
    if ((out.checkpoint_every && s % out.checkpoint_every == 0) || last) write_checkpoint(false);
  }
  write_profile();
  return kDone;
}

}  // namespace wetcd
