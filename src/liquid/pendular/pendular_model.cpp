#include "wetcd/liquid/pendular/pendular_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "wetcd/core/errors.hpp"
#include "wetcd/liquid/pendular/pendular_stages.hpp"

namespace wetcd {

std::unique_ptr<LiquidModel> make_pendular_model(const LiquidModelSetUp& setup) {
  return std::make_unique<PendularModel>(setup);
}

PendularModel::PendularModel(const LiquidModelSetUp& setup) : scene_(setup.scene), restart_file_(setup.restart_file) {
  const scene::LiquidSpec& L = scene_.liquid;
  std::shared_ptr<const liquid::BridgeTable> table;
  try {
    table = std::make_shared<const liquid::BridgeTable>(liquid::BridgeTable::read(L.bridge_table));
  } catch (const InputError& e) {
    throw InputError(scene_.file + ": key 'liquid.bridge_table': " + e.what());
  }
  const auto& th = table->axes().theta;
  if (L.contact_angle < th.front() || L.contact_angle > th.back() + 1e-12)
    throw InputError(scene_.file + ": key 'liquid.contact_angle': the bridge table " + L.bridge_table + " covers " +
                     std::to_string(th.front() * 180 / std::numbers::pi) + " to " +
                     std::to_string(th.back() * 180 / std::numbers::pi) + " degrees");
  if (L.max_bridge_volume > table->axes().volume.back())
    throw InputError(scene_.file + ": key 'liquid.max_bridge_volume': the bridge table " + L.bridge_table +
                     " ends at V/R^3 = " + std::to_string(table->axes().volume.back()));
  law_ = std::make_shared<const liquid::BridgeLaw>(L, table);
}

double PendularModel::reach(double rmax) const {
  // The longest a bridge can be stretched: the rupture gap of the largest bridge on the largest grains.
  return law_->rupture_gap(law_->max_volume(rmax), rmax);
}

void PendularModel::start(SimulationState& s) {
  double rmin = INFINITY;
  for (double r : s.particles.radius) rmin = std::min(rmin, r);
  std::vector<char> dry(s.particles.size());
  for (std::size_t k = 0; k < dry.size(); ++k) dry[k] = s.glued_wall(s.particles.id[k]) >= 0;
  s.pending_bridges = initial_liquid(s.particles, s.domain, s.walls, scene_.liquid, *law_,
                                     scene_.search_margin * rmin, scene_.file, dry);
  s.pending_records = true;
  // Their pressure and force at the set-up positions (every rank holds every grain here).
  const Particles& p = s.particles;
  auto index = [&](std::uint64_t id) {
    return std::uint32_t(std::lower_bound(p.id.begin(), p.id.end(), id) - p.id.begin());
  };
  for (const auto& b : s.pending_bridges) {
    const std::uint32_t i = index(b.lo), j = index(b.hi);
    double n[3];
    const double gap = pair_gap(s.domain, p, i, j, n), R = liquid::pair_radius(p.radius[i], p.radius[j]);
    s.pending_bridge_values.emplace_back(law_->pressure(b.volume, gap, R), law_->force(b.volume, gap, R));
  }
}

void PendularModel::restore(SimulationState& s, const io::StateRecord& r) {
  const std::string& f = restart_file_;
  const std::size_t n = r.id.size();
  if (r.film_volume.size() != n) throw InputError(f + ": checkpoint without liquid (/particles/film_volume)");
  s.particles.film = r.film_volume;
  // (Read in blocks, this rank holds only some ids: distribute_spread checks them as it routes.)
  auto known = [&](std::uint64_t id) {
    if (!r.spread && !std::binary_search(r.id.begin(), r.id.end(), id))
      throw InputError(f + ": a bridge names particle id " + std::to_string(id) + ", which the checkpoint lacks");
  };
  const std::size_t nb = r.bridge_volume.size();
  s.pending_bridges.resize(nb);
  s.pending_bridge_values.resize(nb);
  for (std::size_t k = 0; k < nb; ++k) {
    const std::uint64_t lo = r.bridge_ids[2 * k], hi = r.bridge_ids[2 * k + 1];
    known(lo);
    known(hi);
    if (!(lo < hi)) throw InputError(f + ": bridge " + std::to_string(k) + " is not ordered by ids");
    if (!(r.bridge_volume[k] >= 0)) throw InputError(f + ": bridge " + std::to_string(k) + " has a negative volume");
    s.pending_bridges[k] = {lo, hi, r.bridge_volume[k]};
    s.pending_bridge_values[k] = {r.bridge_pressure[k], r.bridge_force[k]};
  }
}

void PendularModel::add_stages(Pipeline& pipeline, SimulationState& s, std::shared_ptr<parallel::Context> ctx) {
  add_pendular_stages(pipeline, scene_, std::move(ctx), law_, s.domain);
}

std::vector<std::string> PendularModel::series_columns() const {
  return {"liquid_volume", "film_volume",     "bridge_volume", "bridges",
          "ruptures",      "bridges_formed",  "capillary_force", "film_flow_slowed"};
}

void PendularModel::append_series(const SimulationState& s, const parallel::Communicator& comm,
                                  std::vector<double>& row) {
  const Particles& p = s.particles;
  double v[2] = {0, 0};  // films, bridges
  for (std::size_t k = 0; k < p.owned; ++k) v[0] += p.film[k];
  for (double b : s.bridges.volume) v[1] += b;
  if (s.pending_records)  // the bridges of a checkpoint or the set-up, before the first step
    for (const auto& b : s.pending_bridges) v[1] += b.volume;
  comm.sum(v);
  double force = 0;
  for (double f : s.bridges.force) force += f;
  row.push_back(v[0] + v[1]);
  row.push_back(v[0]);
  row.push_back(v[1]);
  row.push_back(double(comm.sum(std::uint64_t(s.pending_records ? s.pending_bridges.size() : s.bridges.size()))));
  row.push_back(double(comm.sum(s.ruptures - ruptures_reported_)));
  row.push_back(double(comm.sum(s.formations - formations_reported_)));
  row.push_back(comm.sum(force));
  row.push_back(double(comm.sum(s.film_flow_limited - slowed_reported_)));
  ruptures_reported_ = s.ruptures;
  formations_reported_ = s.formations;
  slowed_reported_ = s.film_flow_limited;
}

void PendularModel::record(const SimulationState& s, const FileRows& rows,
                           std::span<const parallel::ParticleRecord> particles, io::StateRecord& r) const {
  for (const auto& q : particles) r.film_volume.push_back(q.film);
  struct BridgeRow {
    std::uint64_t lo, hi;
    double volume, pressure, force;
  };
  const Particles& p = s.particles;
  std::vector<std::vector<BridgeRow>> out(rows.comm.size());
  if (s.pending_records) {
    for (std::size_t k = 0; k < s.pending_bridges.size(); ++k) {
      const parallel::BridgeRecord& b = s.pending_bridges[k];
      const auto [pressure, force] = s.pending_bridge_values[k];
      out[rows.rank_of(b.lo)].push_back({b.lo, b.hi, b.volume, pressure, force});
    }
  } else {
    const BridgeSet& br = s.bridges;
    for (std::size_t k = 0; k < br.size(); ++k) {
      const std::uint32_t i = br.i[k], j = br.j[k];
      const double R = liquid::pair_radius(p.radius[i], p.radius[j]);
      double nrm[3];
      const double gap = pair_gap(s.domain, p, i, j, nrm);
      const BridgeRow row{std::min(p.id[i], p.id[j]), std::max(p.id[i], p.id[j]), br.volume[k],
                          law_->pressure(br.volume[k], gap, R), br.force[k]};
      out[rows.rank_of(row.lo)].push_back(row);
    }
  }
  std::vector<BridgeRow> bridges;
  for (const auto& part : rows.comm.exchange(out)) bridges.insert(bridges.end(), part.begin(), part.end());
  std::sort(bridges.begin(), bridges.end(),
            [](const auto& x, const auto& y) { return x.lo != y.lo ? x.lo < y.lo : x.hi < y.hi; });
  for (const auto& q : bridges) {
    r.bridge_ids.insert(r.bridge_ids.end(), {q.lo, q.hi});
    r.bridge_volume.push_back(q.volume);
    r.bridge_pressure.push_back(q.pressure);
    r.bridge_force.push_back(q.force);
  }
}

}  // namespace wetcd
