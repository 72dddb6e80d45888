#include "wetcd/liquid/pressure/pressure_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "wetcd/core/errors.hpp"
#include "wetcd/pores/network_record.hpp"

namespace wetcd {

std::unique_ptr<LiquidModel> make_pressure_model(const LiquidModelSetUp& setup) {
  return std::make_unique<PressureModel>(setup);
}

PressureModel::PressureModel(const LiquidModelSetUp& setup)
    : scene_(setup.scene), comm_(setup.comm), restart_file_(setup.restart_file) {}

void PressureModel::start(SimulationState& s) { build(s); }

void PressureModel::build(SimulationState& state) {
  // Every rank holds the whole packing here (before distribute()): the network is built from it,
  // the same on every rank. Its vertices refer to grain slots, the grains in ascending id order
  // (so that a restart, which reads the grains in another order, builds the same network).
  const std::string& f = scene_.file;
  if (state.domain.periodic[2])
    throw InputError(f + ": key 'domain.periodic': liquid.model: pressure needs z non-periodic (the reservoir "
                         "is connected on a z side)");
  const scene::LiquidSpec& L = scene_.liquid;
  for (int a = 0; a < 2; ++a)
    if (L.liquid_density > 0 && state.domain.periodic[a] && std::abs(scene_.gravity[a]) > 0)
      throw InputError(f + ": key 'gravity': with liquid.density > 0 gravity must be perpendicular to the periodic "
                           "axes (the hydrostatic pressure would not be periodic)");
  const Particles& p = state.particles;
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
  pore_input_.domain = state.domain;
  std::array<bool, 3> wall_axis{false, false, false};
  for (const Wall& w : state.walls) {
    int axes = 0;
    for (int a = 0; a < 3; ++a) axes += std::abs(w.normal[a]) > 1e-12;
    if (axes != 1 || w.r_min > 0 || w.r_max < INFINITY)  // (a cylinder has no normal)
      throw InputError(f + ": key 'walls': liquid.model: pressure needs whole plane walls normal to x, y or z (wall '" +
                       w.name + "')");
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
  par.substep_fill = L.substep_fill;
  imbibition_ = std::make_shared<pores::PressureImbibition>(std::move(net), par, comm_);
  if (!scene_.fixed) {
    pore_coupling_ = std::make_shared<PoreGrainCoupling>(std::move(slot_id));
    pore_coupling_->followed = slot_x;
    pore_coupling_->domain = state.domain;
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

pores::PoreNetwork PressureModel::triangulate_grains(std::span<const Vec3> x) {
  pore_slot_x_.resize(x.size()), pore_slot_y_.resize(x.size()), pore_slot_z_.resize(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) pore_slot_x_[k] = x[k].x, pore_slot_y_[k] = x[k].y, pore_slot_z_[k] = x[k].z;
  pore_input_.x = pore_slot_x_, pore_input_.y = pore_slot_y_, pore_input_.z = pore_slot_z_;
  pore_input_.radius = pore_slot_radius_;
  return pores::build_pore_network(pore_input_, comm_);  // each rank triangulates its slab (docs/PORES.md)
}

void PressureModel::restore(SimulationState& sim, const io::StateRecord& r) {
  build(sim);
  const std::string& f = restart_file_;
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
    imbibition_->carry_liquid(old, st, content, pressure, sim.domain);
    if (comm_.rank() == 0)
      std::fprintf(stderr, "wetcd: %s: the checkpoint's pore network differs from the grains' (written at a failure "
                   "or a signal): its liquid is carried onto the new network\n", f.c_str());
  }
}

void PressureModel::fill_pore_record(io::StateRecord& r) const {
  const pores::PoreNetwork& net = imbibition_->network();
  pores::record_network_geometry(net, pore_slot_id_, r);
  const std::size_t nc = net.cells();
  r.pore_cell_state.resize(nc);
  r.pore_cell_saturation.resize(nc);
  const auto& st = imbibition_->state();
  const auto& content = imbibition_->content();
  for (std::size_t c = 0; c < nc; ++c) {
    r.pore_cell_state[c] = std::uint32_t(st[c]);
    r.pore_cell_saturation[c] = st[c] == pores::PoreState::Reservoir ? 1.0 : content[c] / net.pore_volume[c];
  }
  r.pore_cell_content = content;
  r.pore_cell_pressure = imbibition_->pressure();
  r.pore_face_conductance = imbibition_->conductance();
  r.pore_face_meniscus_radius = imbibition_->meniscus_radius();
  r.pore_reservoir_inflow = {imbibition_->reservoir_inflow()};
}

void PressureModel::add_stages(Pipeline& pipeline, SimulationState&, std::shared_ptr<parallel::Context> ctx) {
  if (pore_coupling_) {
    imbibition_->grain_forces(pore_coupling_->force);  // for the first step
    pipeline.insert_after("predict", std::make_unique<PoreLiquidForces>(pore_coupling_));
  }
  pipeline.add(std::make_unique<PoreLiquidUpdate>(imbibition_, pore_coupling_, ctx->comm));
}

std::vector<std::string> PressureModel::series_columns() const {
  return {"liquid_volume", "reservoir_inflow", "saturated_pores", "front_height",     "pressure_iterations",
          "pores_filled",  "pores_drained",    "liquid_substeps", "network_rebuilds", "liquid_force"};
}

void PressureModel::append_series(const SimulationState&, const parallel::Communicator&, std::vector<double>& v) {
  // The network and its liquid are replicated: every rank has the same values.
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

void PressureModel::before_checkpoint(SimulationState& s, const parallel::Communicator& comm, bool at_failure) {
  // Moving grains: the network is rebuilt at the positions written, so that a restart, which
  // triangulates those positions, continues on the same network.
  if (pore_coupling_ && !at_failure) pore_coupling_->rebuild_now(*imbibition_, s.particles, comm);
}

void PressureModel::record(const SimulationState&, const FileRows& rows, std::span<const parallel::ParticleRecord>,
                           io::StateRecord& r) const {
  r.has_pores = true;
  if (rows.comm.rank() == 0) fill_pore_record(r);
}

void PressureModel::snapshot_written(const std::string& file, double time) {
  pore_snapshots_.erase(std::remove_if(pore_snapshots_.begin(), pore_snapshots_.end(),
                                       [&](const io::PoreXdmfEntry& e) { return e.h5_file == file; }),
                        pore_snapshots_.end());
  pore_snapshots_.push_back({file, time, imbibition_->network().vertices(), imbibition_->network().cells()});
}

void PressureModel::snapshot_found(const std::string& file, double time, const io::StateRecord& r) {
  pore_snapshots_.push_back({file, time, r.pore_vertex_grain.size(), r.pore_cell_state.size()});
}

void PressureModel::write_snapshot_index(const std::string& dir) const {
  io::write_pores_xdmf_series((std::filesystem::path(dir) / "pores.xdmf").string(), pore_snapshots_);
}

}  // namespace wetcd
