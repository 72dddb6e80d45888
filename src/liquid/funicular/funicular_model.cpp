#include "wetcd/liquid/funicular/funicular_model.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>

#include "wetcd/app/non_finite_guard.hpp"
#include "wetcd/core/errors.hpp"
#include "wetcd/liquid/pendular/pendular_kernels.hpp"
#include "wetcd/pores/network_record.hpp"
#include "wetcd/pores/triangulation.hpp"

namespace wetcd {

namespace {

// One step of the funicular liquid, in three stages so that profile.json shows where the time
// goes: the source's increment and the criteria to convergence (funicular_source), the film flux
// over the step (funicular_film), the criteria again (funicular_relax). The first keeps a copy of
// the liquid of the step's start, which any of them puts back on a runtime failure, so that the
// checkpoint written then is consistent.
struct FunicularStepShared {
  std::shared_ptr<funicular::FunicularLiquid> liquid;
  scene::LiquidSpec spec;
  double void_volume = 0;
  std::optional<funicular::FunicularLiquid> start;
  std::shared_ptr<FunicularMotion> motion;  // moving grains only
  std::optional<parallel::Communicator> comm;
};

class FunicularStage : public Stage {
 public:
  // With moving grains the step begins with the network following the grains (funicular_motion)
  // and ends with the liquid's forces for the next step.
  enum class Part { Motion, Source, Film, Relax };
  FunicularStage(std::shared_ptr<FunicularStepShared> shared, Part part) : shared_(std::move(shared)), part_(part) {}
  std::string name() const override {
    switch (part_) {
      case Part::Motion: return "funicular_motion";
      case Part::Source: return "funicular_source";
      case Part::Film: return "funicular_film";
      default: return "funicular_relax";
    }
  }
  void run(SimulationState& s) override {
    FunicularStepShared& sh = *shared_;
    funicular::FunicularLiquid& L = *sh.liquid;
    if (part_ == (sh.motion ? Part::Motion : Part::Source)) sh.start.emplace(L);
    try {
      if (part_ == Part::Motion) {
        sh.motion->follow(L, s.particles, s.walls, *sh.comm, false);
        sh.motion->form_bridges(L, s, *sh.comm, sh.spec);
      } else if (part_ == Part::Source) {
        using Source = scene::LiquidSpec::Source;
        if (sh.spec.source != Source::None) {
          double dv = sh.spec.source_rate * s.dt;
          if (sh.spec.source_until) {  // stops once the content reaches the target (from either side)
            const double rest = sh.spec.source_until_content * (sh.motion ? sh.motion->void_volume : sh.void_volume) -
                                L.liquid_volume();
            dv = sh.spec.source_rate > 0 ? std::clamp(dv, 0.0, std::max(rest, 0.0)) : std::clamp(dv, std::min(rest, 0.0), 0.0);
          }
          if (dv != 0) {
            if (sh.spec.source == Source::Condensation) L.condense(dv);
            else L.inject(dv, sh.spec.source_point);
          }
        }
        L.relax();
      } else if (part_ == Part::Film) {
        L.film_flux(s.dt);
      } else {
        L.relax();
        if (!std::isfinite(L.liquid_volume())) throw RuntimeFailure("non-finite liquid volume in the funicular model");
        if (const std::string bad = L.negative_liquid(); !bad.empty()) throw RuntimeFailure("funicular model: " + bad);
        if (sh.motion) {
          sh.motion->settle(L);
          const std::size_t k = first_non_finite(sh.motion->force);
          if (k < sh.motion->force.size())
            throw RuntimeFailure("non-finite liquid force on grain " + std::to_string(sh.motion->positions.ids()[k / 3]));
        }
        sh.start.reset();
      }
    } catch (const RuntimeFailure&) {
      if (sh.start) L = *sh.start;
      sh.start.reset();
      throw;
    }
  }

 private:
  std::shared_ptr<FunicularStepShared> shared_;
  Part part_;
};

}  // namespace

double sample_void_volume(std::span<const Vec3> x, std::span<const double> radius, const Domain& domain,
                          const std::vector<Wall>& walls) {
  double solid = 0;
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (std::size_t k = 0; k < x.size(); ++k) {
    solid += 4.0 / 3.0 * std::numbers::pi * std::pow(radius[k], 3);
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], x[k][a] - radius[k]), hi[a] = std::max(hi[a], x[k][a] + radius[k]);
  }
  // Between two walls of an axis the sample reaches from one to the other.
  double lower[3] = {NAN, NAN, NAN}, upper[3] = {NAN, NAN, NAN};
  for (const Wall& w : walls)
    for (int a = 0; a < 3; ++a)
      if (w.normal[a] != 0) (w.normal[a] > 0 ? lower : upper)[a] = w.point[a];
  double region = 1;
  for (int a = 0; a < 3; ++a)
    region *= domain.periodic[a] ? domain.length(a)
              : std::isfinite(lower[a]) && std::isfinite(upper[a]) ? upper[a] - lower[a]
                                                                    : hi[a] - lo[a];
  return region - solid;
}

void FunicularMotion::wall_planes(const std::vector<Wall>& walls, std::vector<pores::WallPlane>& out) {
  out.clear();
  for (const Wall& w : walls) out.push_back({w.point, w.normal});
}

void FunicularMotion::follow(funicular::FunicularLiquid& liquid, const Particles& p, const std::vector<Wall>& walls,
                             const parallel::Communicator& comm, bool rebuild) {
  positions.gather(p, comm);
  const std::span<const Vec3> x = positions.positions();
  void_volume = sample_void_volume(x, radius, domain, walls);
  // A wall that moved takes its feet along (the plane coordinate of each wall side).
  wall_planes(walls, planes);
  std::array<std::array<double, 2>, 3> wall_at{};
  for (const pores::WallPlane& w : planes)
    for (int a = 0; a < 3; ++a)
      if (w.normal[a] != 0) wall_at[a][w.normal[a] > 0 ? 0 : 1] = w.point[a];
  if (!rebuild) {
    displacements(domain);
    if (liquid.move_grains(x, displacement, domain, wall_axis, wall_at, delaunay_tolerance).holds()) return;
  }
  liquid.adopt_network(triangulate(x, planes), x, domain);
}

std::uint64_t FunicularMotion::form_bridges(funicular::FunicularLiquid& liquid, const SimulationState& s,
                                            const parallel::Communicator& comm, const scene::LiquidSpec& spec) {
  const Particles& p = s.particles;
  const ContactSet& c = s.contacts;
  const std::vector<double>& film = liquid.film();
  touching.clear();
  for (std::size_t k = 0; k < c.size(); ++k) {
    const std::int64_t a = positions.slot(p.id[c.i[k]]), b = positions.slot(p.id[c.j[k]]);
    if (a < 0 || b < 0 || a == b) continue;
    const std::uint32_t lo = std::uint32_t(std::min(a, b)), hi = std::uint32_t(std::max(a, b));
    if (liquid.bridged(lo, hi) || !(film[lo] + film[hi] > 0)) continue;  // (most contacts)
    if (pendular::contact_forms_bridge(s, domain, k)) touching.push_back(std::uint64_t(lo) << 32 | hi);
  }
  // Most steps no rank has a candidate: one small reduction, no gather and no allocation.
  if (!comm.any(!touching.empty())) return 0;
  // A contact between grains of two ranks may be held by both.
  std::vector<std::uint64_t> all = comm.all_gather_records(touching);
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  touching_pairs.clear();
  for (std::uint64_t key : all) touching_pairs.push_back({std::uint32_t(key >> 32), std::uint32_t(key & 0xffffffffu)});
  return liquid.form_bridges(touching_pairs, positions.positions(), domain, spec.formation_fraction,
                             spec.min_bridge_volume);
}

void FunicularMotion::settle(const funicular::FunicularLiquid& liquid) {
  const std::span<const Vec3> x = positions.positions();
  followed.assign(x.begin(), x.end());
  imbalance = liquid.grain_forces(followed, domain, force);
}

std::unique_ptr<LiquidModel> make_funicular_model(const LiquidModelSetUp& setup) {
  return std::make_unique<FunicularModel>(setup);
}

FunicularModel::FunicularModel(const LiquidModelSetUp& setup)
    : scene_(setup.scene), comm_(setup.comm), restart_file_(setup.restart_file) {
  const scene::LiquidSpec& L = scene_.liquid;
  const std::string& f = scene_.file;
  std::shared_ptr<const liquid::BridgeTable> table;
  try {
    table = std::make_shared<const liquid::BridgeTable>(liquid::BridgeTable::read(L.bridge_table));
  } catch (const InputError& e) {
    throw InputError(f + ": key 'liquid.bridge_table': " + e.what());
  }
  const auto& th = table->axes().theta;
  if (L.contact_angle < th.front() || L.contact_angle > th.back() + 1e-12)
    throw InputError(f + ": key 'liquid.contact_angle': the bridge table " + L.bridge_table + " covers " +
                     std::to_string(th.front() * 180 / std::numbers::pi) + " to " +
                     std::to_string(th.back() * 180 / std::numbers::pi) + " degrees");
  if (L.max_bridge_volume > table->axes().volume.back())
    throw InputError(f + ": key 'liquid.max_bridge_volume': the bridge table " + L.bridge_table +
                     " ends at V/R^3 = " + std::to_string(table->axes().volume.back()));
  for (const scene::WallSpec& w : scene_.walls) {
    int axes = 0;
    for (int a = 0; a < 3; ++a) axes += std::abs(w.normal[a]) > 1e-12;
    if (axes != 1 || w.has_r_min || w.has_r_max)  // (a cylinder has no normal)
      throw InputError(f + ": key 'walls': liquid.model: funicular needs whole plane walls normal to x, y or z (wall '" +
                       w.name + "')");
  }
  law_ = std::make_shared<const liquid::BridgeLaw>(L, table);
}

void FunicularModel::build(const SimulationState& state) {
  // Every rank holds the whole packing here (before distribute()): the network is built from it,
  // the same on every rank, its vertices on grain slots in ascending id order.
  const std::string& f = scene_.file;
  const Particles& p = state.particles;
  std::vector<std::uint32_t> order(p.size());
  for (std::uint32_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return p.id[a] < p.id[b]; });
  slot_id_.resize(p.size());
  std::vector<double> x(p.size()), y(p.size()), z(p.size()), radius(p.size());
  double rmax = 0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::uint32_t q = order[k];
    slot_id_[k] = p.id[q];
    x[k] = p.x[q], y[k] = p.y[q], z[k] = p.z[q], radius[k] = p.radius[q];
    rmax = std::max(rmax, radius[k]);
  }
  // A periodic box must hold a pore cell and its bridges without meeting their own images.
  for (int a = 0; a < 3; ++a)
    if (state.domain.periodic[a] && state.domain.length(a) < 6 * rmax + 2 * scene_.liquid.bridge_gap)
      throw InputError(f + ": key 'domain.periodic': liquid.model: funicular needs each periodic length to be at least "
                           "6 largest radii plus twice liquid.bridge_gap (the reach of a pore cell and its bridges)");
  slot_radius_ = radius;
  tri_input_ = pores::TriangulationInput{};
  tri_input_.domain = state.domain;
  tri_input_.image_shell = 8 * rmax;
  std::vector<Vec3> slot_position(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) slot_position[k] = {x[k], y[k], z[k]};
  void_volume_ = sample_void_volume(slot_position, radius, state.domain, state.walls);
  std::vector<pores::WallPlane> planes;
  FunicularMotion::wall_planes(state.walls, planes);
  std::array<bool, 3> wall_axis{false, false, false};
  for (const Wall& w : state.walls)
    for (int a = 0; a < 3; ++a) wall_axis[a] = wall_axis[a] || std::abs(w.normal[a]) > 1e-12;
  pores::PoreNetwork net;
  try {
    net = triangulate(slot_position, planes);
  } catch (const InputError& e) {
    throw InputError(f + ": key 'particles': pore network: " + e.what());
  }
  if (!scene_.fixed) {
    motion_ = std::make_shared<FunicularMotion>(slot_id_);
    motion_->followed = slot_position;
    motion_->domain = state.domain;
    motion_->delaunay_tolerance = scene_.liquid.delaunay_tolerance;
    motion_->wall_axis = wall_axis;
    motion_->radius = radius;
    motion_->void_volume = void_volume_;
    motion_->planes = planes;
    motion_->triangulate = [this](std::span<const Vec3> xs, const std::vector<pores::WallPlane>& walls) {
      try {
        return triangulate(xs, walls);
      } catch (const InputError& e) {  // the grains moved into a state the network refuses
        throw RuntimeFailure(std::string("pore network rebuild: ") + e.what());
      }
    };
  }
  funicular::Parameters par;
  const scene::LiquidSpec& L = scene_.liquid;
  par.surface_tension = L.surface_tension;
  par.contact_angle = L.contact_angle;
  par.epsilon = L.epsilon;
  par.drainage_lambda = L.drainage_lambda;
  par.film_conductance = L.film_conductance;
  par.max_events = L.max_criteria_events;
  liquid_ = std::make_shared<funicular::FunicularLiquid>(std::move(net), radius, law_, par);
  liquid_->set_moving(!scene_.fixed);
}

pores::PoreNetwork FunicularModel::triangulate(std::span<const Vec3> xs, const std::vector<pores::WallPlane>& walls) {
  tri_input_.walls = walls;
  slot_x_.resize(xs.size()), slot_y_.resize(xs.size()), slot_z_.resize(xs.size());
  for (std::size_t k = 0; k < xs.size(); ++k) slot_x_[k] = xs[k].x, slot_y_[k] = xs[k].y, slot_z_[k] = xs[k].z;
  tri_input_.x = slot_x_, tri_input_.y = slot_y_, tri_input_.z = slot_z_;
  tri_input_.radius = slot_radius_;
  return pores::build_pore_network(tri_input_, comm_);
}

void FunicularModel::start(SimulationState& s) {
  build(s);
  // Initial bridges: liquid.content into the films, then into bridges where grains are closer
  // than liquid.bridge_gap (at least the contact search margin), as in the pendular model.
  double rmin = std::numeric_limits<double>::infinity();
  for (double r : s.particles.radius) rmin = std::min(rmin, r);
  const std::vector<char> dry(s.particles.size(), 0);
  const double touch = std::max(scene_.search_margin * rmin, scene_.liquid.bridge_gap);
  std::vector<parallel::BridgeRecord> initial =
      initial_liquid(s.particles, s.domain, {}, scene_.liquid, *law_, touch, scene_.file, dry);  // dry walls
  std::sort(initial.begin(), initial.end(), [](const auto& a, const auto& b) { return a.lo != b.lo ? a.lo < b.lo : a.hi < b.hi; });
  const Particles& p = s.particles;
  auto slot = [&](std::uint64_t id) { return std::uint32_t(std::lower_bound(slot_id_.begin(), slot_id_.end(), id) - slot_id_.begin()); };
  auto index = [&](std::uint64_t id) { return std::uint32_t(std::lower_bound(p.id.begin(), p.id.end(), id) - p.id.begin()); };
  for (const auto& b : initial) {
    const std::uint32_t i = index(b.lo), j = index(b.hi);
    double n[3];
    const double gap = pair_gap(s.domain, p, i, j, n);
    liquid_->add_bridge({slot(b.lo), slot(b.hi), gap, liquid::pair_radius(p.radius[i], p.radius[j])}, b.volume);
  }
  std::vector<double> film(slot_id_.size(), 0.0);
  for (std::size_t k = 0; k < p.size(); ++k) film[slot(p.id[k])] = p.film[k];
  liquid_->set_film(std::move(film));
  std::fill(s.particles.film.begin(), s.particles.film.end(), 0.0);  // the films live in the model
  try {
    liquid_->relax();
  } catch (const InputError& e) {
    throw InputError(scene_.file + ": key 'liquid.content': " + e.what());
  }
}

void FunicularModel::restore(SimulationState& s, const io::StateRecord& r) {
  build(s);
  const std::string& f = restart_file_;
  if (!r.has_clusters) throw InputError(f + ": checkpoint without liquid clusters (/clusters)");
  if (r.film_volume.size() != r.id.size()) throw InputError(f + ": checkpoint without /particles/film_volume");
  const std::size_t nb = r.bridge_volume.size();
  if (r.bridge_alive.size() != nb || r.bridge_cluster.size() != nb)
    throw InputError(f + ": /bridges/alive and /bridges/cluster must hold a row per bridge");
  const Particles& p = s.particles;
  auto slot = [&](std::uint64_t id) -> std::uint32_t {
    const auto it = std::lower_bound(slot_id_.begin(), slot_id_.end(), id);
    if (it == slot_id_.end() || *it != id)
      throw InputError(f + ": a bridge names particle id " + std::to_string(id) + ", which the checkpoint lacks");
    return std::uint32_t(it - slot_id_.begin());
  };
  auto index = [&](std::uint64_t id) { return std::uint32_t(std::lower_bound(p.id.begin(), p.id.end(), id) - p.id.begin()); };
  std::vector<double> volume(nb);
  std::vector<std::uint8_t> alive(nb);
  for (std::size_t k = 0; k < nb; ++k) {
    const std::uint64_t lo = r.bridge_ids[2 * k], hi = r.bridge_ids[2 * k + 1];
    if (!(lo < hi)) throw InputError(f + ": bridge " + std::to_string(k) + " is not ordered by ids");
    const std::uint32_t i = index(lo), j = index(hi);
    double n[3];
    const double gap = pair_gap(s.domain, p, i, j, n);
    liquid_->add_bridge({slot(lo), slot(hi), gap, liquid::pair_radius(p.radius[i], p.radius[j])}, 1.0);
    volume[k] = r.bridge_volume[k];
    alive[k] = r.bridge_alive[k] != 0;
  }
  std::vector<double> film(slot_id_.size(), 0.0);
  for (std::size_t k = 0; k < r.id.size(); ++k) film[slot(r.id[k])] = r.film_volume[k];
  liquid_->set_film(std::move(film));
  std::fill(s.particles.film.begin(), s.particles.film.end(), 0.0);
  liquid_->restore(volume, alive, r.cluster_of_face, r.cluster_of_cell, r.cluster_cell_gas, r.cluster_volume,
                   r.cluster_radius, r.cluster_source_volume.empty() ? 0.0 : r.cluster_source_volume[0], f);
}

void FunicularModel::add_stages(Pipeline& pipeline, SimulationState&, std::shared_ptr<parallel::Context>) {
  auto shared = std::make_shared<FunicularStepShared>();
  shared->liquid = liquid_, shared->spec = scene_.liquid, shared->void_volume = void_volume_;
  shared->motion = motion_, shared->comm = comm_;
  if (motion_) {
    motion_->imbalance = liquid_->grain_forces(motion_->followed, motion_->domain, motion_->force);  // for the first step
    pipeline.insert_after("predict", std::make_unique<PoreLiquidForces>(motion_));
    pipeline.add(std::make_unique<FunicularStage>(shared, FunicularStage::Part::Motion));
  }
  pipeline.add(std::make_unique<FunicularStage>(shared, FunicularStage::Part::Source));
  pipeline.add(std::make_unique<FunicularStage>(shared, FunicularStage::Part::Film));
  pipeline.add(std::make_unique<FunicularStage>(shared, FunicularStage::Part::Relax));
}

std::vector<std::string> FunicularModel::series_columns() const {
  std::vector<std::string> c = {"liquid_volume", "source_volume", "liquid_content", "film_volume", "clusters",
                                "largest_cluster_volume",
                                "largest_body_pressure", "filled_pores", "menisci", "wet_throats", "trapped_gas_volume"};
  for (int m = 0; m < funicular::kMorphologies; ++m)
    c.push_back(std::string("n_") + funicular::morphology_name(funicular::Morphology(m)));
  for (int m = 0; m < funicular::kMorphologies; ++m)
    c.push_back(std::string("v_") + funicular::morphology_name(funicular::Morphology(m)));
  c.push_back("pressure_source_body");
  for (int k = 0; k < funicular::kCriteria; ++k) c.push_back(std::string("fired_") + funicular::criterion_name(k));
  c.push_back("criteria_deferred");
  c.push_back("film_limited");
  c.push_back("clusters_dissolved");
  c.push_back("bridges_formed");
  c.push_back("network_rebuilds");
  c.push_back("rebuild_liquid_change");
  c.push_back("liquid_force");
  c.push_back("liquid_force_imbalance");
  return c;
}

void FunicularModel::append_series(const SimulationState&, const parallel::Communicator&, std::vector<double>& v) {
  // The liquid is replicated: every rank has the same values.
  const funicular::FunicularLiquid& L = *liquid_;
  const double total = L.liquid_volume();
  v.push_back(total);
  v.push_back(L.report().source_volume);
  const double void_volume = motion_ ? motion_->void_volume : void_volume_;
  v.push_back(void_volume > 0 ? total / void_volume : 0.0);
  v.push_back(L.film_volume());
  const std::vector<funicular::ClusterSummary> cl = L.clusters();
  double largest = 0, gas = 0, largest_body = 0, largest_pressure = std::numeric_limits<double>::quiet_NaN();
  std::size_t pores = 0, throats = 0;
  double n[funicular::kMorphologies] = {}, vol[funicular::kMorphologies] = {};
  for (const auto& c : cl) {
    if (c.volume > largest_body) largest_body = c.volume, largest_pressure = c.pressure;
    largest = std::max(largest, c.volume);
    gas += c.trapped_gas;
    pores += c.pores, throats += c.throats;
    n[int(c.morphology)] += 1, vol[int(c.morphology)] += c.volume;
  }
  const std::vector<std::int32_t> owner = L.bridge_cluster();
  const std::vector<double> bridge_pressure = L.bridge_pressure();
  for (std::size_t b = 0; b < owner.size(); ++b)
    if (L.bridge_alive()[b] && owner[b] < 0) {
      n[0] += 1, vol[0] += L.bridge_volume()[b];
      if (L.bridge_volume()[b] > largest_body) largest_body = L.bridge_volume()[b], largest_pressure = bridge_pressure[b];
    }
  v.push_back(double(cl.size()));
  v.push_back(largest);
  v.push_back(largest_pressure);
  v.push_back(double(pores));
  v.push_back(double(L.menisci()));
  v.push_back(double(throats));
  v.push_back(gas);
  for (double x : n) v.push_back(x);
  for (double x : vol) v.push_back(x);
  v.push_back(scene_.liquid.source == scene::LiquidSpec::Source::Injection ? L.pressure_at(scene_.liquid.source_point)
                                                                           : std::numeric_limits<double>::quiet_NaN());
  const funicular::Report& rep = L.report();
  for (int k = 0; k < funicular::kCriteria; ++k) v.push_back(double(rep.fired[k] - reported_.fired[k]));
  v.push_back(double(rep.deferred - reported_.deferred));
  v.push_back(double(rep.film_limited - reported_.film_limited));
  v.push_back(double(rep.dissolved - reported_.dissolved));
  v.push_back(double(rep.formed - reported_.formed));
  v.push_back(double(rep.rebuilds - reported_.rebuilds));
  v.push_back(rep.rebuild_change - reported_.rebuild_change);
  double force = 0;  // sum of the magnitudes on the grains (moving grains; 0 when fixed)
  if (motion_) {
    const std::vector<double>& F = motion_->force;
    for (std::size_t k = 0; k + 2 < F.size(); k += 3) force += std::sqrt(F[k] * F[k] + F[k + 1] * F[k + 1] + F[k + 2] * F[k + 2]);
  }
  v.push_back(force);
  v.push_back(motion_ ? motion_->imbalance : 0.0);
  reported_ = rep;
}

void FunicularModel::before_checkpoint(SimulationState& s, const parallel::Communicator& comm, bool at_failure) {
  // Moving grains: the network is triangulated at the positions written, so that a restart,
  // which triangulates those positions and installs the clusters at the radii written, continues
  // on the same network with the same liquid. Not counted as a rebuild (the restarted run does
  // not repeat it, and its series must match).
  if (!motion_ || at_failure) return;
  const funicular::Report before = liquid_->report();
  motion_->follow(*liquid_, s.particles, s.walls, comm, true);
  liquid_->restore_counters(before);
  motion_->settle(*liquid_);
}

void FunicularModel::fill_cluster_record(io::StateRecord& r) const {
  const funicular::FunicularLiquid& L = *liquid_;
  const pores::PoreNetwork& net = L.network();
  pores::record_network_geometry(net, slot_id_, r);
  const std::vector<funicular::ClusterSummary> cl = L.clusters();
  const std::vector<std::int32_t> cell_cluster = L.cell_cluster(), face_cluster = L.face_cluster();
  const std::size_t nc = net.cells(), nf = net.faces();
  r.pore_cell_state.assign(nc, 0);
  r.pore_cell_saturation.assign(nc, 0.0);
  r.pore_cell_content.assign(nc, 0.0);
  r.pore_cell_pressure.assign(nc, 0.0);
  r.pore_cell_cluster_volume.assign(nc, 0.0);
  for (std::size_t c = 0; c < nc; ++c) {
    const std::int32_t k = cell_cluster[c];
    if (k < 0) continue;
    r.pore_cell_state[c] = 2;
    r.pore_cell_content[c] = net.pore_volume[c] - L.cell_gas()[c];
    r.pore_cell_saturation[c] = net.pore_volume[c] > 0 ? r.pore_cell_content[c] / net.pore_volume[c] : 1.0;
    r.pore_cell_pressure[c] = cl[k].pressure;
    r.pore_cell_cluster_volume[c] = cl[k].volume;
  }
  r.pore_face_conductance.assign(nf, 0.0);
  r.pore_face_meniscus_radius.assign(nf, 0.0);
  for (std::size_t f = 0; f < nf; ++f)
    if (face_cluster[f] >= 0 && std::isfinite(cl[face_cluster[f]].radius)) r.pore_face_meniscus_radius[f] = cl[face_cluster[f]].radius;
  r.pore_reservoir_inflow = {0.0};

  r.has_clusters = true;
  for (const auto& c : cl) {
    r.cluster_volume.push_back(c.volume);
    r.cluster_pressure.push_back(c.pressure);
    r.cluster_radius.push_back(c.radius);
    r.cluster_trapped_gas.push_back(c.trapped_gas);
    r.cluster_morphology.push_back(std::uint32_t(c.morphology));
    r.cluster_pores.push_back(c.pores);
    r.cluster_throats.push_back(c.throats);
    r.cluster_menisci.push_back(c.menisci);
    r.cluster_bridges.push_back(c.bridges);
  }
  r.cluster_of_face = face_cluster;
  r.cluster_of_cell = cell_cluster;
  r.cluster_cell_gas = L.cell_gas();
  r.cluster_source_volume = {L.report().source_volume};

  const std::vector<double> pressure = L.bridge_pressure();
  const std::vector<std::int32_t> owner = L.bridge_cluster();
  for (std::size_t b = 0; b < L.bridges().size(); ++b) {
    r.bridge_ids.insert(r.bridge_ids.end(), {slot_id_[L.bridges()[b].lo], slot_id_[L.bridges()[b].hi]});
    r.bridge_volume.push_back(L.bridge_alive()[b] ? L.bridge_volume()[b] : 0.0);
    r.bridge_pressure.push_back(pressure[b]);
    r.bridge_force.push_back(0.0);
    r.bridge_alive.push_back(L.bridge_alive()[b]);
    r.bridge_cluster.push_back(owner[b]);
  }
}

void FunicularModel::record(const SimulationState&, const FileRows& rows,
                            std::span<const parallel::ParticleRecord> particles, io::StateRecord& r) const {
  for (const auto& q : particles) {
    const auto it = std::lower_bound(slot_id_.begin(), slot_id_.end(), q.id);
    r.film_volume.push_back(it != slot_id_.end() && *it == q.id ? liquid_->film()[std::size_t(it - slot_id_.begin())] : 0.0);
  }
  if (rows.comm.rank() == 0) {
    r.has_pores = true;
    fill_cluster_record(r);
  }
}

void FunicularModel::snapshot_written(const std::string& file, double time) {
  snapshots_.erase(std::remove_if(snapshots_.begin(), snapshots_.end(), [&](const io::PoreXdmfEntry& e) { return e.h5_file == file; }),
                   snapshots_.end());
  snapshots_.push_back({file, time, liquid_->network().vertices(), liquid_->network().cells(), true});
}

void FunicularModel::snapshot_found(const std::string& file, double time, const io::StateRecord& r) {
  snapshots_.push_back({file, time, r.pore_vertex_grain.size(), r.pore_cell_state.size(), true});
}

void FunicularModel::write_snapshot_index(const std::string& dir) const {
  io::write_pores_xdmf_series((std::filesystem::path(dir) / "pores.xdmf").string(), snapshots_);
}

}  // namespace wetcd
