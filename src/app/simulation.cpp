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

#include "wetcd/app/non_finite_guard.hpp"
#include "wetcd/app/pendular_stages.hpp"
#include "wetcd/app/pressure_stages.hpp"
#include "wetcd/pores/triangulation.hpp"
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

void install_stop_signal_handlers() {
  std::signal(SIGTERM, on_stop_signal);
  std::signal(SIGUSR1, on_stop_signal);
}

Simulation::Simulation(scene::Scene scene, RunOptions options, MPI_Comm comm)
    : scene_(std::move(scene)), options_(std::move(options)), comm_(comm) {
  rank_ = parallel::Communicator(comm_).rank();
  ranks_ = parallel::Communicator(comm_).size();
  if (options_.output_dir.empty()) options_.output_dir = (fs::path("out") / scene_.name).string();
  state_.domain = make_domain(scene_);
  state_.gravity = scene_.gravity;
  state_.dt = scene_.dt;
  state_.walls = make_walls(scene_);
  if (pendular()) {
    std::shared_ptr<const liquid::BridgeTable> table;
    try {
      table = std::make_shared<const liquid::BridgeTable>(liquid::BridgeTable::read(scene_.liquid.bridge_table));
    } catch (const InputError& e) {
      throw InputError(scene_.file + ": key 'liquid.bridge_table': " + e.what());
    }
    const auto& th = table->axes().theta;
    if (scene_.liquid.contact_angle < th.front() || scene_.liquid.contact_angle > th.back() + 1e-12)
      throw InputError(scene_.file + ": key 'liquid.contact_angle': the bridge table " + scene_.liquid.bridge_table +
                       " covers " + std::to_string(th.front() * 180 / std::numbers::pi) + " to " +
                       std::to_string(th.back() * 180 / std::numbers::pi) + " degrees");
    if (scene_.liquid.max_bridge_volume > table->axes().volume.back())
      throw InputError(scene_.file + ": key 'liquid.max_bridge_volume': the bridge table " + scene_.liquid.bridge_table +
                       " ends at V/R^3 = " + std::to_string(table->axes().volume.back()));
    law_ = std::make_shared<const liquid::BridgeLaw>(scene_.liquid, table);
  }
  std::vector<std::int32_t> saved_owners;
  int saved_ranks = 0;
  io::StateRecord restart_record;  // kept for the pore liquid, restored once its network is built
  if (!options_.restart.empty()) {
    restart_record = io::read_state_file(options_.restart, comm_);
    const io::StateRecord& r = restart_record;
    restore(r);
    saved_owners = r.bin_owner;
    saved_ranks = r.ranks;
  } else {
    build_particles();
    glue_to_walls();
    if (pendular()) {
      double rmin_all = INFINITY;
      for (double r : state_.particles.radius) rmin_all = std::min(rmin_all, r);
      std::vector<char> dry(state_.particles.size());
      for (std::size_t k = 0; k < dry.size(); ++k) dry[k] = state_.glued_wall(state_.particles.id[k]) >= 0;
      state_.pending_bridges = initial_liquid(state_.particles, state_.domain, state_.walls, scene_.liquid, *law_,
                                              scene_.search_margin * rmin_all, scene_.file, dry);
      state_.pending_records = true;
      // Their pressure and force at the set-up positions (every rank holds every grain here).
      const Particles& p = state_.particles;
      auto index = [&](std::uint64_t id) {
        return std::uint32_t(std::lower_bound(p.id.begin(), p.id.end(), id) - p.id.begin());
      };
      for (const auto& b : state_.pending_bridges) {
        const std::uint32_t i = index(b.lo), j = index(b.hi);
        double n[3];
        const double gap = pair_gap(state_.domain, p, i, j, n), R = liquid::pair_radius(p.radius[i], p.radius[j]);
        state_.pending_bridge_values.emplace_back(law_->pressure(b.volume, gap, R), law_->force(b.volume, gap, R));
      }
    }
  }
  if (!options_.restart.empty()) restore_glue(restart_record);
  if (pressure_model()) {
    build_pore_liquid();
    if (!options_.restart.empty()) restore_pore_liquid(restart_record);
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
  // Bins of the decomposition: the interaction range plus a skin (parallel.skin largest radii),
  // the most a grain may travel (relative to a neighbour) in one step.
  double rmin = INFINITY, rmax = 0;
  for (double r : state_.particles.radius) rmin = std::min(rmin, r), rmax = std::max(rmax, r);
  const double skin = scene_.skin * rmax;
  const double bin_edge = 2 * rmax + std::max(scene_.search_margin * rmin, liquid_reach(rmax)) + skin;
  ctx_ = std::make_shared<parallel::Context>(comm_, state_.domain, bin_edge);
  ctx_->imbalance_threshold = scene_.imbalance_threshold;
  guard_ = std::make_unique<NonFiniteGuard>(ctx_->comm);
  ctx_->rebalance_every = scene_.rebalance_every;
  // A restart on the rank count that wrote the checkpoint continues with its partition.
  const bool same_partition = saved_ranks == ranks_ && ctx_->decomposition.adopt(saved_owners);
  distribute(!same_partition);
  add_dry_stages(pipeline_, scene_, state_, ctx_, rmax, bin_edge - 2 * rmax);
  if (pendular()) add_pendular_stages(pipeline_, scene_, ctx_, law_, state_.domain);
  if (pressure_model()) {
    if (pore_coupling_) {
      imbibition_->grain_forces(pore_coupling_->force);  // for the first step
      pipeline_.insert_after("predict", std::make_unique<PoreLiquidForces>(pore_coupling_));
    }
    pipeline_.add(std::make_unique<PoreLiquidUpdate>(imbibition_, pore_coupling_, comm_));
  }
}

void Simulation::build_pore_liquid() {
  // Every rank holds the whole packing here (before distribute()): the network is built from it,
  // the same on every rank. Its vertices refer to grain slots, the grains in ascending id order
  // (so that a restart, which reads the grains in another order, builds the same network).
  const std::string& f = scene_.file;
  if (state_.domain.periodic[2])
    throw InputError(f + ": key 'domain.periodic': liquid.model: pressure needs z non-periodic (the reservoir "
                         "is connected on a z side)");
  const scene::LiquidSpec& L = scene_.liquid;
  for (int a = 0; a < 2; ++a)
    if (L.liquid_density > 0 && state_.domain.periodic[a] && std::abs(scene_.gravity[a]) > 0)
      throw InputError(f + ": key 'gravity': with liquid.density > 0 gravity must be perpendicular to the periodic "
                           "axes (the hydrostatic pressure would not be periodic)");
  const Particles& p = state_.particles;
  std::vector<std::uint32_t> order(p.size());
  for (std::uint32_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return p.id[a] < p.id[b]; });
  std::vector<std::uint64_t> slot_id(p.size());
  pore_slot_radius_.resize(p.size());
  std::vector<Vec3> slot_x(p.size());
  double rmax = 0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    slot_id[k] = p.id[order[k]];
    slot_x[k] = p.position(order[k]);
    pore_slot_radius_[k] = p.radius[order[k]];
    rmax = std::max(rmax, p.radius[order[k]]);
  }
  pore_input_ = pores::TriangulationInput{};
  pore_input_.domain = state_.domain;
  std::array<bool, 3> wall_axis{false, false, false};
  for (const Wall& w : state_.walls) {
    int axes = 0;
    for (int a = 0; a < 3; ++a) axes += std::abs(w.normal[a]) > 1e-12;
    if (axes != 1)
      throw InputError(f + ": key 'walls': liquid.model: pressure needs walls normal to x, y or z (wall '" + w.name + "')");
    if (!scene_.fixed && (w.control != Wall::Control::Kinematic || norm(w.velocity) != 0))
      throw InputError(f + ": key 'walls': liquid.model: pressure with moving grains needs fixed walls (wall '" +
                       w.name + "' moves; the network's wall feet stay on the wall planes)");
    for (int a = 0; a < 3; ++a) wall_axis[a] = wall_axis[a] || std::abs(w.normal[a]) > 1e-12;
    pore_input_.walls.push_back({w.point, w.normal});
  }
  pore_input_.image_shell = 8 * rmax;
  pore_input_.front_axis = 2;
  pore_input_.boundary_layer = 0;
  if (!(L.entry_depth > 0)) {
    scene_.liquid.entry_depth = rmax;
    scene_.resolved["liquid"]["entry_depth"] = rmax;
  }
  pores::PoreNetwork net;
  try {
    net = triangulate_grains(slot_x);
  } catch (const InputError& e) {
    throw InputError(f + ": key 'particles': pore network: " + e.what());
  }
  pore_slot_id_ = slot_id;
  pores::ImbibitionParameters par;
  par.surface_tension = L.surface_tension;
  par.contact_angle = L.contact_angle;
  par.viscosity = L.viscosity;
  par.liquid_density = L.liquid_density;
  par.gravity = scene_.gravity;
  par.reservoir_pressure = L.reservoir_pressure;
  par.entry_top = L.entry_top;
  par.entry_depth = scene_.liquid.entry_depth;
  par.drainage_lambda = L.drainage_lambda;
  par.tolerance = L.pressure_tolerance;
  imbibition_ = std::make_shared<pores::PressureImbibition>(std::move(net), par, comm_);
  if (!scene_.fixed) {
    pore_coupling_ = std::make_shared<PoreGrainCoupling>(std::move(slot_id));
    pore_coupling_->followed = slot_x;
    pore_coupling_->domain = state_.domain;
    pore_coupling_->wall_axis = wall_axis;
    pore_coupling_->delaunay_tolerance = L.delaunay_tolerance;
    pore_coupling_->rebuild = [this](std::span<const Vec3> x) {
      try {
        return triangulate_grains(x);
      } catch (const InputError& e) {  // the grains moved into a state the network refuses
        throw RuntimeFailure(std::string("pore network rebuild: ") + e.what());
      }
    };
  }
}

pores::PoreNetwork Simulation::triangulate_grains(std::span<const Vec3> x) {
  pore_slot_x_.resize(x.size()), pore_slot_y_.resize(x.size()), pore_slot_z_.resize(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) pore_slot_x_[k] = x[k].x, pore_slot_y_[k] = x[k].y, pore_slot_z_[k] = x[k].z;
  pore_input_.x = pore_slot_x_, pore_input_.y = pore_slot_y_, pore_input_.z = pore_slot_z_;
  pore_input_.radius = pore_slot_radius_;
  return pores::build_pore_network(pore_input_, comm_);  // each rank triangulates its slab (docs/PORES.md)
}

void Simulation::restore_pore_liquid(const io::StateRecord& r) {
  const std::string& f = options_.restart;
  if (!r.has_pores) throw InputError(f + ": checkpoint without a pore network (/pores)");
  // Every rank read all rows (the network is replicated).
  std::vector<std::uint32_t> state = r.pore_cell_state, cell_vertex = r.pore_cell_vertex;
  std::vector<std::uint64_t> vertex_grain = r.pore_vertex_grain;
  std::vector<double> content = r.pore_cell_content, pressure = r.pore_cell_pressure,
                      inflow = r.pore_reservoir_inflow;
  const pores::PoreNetwork& net = imbibition_->network();
  bool same = state.size() == net.cells() && cell_vertex.size() == 4 * net.cells() && inflow.size() == 1 &&
              vertex_grain.size() == net.vertices();
  for (std::size_t v = 0; same && v < net.vertices(); ++v) same = vertex_grain[v] == pore_slot_id_[net.vertex_grain[v]];
  for (std::size_t c = 0; same && c < net.cells(); ++c)
    for (int k = 0; k < 4; ++k) same = same && cell_vertex[4 * c + k] == net.cell_vertex[c][k];
  if (!same && (scene_.fixed || inflow.size() != 1 || content.size() != state.size() ||
                pressure.size() != state.size() || cell_vertex.size() != 4 * state.size() ||
                r.pore_cell_volume.size() != state.size() || r.pore_vertex_position.size() != 3 * vertex_grain.size()))
    throw InputError(f + ": the checkpoint's pore network (" + std::to_string(state.size()) +
                     " cells) is not the one the scene's grains give (" + std::to_string(net.cells()) + " cells)");
  std::vector<pores::PoreState> st(state.size());
  for (std::size_t c = 0; c < st.size(); ++c) {
    if (state[c] > 3) throw InputError(f + ": /pores/cell_state holds " + std::to_string(state[c]) + " (0 to 3)");
    st[c] = pores::PoreState(state[c]);
  }
  if (same) {
    imbibition_->restore(st, content, pressure, inflow[0]);
  } else {
    // Moving grains, a checkpoint written at a failure or a signal (the regular ones are written
    // right after a rebuild, which this run repeats): carry its liquid onto the network the grains
    // give now, as a rebuild would.
    pores::PoreNetwork old;
    const std::size_t nv = vertex_grain.size();
    old.vx.resize(nv), old.vy.resize(nv), old.vz.resize(nv);
    for (std::size_t v = 0; v < nv; ++v)
      old.vx[v] = r.pore_vertex_position[3 * v], old.vy[v] = r.pore_vertex_position[3 * v + 1],
      old.vz[v] = r.pore_vertex_position[3 * v + 2];
    old.cell_vertex.resize(st.size());
    for (std::size_t c = 0; c < st.size(); ++c)
      for (int k = 0; k < 4; ++k) {
        if (cell_vertex[4 * c + k] >= nv) throw InputError(f + ": /pores/cell_vertex names a vertex beyond /pores/vertex_grain");
        old.cell_vertex[c][k] = cell_vertex[4 * c + k];
      }
    old.pore_volume = r.pore_cell_volume;
    imbibition_->restore(std::vector<pores::PoreState>(net.cells(), pores::PoreState::Empty),
                         std::vector<double>(net.cells(), 0.0), std::vector<double>(net.cells(), 0.0), inflow[0]);
    imbibition_->carry_liquid(old, st, content, pressure, state_.domain);
    if (rank_ == 0)
      std::fprintf(stderr, "wetcd: %s: the checkpoint's pore network differs from the grains' (written at a failure "
                   "or a signal): its liquid is carried onto the new network\n", f.c_str());
  }
}

void Simulation::glue_to_walls() {
  // Glued grains travel rigidly with their wall, so their distance to it, and with it the
  // glued set, is the same when a restart recomputes it.
  Particles& p = state_.particles;
  std::vector<char> glued(p.size(), 0);
  for (std::size_t w = 0; w < scene_.walls.size(); ++w) {
    const double depth = scene_.walls[w].glue_depth;
    if (!(depth > 0)) continue;
    const Wall& wall = state_.walls[w];
    for (std::size_t k = 0; k < p.size(); ++k) {
      if (glued[k] || dot(p.position(k) - wall.point, wall.normal) - p.radius[k] >= depth) continue;
      glued[k] = 1;
      state_.glued.emplace_back(p.id[k], std::uint32_t(w));
      p.inv_mass[k] = p.inv_inertia[k] = 0;
      p.film[k] = 0;  // rough walls are dry
      p.vx[k] = wall.velocity.x, p.vy[k] = wall.velocity.y, p.vz[k] = wall.velocity.z;
      p.wx[k] = p.wy[k] = p.wz[k] = 0;
    }
  }
  std::sort(state_.glued.begin(), state_.glued.end());
}

void Simulation::restore_glue(const io::StateRecord& r) {
  if (r.glued_wall.empty()) {
    // A checkpoint written before the glued set was stored: recompute it from the positions
    // (exact only while no free grain has come within a wall's glue_depth).
    if (rank_ == 0 && std::any_of(scene_.walls.begin(), scene_.walls.end(), [](const auto& w) { return w.glue_depth > 0; }))
      std::fprintf(stderr, "wetcd: %s: checkpoint without /particles/glued_wall (an older version wrote it): the "
                   "glued grains are found again from the positions; the restart may not continue bitwise\n",
                   options_.restart.c_str());
    glue_to_walls();
    return;
  }
  // The set the run started with, kept as it was: positions and velocities stay as written.
  Particles& p = state_.particles;
  state_.glued.clear();
  for (std::size_t k = 0; k < r.glued_wall.size(); ++k) {
    if (r.glued_wall[k] < 0) continue;
    if (!(scene_.walls[r.glued_wall[k]].glue_depth > 0))
      throw InputError(options_.restart + ": particle " + std::to_string(r.id[k]) + " is glued to wall '" +
                       state_.walls[r.glued_wall[k]].name + "', which the scene gives no glue_depth");
    state_.glued.emplace_back(r.id[k], std::uint32_t(r.glued_wall[k]));
  }
  std::sort(state_.glued.begin(), state_.glued.end());
  for (std::size_t k = 0; k < p.size(); ++k)
    if (state_.glued_wall(p.id[k]) >= 0) p.inv_mass[k] = p.inv_inertia[k] = 0;
}

double Simulation::liquid_reach(double rmax) const {
  // The longest a bridge can be stretched: the rupture gap of the largest bridge on the largest grains.
  return law_ ? law_->rupture_gap(law_->max_volume(rmax), rmax) : 0.0;
}

void Simulation::distribute(bool partition) {
  // Every rank built or read the same particles; the decomposition (METIS) picks each rank's.
  Particles& p = state_.particles;
  if (partition) ctx_->decomposition.partition(p, ContactSet{}, true);
  if (ranks_ == 1) return;
  Particles mine;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (ctx_->decomposition.owner_of(p, k) == rank_) parallel::append(mine, parallel::pack(p, k));
  mine.owned = mine.size();
  std::vector<std::uint64_t> ids(mine.id);
  std::sort(ids.begin(), ids.end());
  auto owned = [&](std::uint64_t id) { return std::binary_search(ids.begin(), ids.end(), id); };
  std::vector<parallel::ContactRecord> contacts;
  for (const auto& r : state_.pending_contacts)
    if (owned(r.lo)) contacts.push_back(r);
  std::vector<parallel::WallContactRecord> walls;
  for (const auto& r : state_.pending_wall_contacts)
    if (owned(r.particle)) walls.push_back(r);
  std::vector<parallel::BridgeRecord> bridges;
  std::vector<std::pair<double, double>> bridge_values;
  for (std::size_t k = 0; k < state_.pending_bridges.size(); ++k)
    if (owned(state_.pending_bridges[k].lo)) {
      bridges.push_back(state_.pending_bridges[k]);
      bridge_values.push_back(state_.pending_bridge_values[k]);
    }
  state_.pending_contacts.swap(contacts);
  state_.pending_wall_contacts.swap(walls);
  state_.pending_bridges.swap(bridges);
  state_.pending_bridge_values.swap(bridge_values);
  p = std::move(mine);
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
                     "; only time, output, solver and parallel keys may change on restart)");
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
  auto known = [&](std::uint64_t id) {
    if (!std::binary_search(r.id.begin(), r.id.end(), id))
      throw InputError(f + ": a contact names particle id " + std::to_string(id) + ", which the checkpoint lacks");
  };
  const std::size_t m = r.contact_ids.size() / 2;
  state_.pending_contacts.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    const std::uint64_t lo = r.contact_ids[2 * k], hi = r.contact_ids[2 * k + 1];
    known(lo);
    known(hi);
    if (!(lo < hi)) throw InputError(f + ": contact " + std::to_string(k) + " is not ordered by ids");
    state_.pending_contacts[k] = {lo, hi, r.contact_impulse[3 * k], r.contact_impulse[3 * k + 1],
                                  r.contact_impulse[3 * k + 2]};
  }
  const std::size_t mw = r.wall_contact_particle.size();
  state_.pending_wall_contacts.resize(mw);
  for (std::size_t k = 0; k < mw; ++k) {
    known(r.wall_contact_particle[k]);
    if (r.wall_contact_wall[k] >= state_.walls.size())
      throw InputError(f + ": a wall contact names a wall that does not exist");
    state_.pending_wall_contacts[k] = {r.wall_contact_particle[k], r.wall_contact_wall[k], r.wall_contact_impulse[3 * k],
                                       r.wall_contact_impulse[3 * k + 1], r.wall_contact_impulse[3 * k + 2]};
  }
  if (pendular()) {
    if (r.film_volume.size() != n) throw InputError(f + ": checkpoint without liquid (/particles/film_volume)");
    p.film = r.film_volume;
    const std::size_t nb = r.bridge_volume.size();
    state_.pending_bridges.resize(nb);
    state_.pending_bridge_values.resize(nb);
    for (std::size_t k = 0; k < nb; ++k) {
      const std::uint64_t lo = r.bridge_ids[2 * k], hi = r.bridge_ids[2 * k + 1];
      known(lo);
      known(hi);
      if (!(lo < hi)) throw InputError(f + ": bridge " + std::to_string(k) + " is not ordered by ids");
      if (!(r.bridge_volume[k] >= 0)) throw InputError(f + ": bridge " + std::to_string(k) + " has a negative volume");
      state_.pending_bridges[k] = {lo, hi, r.bridge_volume[k]};
      state_.pending_bridge_values[k] = {r.bridge_pressure[k], r.bridge_force[k]};
    }
  }
  state_.pending_records = true;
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
  const double range = 2 * rmax + std::max(scene_.search_margin * rmin, liquid_reach(rmax));
  if (!detection.range_fits(range))
    throw InputError(scene_.file + ": key 'domain.periodic': every periodic extent must be at least twice the "
                     "interaction range 2 r_max + max(margin, bridge rupture gap) = " + std::to_string(range));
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
  // The state the step starts from, kept for the checkpoint of a failure (copy assignment:
  // the arrays keep their capacity, so this allocates only while the problem grows).
  step_start_state_ = state_;
  if (ranks_ > 1) {
    const auto& owners = ctx_->decomposition.owners();
    step_start_owners_.assign(owners.begin(), owners.end());
  }
  pipeline_.run(state_, [this](const SimulationState& s, const std::string& stage) { guard_->check(s, stage); });
  ++state_.step;
}

double Simulation::rotational_energy() const {
  const Particles& p = state_.particles;
  double e = 0;
  for (std::size_t k = 0; k < p.owned; ++k)
    if (p.inv_inertia[k] != 0) e += 0.5 * (p.wx[k] * p.wx[k] + p.wy[k] * p.wy[k] + p.wz[k] * p.wz[k]) / p.inv_inertia[k];
  return ctx_->comm.sum(e);
}

double Simulation::kinetic_energy() const {
  const Particles& p = state_.particles;
  double e = 0;
  for (std::size_t k = 0; k < p.owned; ++k)
    if (p.inv_mass[k] != 0) e += 0.5 * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k] + p.vz[k] * p.vz[k]) / p.inv_mass[k];
  return ctx_->comm.sum(e) + rotational_energy();
}

Vec3 Simulation::stress_diagonal() const {
  const Particles& p = state_.particles;
  const ContactSet& c = state_.contacts;
  double s[3] = {0, 0, 0};
  for (std::size_t k = 0; k < c.size(); ++k) {
    const double l = p.radius[c.i[k]] + p.radius[c.j[k]] + c.gap[k];  // branch length centre to centre
    s[0] += c.rx[k] * c.nx[k] * l;
    s[1] += c.ry[k] * c.ny[k] * l;
    s[2] += c.rz[k] * c.nz[k] * l;
  }
  const WallContactSet& w = state_.wall_contacts;
  for (std::size_t k = 0; k < w.size(); ++k) {
    const Vec3 n = state_.walls[w.wall[k]].normal;
    const double l = p.radius[w.particle[k]];  // contact point to centre
    s[0] += w.rx[k] * n.x * l;
    s[1] += w.ry[k] * n.y * l;
    s[2] += w.rz[k] * n.z * l;
  }
  ctx_->comm.sum(s);
  const double scale = 1.0 / (state_.dt * state_.domain.volume());
  return {scale * s[0], scale * s[1], scale * s[2]};
}

std::vector<std::string> Simulation::series_columns() const {
  std::vector<std::string> c = {"step", "time", "dt", "iterations", "residual", "contacts", "wall_contacts",
                                "kinetic_energy", "rotational_energy", "max_overlap", "imbalance", "migrated", "wall_seconds"};
  for (const Wall& w : state_.walls) {
    c.push_back("wall." + w.name + ".position");
    c.push_back("wall." + w.name + ".force");
  }
  for (const char* s : {"stress_xx", "stress_yy", "stress_zz"}) c.push_back(s);
  if (pendular())
    for (const char* s : {"liquid_volume", "film_volume", "bridge_volume", "bridges", "ruptures", "bridges_formed",
                          "capillary_force", "film_flow_slowed"})
      c.push_back(s);
  if (pressure_model())
    for (const char* s : {"liquid_volume", "reservoir_inflow", "saturated_pores", "front_height", "pressure_iterations",
                          "pores_filled", "pores_drained", "liquid_substeps", "network_rebuilds",
                          "liquid_force"})
      c.push_back(s);
  return c;
}

std::pair<double, double> Simulation::liquid_volumes() const {
  const Particles& p = state_.particles;
  double v[2] = {0, 0};
  for (std::size_t k = 0; k < p.owned; ++k) v[0] += p.film[k];
  for (double b : state_.bridges.volume) v[1] += b;
  if (state_.pending_records)  // the bridges of a checkpoint or the set-up, before the first step
    for (const auto& b : state_.pending_bridges) v[1] += b.volume;
  ctx_->comm.sum(v);
  return {v[0], v[1]};
}

std::vector<double> Simulation::series_row(double wall_seconds) {
  const parallel::Communicator& comm = ctx_->comm;
  std::vector<double> v = {double(state_.step),
                           state_.time(),
                           state_.dt,
                           double(state_.last_solve.iterations),
                           state_.last_solve.residual,
                           double(comm.sum(std::uint64_t(state_.contacts.size()))),
                           double(comm.sum(std::uint64_t(state_.wall_contacts.size()))),
                           kinetic_energy(),
                           rotational_energy(),
                           comm.max(state_.max_overlap),
                           ctx_->decomposition.imbalance(state_.particles, state_.contacts),
                           double(comm.sum(ctx_->ghosts.migrated())),
                           wall_seconds};
  for (const Wall& w : state_.walls) {
    v.push_back(w.normal_position());
    v.push_back(0.0 - dot(w.force, w.normal));  // (0 - x: no negative zero) compressive load on the wall
  }
  const Vec3 s = stress_diagonal();
  v.push_back(s.x);
  v.push_back(s.y);
  v.push_back(s.z);
  if (pendular()) {
    const auto [film, bridges] = liquid_volumes();
    double force = 0;
    for (double f : state_.bridges.force) force += f;
    v.push_back(film + bridges);
    v.push_back(film);
    v.push_back(bridges);
    v.push_back(double(comm.sum(std::uint64_t(state_.pending_records ? state_.pending_bridges.size() : state_.bridges.size()))));
    v.push_back(double(comm.sum(state_.ruptures - ruptures_reported_)));
    v.push_back(double(comm.sum(state_.formations - formations_reported_)));
    v.push_back(comm.sum(force));
    v.push_back(double(comm.sum(state_.film_flow_limited - slowed_reported_)));
    ruptures_reported_ = state_.ruptures;
    formations_reported_ = state_.formations;
    slowed_reported_ = state_.film_flow_limited;
  }
  if (pressure_model()) {
    const pores::ImbibitionReport& rep = imbibition_->report();
    v.push_back(imbibition_->liquid_volume());
    v.push_back(imbibition_->reservoir_inflow());
    v.push_back(double(imbibition_->saturated_pores()));
    v.push_back(imbibition_->front_height());
    v.push_back(double(rep.pressure_iterations));
    v.push_back(double(rep.filled - filled_reported_));
    v.push_back(double(rep.drained - drained_reported_));
    v.push_back(double(rep.substeps));
    v.push_back(double(rep.rebuilds - rebuilds_reported_));
    double force = 0;  // sum of the magnitudes on the grains (moving grains; 0 when fixed)
    if (pore_coupling_) {
      const std::vector<double>& F = pore_coupling_->force;
      for (std::size_t k = 0; k + 2 < F.size(); k += 3) force += std::sqrt(F[k] * F[k] + F[k + 1] * F[k + 1] + F[k + 2] * F[k + 2]);
    }
    v.push_back(force);
    rebuilds_reported_ = rep.rebuilds;
    filled_reported_ = rep.filled;
    drained_reported_ = rep.drained;
  }
  return v;
}

io::StateRecord Simulation::record(bool at_failure) const {
  const Particles& p = state_.particles;
  const parallel::Communicator& comm = ctx_->comm;
  const int P = comm.size();
  const std::size_t n = p.owned;
  const std::uint64_t total = comm.sum(std::uint64_t(n));
  // The rows of a file are in global id order; rank r writes ids [r N / P, (r+1) N / P).
  auto target = [&](std::uint64_t id) {
    return total == 0 ? 0 : int(std::min<std::uint64_t>(P - 1, (unsigned __int128)id * P / total));
  };
  std::vector<std::vector<parallel::ParticleRecord>> out(P);
  for (std::size_t k = 0; k < n; ++k) {
    const parallel::ParticleRecord r = parallel::pack(p, k);
    out[target(r.id)].push_back(r);
  }
  std::vector<std::vector<parallel::ContactRecord>> out_contacts(P);
  const ContactSet& c = state_.contacts;
  // Before the first neighbour search (or where nothing moves) the per-pair state is still
  // held as the records of the set-up or the checkpoint.
  const bool pending = state_.pending_records;
  for (std::size_t k = 0; pending && k < state_.pending_contacts.size(); ++k)
    out_contacts[target(state_.pending_contacts[k].lo)].push_back(state_.pending_contacts[k]);
  for (std::size_t k = 0; !pending && k < c.size(); ++k) {
    const std::uint64_t a = p.id[c.i[k]], bb = p.id[c.j[k]];
    const double sign = a < bb ? 1.0 : -1.0;
    const parallel::ContactRecord rec{std::min(a, bb), std::max(a, bb), sign * c.rx[k], sign * c.ry[k], sign * c.rz[k]};
    out_contacts[target(rec.lo)].push_back(rec);
  }
  struct BridgeRow {
    std::uint64_t lo, hi;
    double volume, pressure, force;
  };
  std::vector<std::vector<BridgeRow>> out_bridges(P);
  if (pendular() && pending) {
    for (std::size_t k = 0; k < state_.pending_bridges.size(); ++k) {
      const parallel::BridgeRecord& b = state_.pending_bridges[k];
      const auto [pressure, force] = state_.pending_bridge_values[k];
      out_bridges[target(b.lo)].push_back({b.lo, b.hi, b.volume, pressure, force});
    }
  } else if (pendular()) {
    const BridgeSet& br = state_.bridges;
    for (std::size_t k = 0; k < br.size(); ++k) {
      const std::uint32_t i = br.i[k], j = br.j[k];
      const double R = liquid::pair_radius(p.radius[i], p.radius[j]);
      double nrm[3];
      const double gap = pair_gap(state_.domain, p, i, j, nrm);
      const BridgeRow row{std::min(p.id[i], p.id[j]), std::max(p.id[i], p.id[j]), br.volume[k],
                          law_->pressure(br.volume[k], gap, R), br.force[k]};
      out_bridges[target(row.lo)].push_back(row);
    }
  }
  std::vector<std::vector<parallel::WallContactRecord>> out_walls(P);
  const WallContactSet& w = state_.wall_contacts;
  for (std::size_t k = 0; pending && k < state_.pending_wall_contacts.size(); ++k)
    out_walls[target(state_.pending_wall_contacts[k].particle)].push_back(state_.pending_wall_contacts[k]);
  for (std::size_t k = 0; !pending && k < w.size(); ++k) {
    const parallel::WallContactRecord rec{p.id[w.particle[k]], w.wall[k], w.rx[k], w.ry[k], w.rz[k]};
    out_walls[target(rec.particle)].push_back(rec);
  }
  std::vector<parallel::ParticleRecord> particles;
  for (const auto& part : comm.exchange(out)) particles.insert(particles.end(), part.begin(), part.end());
  std::vector<parallel::ContactRecord> contacts;
  for (const auto& part : comm.exchange(out_contacts)) contacts.insert(contacts.end(), part.begin(), part.end());
  std::vector<parallel::WallContactRecord> wall_contacts;
  for (const auto& part : comm.exchange(out_walls)) wall_contacts.insert(wall_contacts.end(), part.begin(), part.end());
  std::vector<BridgeRow> bridges;
  for (const auto& part : comm.exchange(out_bridges)) bridges.insert(bridges.end(), part.begin(), part.end());
  std::sort(bridges.begin(), bridges.end(),
            [](const auto& x, const auto& y) { return x.lo != y.lo ? x.lo < y.lo : x.hi < y.hi; });
  std::sort(particles.begin(), particles.end(), [](const auto& x, const auto& y) { return x.id < y.id; });
  std::sort(contacts.begin(), contacts.end(),
            [](const auto& x, const auto& y) { return x.lo != y.lo ? x.lo < y.lo : x.hi < y.hi; });
  std::sort(wall_contacts.begin(), wall_contacts.end(), [](const auto& x, const auto& y) {
    return x.particle != y.particle ? x.particle < y.particle : x.wall < y.wall;
  });

  io::StateRecord r;
  r.step = state_.step;
  r.time = state_.time();
  r.dt = state_.dt;
  r.ranks = ranks_;
  r.scene_hash = scene_.physics_hash;
  r.scene_name = scene_.name;
  for (const auto& q : particles) {
    r.id.push_back(q.id);
    r.radius.push_back(q.radius);
    r.position.insert(r.position.end(), {q.x, q.y, q.z});
    r.velocity.insert(r.velocity.end(), {q.vx, q.vy, q.vz});
    r.angular_velocity.insert(r.angular_velocity.end(), {q.wx, q.wy, q.wz});
    if (pendular()) r.film_volume.push_back(q.film);
    r.glued_wall.push_back(state_.glued_wall(q.id));
  }
  for (const auto& q : bridges) {
    r.bridge_ids.insert(r.bridge_ids.end(), {q.lo, q.hi});
    r.bridge_volume.push_back(q.volume);
    r.bridge_pressure.push_back(q.pressure);
    r.bridge_force.push_back(q.force);
  }
  for (const auto& q : contacts) {
    r.contact_ids.insert(r.contact_ids.end(), {q.lo, q.hi});
    r.contact_impulse.insert(r.contact_impulse.end(), {q.rx, q.ry, q.rz});
  }
  for (const auto& q : wall_contacts) {
    r.wall_contact_particle.push_back(q.particle);
    r.wall_contact_wall.push_back(q.wall);
    r.wall_contact_impulse.insert(r.wall_contact_impulse.end(), {q.rx, q.ry, q.rz});
  }
  if (pressure_model()) {
    r.has_pores = true;
    if (rank_ == 0) fill_pore_record(r);
  }
  if (rank_ == 0) {  // the walls and the partition are the same on every rank; rank 0 writes them
    // At a failure: the partition the failed step started with (its neighbour search may have
    // chosen a new one, which takes effect only at the next step's migration).
    if (at_failure && ranks_ > 1) r.bin_owner = step_start_owners_;
    else r.bin_owner.assign(ctx_->decomposition.owners().begin(), ctx_->decomposition.owners().end());
    for (const Wall& wall : state_.walls) {
      r.wall_name.push_back(wall.name);
      for (int a = 0; a < 3; ++a) {
        r.wall_position.push_back(wall.point[a]);
        r.wall_velocity.push_back(wall.velocity[a]);
        r.wall_force.push_back(wall.force[a]);
      }
    }
  }
  return r;
}

void Simulation::write_checkpoint(bool at_failure) {
  // Moving grains: the network is rebuilt at the positions written, so that a restart, which
  // triangulates those positions, continues on the same network.
  if (pore_coupling_ && !at_failure) pore_coupling_->rebuild_now(*imbibition_, state_.particles, ctx_->comm);
  io::write_state_file(numbered(options_.output_dir, "checkpoint", state_.step), record(at_failure), comm_, true);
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
  if (rank_ == 0) io::write_xdmf_series((fs::path(options_.output_dir) / "snapshots.xdmf").string(), snapshots_);
  if (pressure_model()) {
    pore_snapshots_.erase(std::remove_if(pore_snapshots_.begin(), pore_snapshots_.end(),
                                         [&](const io::PoreXdmfEntry& e) { return e.h5_file == file; }),
                          pore_snapshots_.end());
    pore_snapshots_.push_back({file, state_.time(), imbibition_->network().vertices(), imbibition_->network().cells()});
    if (rank_ == 0)
      io::write_pores_xdmf_series((fs::path(options_.output_dir) / "pores.xdmf").string(), pore_snapshots_);
  }
}

void Simulation::fill_pore_record(io::StateRecord& r) const {
  const pores::PoreNetwork& net = imbibition_->network();
  const std::size_t nv = net.vertices(), nc = net.cells(), nf = net.faces();
  r.pore_vertex_position.resize(3 * nv);
  for (std::size_t v = 0; v < nv; ++v)
    r.pore_vertex_position[3 * v] = net.vx[v], r.pore_vertex_position[3 * v + 1] = net.vy[v],
    r.pore_vertex_position[3 * v + 2] = net.vz[v];
  r.pore_vertex_grain.resize(nv);
  for (std::size_t v = 0; v < nv; ++v) r.pore_vertex_grain[v] = pore_slot_id_[net.vertex_grain[v]];
  r.pore_cell_vertex.resize(4 * nc);
  r.pore_cell_centre.resize(3 * nc);
  r.pore_cell_state.resize(nc);
  r.pore_cell_saturation.resize(nc);
  const auto& st = imbibition_->state();
  const auto& content = imbibition_->content();
  for (std::size_t c = 0; c < nc; ++c) {
    for (int k = 0; k < 4; ++k) r.pore_cell_vertex[4 * c + k] = net.cell_vertex[c][k];
    r.pore_cell_centre[3 * c] = net.cx[c], r.pore_cell_centre[3 * c + 1] = net.cy[c], r.pore_cell_centre[3 * c + 2] = net.cz[c];
    r.pore_cell_state[c] = std::uint32_t(st[c]);
    r.pore_cell_saturation[c] = st[c] == pores::PoreState::Reservoir ? 1.0 : content[c] / net.pore_volume[c];
  }
  r.pore_cell_volume = net.pore_volume;
  r.pore_cell_content = content;
  r.pore_cell_pressure = imbibition_->pressure();
  r.pore_face_cells.resize(2 * nf);
  for (std::size_t f = 0; f < nf; ++f)
    r.pore_face_cells[2 * f] = std::int32_t(net.face_cell[f][0]), r.pore_face_cells[2 * f + 1] = std::int32_t(net.face_cell[f][1]);
  r.pore_face_area = net.free_area;
  r.pore_face_r_eff = net.r_eff;
  r.pore_face_conductance = imbibition_->conductance();
  r.pore_face_meniscus_radius = imbibition_->meniscus_radius();
  r.pore_reservoir_inflow = {imbibition_->reservoir_inflow()};
}

void Simulation::write_profile() const {
  const parallel::Communicator& comm = ctx_->comm;
  const std::uint64_t updates = comm.sum(state_.contact_updates);
  const std::uint64_t bytes = comm.sum(ctx_->ghosts.bytes_sent());
  const std::uint64_t messages = comm.sum(ctx_->ghosts.messages_sent());
  const std::uint64_t migrated = comm.sum(ctx_->ghosts.migrated());
  if (rank_ != 0) return;
  io::write_profile_json((fs::path(options_.output_dir) / "profile.json").string(), ranks_,
                         state_.step - first_step_, updates, pipeline_.timings(),
                         {{"bytes_sent", bytes}, {"messages_sent", messages}, {"migrated", migrated},
                          {"partitions", ctx_->decomposition.partitions()}});
}

void Simulation::progress_line(const std::vector<double>& row, double wall_seconds) const {
  if (!options_.progress || rank_ != 0) return;
  const double done = double(state_.step) / double(scene_.steps);
  const double per_step = wall_seconds / double(std::max<std::uint64_t>(1, state_.step - first_step_));
  std::printf("step %" PRIu64 "/%" PRIu64 " (%5.1f%%) t=%.6g iterations=%" PRIu64
              " residual=%.2e contacts=%.0f ETA %.0f s\n",
              state_.step, scene_.steps, 100 * done, state_.time(), state_.last_solve.iterations,
              state_.last_solve.residual, row[5] + row[6], per_step * double(scene_.steps - state_.step));
  std::fflush(stdout);
}

int Simulation::run() {
  started_ = std::chrono::steady_clock::now();
  const parallel::Communicator& comm = ctx_->comm;
  const std::string& dir = options_.output_dir;
  const std::string series_path = (fs::path(dir) / "series.csv").string();
  // Rank 0 writes the text files; what it finds wrong is an error on every rank.
  std::unique_ptr<io::SeriesWriter> series;
  const bool continue_series = comm.any(rank_ == 0 && !options_.restart.empty() && fs::exists(series_path));
  std::string problem;
  if (rank_ == 0) {
    try {
      if (continue_series) {
        // Rows past the restart step are dropped; a wrong header is bad input.
        series = std::make_unique<io::SeriesWriter>(series_path, series_columns(),
                                                    io::SeriesWriter::RestartFrom{state_.step});
      } else {
        fs::create_directories(dir);
        series = std::make_unique<io::SeriesWriter>(series_path, series_columns());
      }
    } catch (const InputError& e) {
      problem = e.what();
    }
  }
  if (comm.any(!problem.empty())) throw InputError(problem.empty() ? "see rank 0" : problem);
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
      if (pressure_model()) pore_snapshots_.push_back({name, r.time, r.pore_vertex_grain.size(), r.pore_cell_state.size()});
    }
  }
  const std::vector<double> first_row = series_row(0.0);
  if (rank_ == 0) {
    if (!continue_series) series->append(first_row);
    const std::string path = (fs::path(dir) / "scene.resolved.yaml").string();
    {
      std::ofstream out(path + ".tmp");
      out << scene::emit_resolved(scene_);
    }
    fs::rename(path + ".tmp", path);
  }
  // A signal that came during set-up (handlers are installed by main before it) stops the
  // run at its first step boundary.
  install_stop_signal_handlers();
  auto seconds = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count(); };
  const auto& out = scene_.output;
  while (state_.step < scene_.steps) {
    if (comm.any(g_stop_signal != 0)) {
      write_checkpoint(false);
      write_profile();
      if (rank_ == 0)
        std::fprintf(stderr, "wetcd: stopped by a signal at step %" PRIu64 "; checkpoint written\n", state_.step);
      return kStoppedBySignal;
    }
    try {
      step();
    } catch (const RuntimeFailure& e) {
      state_ = step_start_state_;  // the last good step, which a restart repeats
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
      const std::vector<double> row = series_row(t);
      if (rank_ == 0) series->append(row);
      progress_line(row, t);
    }
    if ((out.snapshot_every && s % out.snapshot_every == 0) || last) write_snapshot();
    if ((out.checkpoint_every && s % out.checkpoint_every == 0) || last) write_checkpoint(false);
  }
  write_profile();
  return kDone;
}

}  // namespace wetcd
