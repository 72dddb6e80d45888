#include "wetcd/parallel/ghost_layer.hpp"

#include <algorithm>
#include <string>

#include "wetcd/core/errors.hpp"

namespace wetcd::parallel {

namespace {

// A global exchange (MPI_Alltoall of the counts, MPI_Alltoallv of the records) in the counters.
template <class T>
void count_global(Traffic& t, const std::vector<std::vector<T>>& out, int P) {
  t.messages += 2 * std::uint64_t(P - 1);
  t.bytes += std::uint64_t(P - 1) * sizeof(int);
  for (const auto& part : out) t.bytes += part.size() * sizeof(T);
}

}  // namespace

void GhostLayer::migrate(Particles& p, const Decomposition& d, std::vector<ContactRecord>& contacts,
                         std::vector<WallContactRecord>& wall_contacts, std::vector<BridgeRecord>& bridges) {
  p.resize(p.owned);
  const int P = comm_.size(), me = comm_.rank();
  if (P == 1) return;
  // A grain was in this rank's bins at the last migration; a move of up to one bin takes it to a
  // partner. After a repartition (the graph is of the old ownership; the same decision on every
  // rank) any rank may own it, and a grain that moved further is found by one small reduction.
  const bool current = graph_.built_for(d);
  std::vector<int> dest(p.owned);
  bool far = false;
  for (std::size_t k = 0; k < p.owned; ++k) {
    dest[k] = d.owner_of(p, k);
    if (dest[k] != me && (!current || graph_.slot(dest[k]) < 0)) far = true;
  }
  const bool global = !current || (graph_.routing() == NeighbourGraph::Routing::Neighbour && comm_.any(far));
  if (global) ++global_migrations_;
  // Outgoing records per rank (global) or per partner slot, both in ascending rank order.
  const std::size_t n = global ? std::size_t(P) : graph_.size();
  auto index = [&](int rank) { return global ? std::size_t(rank) : std::size_t(graph_.slot(rank)); };
  std::vector<std::vector<ParticleRecord>> out(n);
  std::vector<std::vector<ContactRecord>> out_contacts(n);
  std::vector<std::vector<WallContactRecord>> out_walls(n);
  std::vector<std::vector<BridgeRecord>> out_bridges(n);
  // id -> destination, for the records
  std::vector<std::pair<std::uint64_t, int>> leaving;
  std::size_t kept = 0;
  for (std::size_t k = 0; k < p.owned; ++k) {
    const int o = dest[k];
    if (o != me) {
      out[index(o)].push_back(pack(p, k));
      leaving.emplace_back(p.id[k], o);
      ++migrated_;
      continue;
    }
    if (kept != k) p.copy_within(k, kept);
    ++kept;
  }
  p.resize(kept);
  p.owned = kept;
  std::sort(leaving.begin(), leaving.end());
  auto where = [&](std::uint64_t id) {
    const auto it = std::lower_bound(leaving.begin(), leaving.end(), std::make_pair(id, -1));
    return it != leaving.end() && it->first == id ? it->second : me;
  };
  std::vector<ContactRecord> stay;
  for (const auto& r : contacts) {
    const int o = where(r.lo);
    if (o == me) stay.push_back(r);
    else out_contacts[index(o)].push_back(r);
  }
  contacts.swap(stay);
  std::vector<WallContactRecord> stay_walls;
  for (const auto& r : wall_contacts) {
    const int o = where(r.particle);
    if (o == me) stay_walls.push_back(r);
    else out_walls[index(o)].push_back(r);
  }
  wall_contacts.swap(stay_walls);
  std::vector<BridgeRecord> stay_bridges;
  for (const auto& r : bridges) {
    const int o = where(r.lo);
    if (o == me) stay_bridges.push_back(r);
    else out_bridges[index(o)].push_back(r);
  }
  bridges.swap(stay_bridges);
  auto send = [&](const auto& records) {
    if (!global) return graph_.exchange(records, step_);
    count_global(step_, records, P);
    return comm_.exchange(records);
  };
  const auto in = send(out);
  const auto in_contacts = send(out_contacts);
  const auto in_walls = send(out_walls);
  const auto in_bridges = send(out_bridges);
  for (std::size_t r = 0; r < n; ++r) {
    for (const auto& rec : in[r]) append(p, rec);
    contacts.insert(contacts.end(), in_contacts[r].begin(), in_contacts[r].end());
    wall_contacts.insert(wall_contacts.end(), in_walls[r].begin(), in_walls[r].end());
    bridges.insert(bridges.end(), in_bridges[r].begin(), in_bridges[r].end());
  }
  p.owned = p.size();
}

void GhostLayer::build(Particles& p, const Decomposition& d) {
  const int P = comm_.size(), me = comm_.rank();
  p.resize(p.owned);
  if (P > 1 && !graph_.built_for(d)) graph_.build(d);  // collective: the revision is the same on every rank
  const std::size_t n = P == 1 ? 0 : graph_.size();
  send_.assign(n, {});
  ghost_first_.assign(n, p.owned);
  ghost_count_.assign(n, 0);
  send_counts_.assign(n, 0);
  if (P == 1) return;
  const BinGrid& grid = d.grid();
  std::vector<char> seen(n);
  for (std::size_t k = 0; k < p.owned; ++k) {
    std::fill(seen.begin(), seen.end(), 0);
    for (std::uint32_t b : grid.neighbours(grid.bin_of(p.x[k], p.y[k], p.z[k]))) {
      const int o = d.owner(b);
      if (o == me) continue;
      // The grain is in one of this rank's bins (migrate), so the owner of a bin next to it is a partner.
      const int s = graph_.slot(o);
      if (s < 0) throw RuntimeFailure("GhostLayer::build: rank " + std::to_string(o) + " owns a bin next to grain " +
                                      std::to_string(p.id[k]) + " but is no partner of rank " + std::to_string(me));
      if (!seen[std::size_t(s)]) {
        seen[std::size_t(s)] = 1;
        send_[std::size_t(s)].push_back(std::uint32_t(k));
      }
    }
  }
  std::vector<std::vector<ParticleRecord>> out(n);
  for (std::size_t s = 0; s < n; ++s)
    for (std::uint32_t k : send_[s]) out[s].push_back(pack(p, k));
  const auto in = graph_.exchange(out, step_);
  for (std::size_t s = 0; s < n; ++s) {
    ghost_first_[s] = p.size();
    ghost_count_[s] = in[s].size();
    for (const auto& rec : in[s]) append(p, rec);
    send_counts_[s] = send_[s].size();
  }
}

void GhostLayer::split_masses(Particles& p, const ContactSet& c, const WallContactSet& w) {
  if (comm_.size() == 1) return;
  std::vector<std::uint32_t> touched(p.size(), 0);
  for (std::size_t k = 0; k < c.size(); ++k) touched[c.i[k]] = touched[c.j[k]] = 1;
  for (std::size_t k = 0; k < w.size(); ++k) touched[w.particle[k]] = 1;
  // ghosts' flags to their owners, counts back to the ghosts (ghosts are stored by partner, in
  // the order the owners sent them: one array each way)
  const std::size_t n = graph_.size(), nghost = p.size() - p.owned;
  flags_out_.assign(touched.begin() + std::ptrdiff_t(p.owned), touched.end());
  graph_.exchange_flat(flags_out_, ghost_count_, flags_in_, send_counts_, step_);
  copies_.assign(p.size(), 1);
  for (std::size_t k = 0; k < p.owned; ++k) copies_[k] = touched[k];
  std::size_t at = 0;
  for (std::size_t s = 0; s < n; ++s)
    for (std::uint32_t k : send_[s]) copies_[k] += flags_in_[at++];
  flags_out_.clear();
  for (std::size_t s = 0; s < n; ++s)
    for (std::uint32_t k : send_[s]) flags_out_.push_back(copies_[k]);
  graph_.exchange_flat(flags_out_, send_counts_, flags_in_, ghost_count_, step_);
  for (std::size_t g = 0; g < nghost; ++g) copies_[p.owned + g] = flags_in_[g];
  true_inv_mass_ = p.inv_mass;
  true_inv_inertia_ = p.inv_inertia;
  // Owned grains whose contacts (some or all) are solved elsewhere: their velocity after a
  // sweep comes from the exchange.
  shared_.clear();
  is_shared_.assign(p.owned, 0);
  for (std::size_t k = 0; k < p.owned; ++k)
    if (copies_[k] > touched[k]) {
      shared_.push_back(std::uint32_t(k));
      is_shared_[k] = 1;
    }
  for (std::size_t k = 0; k < p.size(); ++k) {
    copies_[k] = std::max<std::uint32_t>(copies_[k], 1);
    p.inv_mass[k] *= copies_[k];
    p.inv_inertia[k] *= copies_[k];
  }
  change_.resize(p.owned);
}

void GhostLayer::restore_masses(Particles& p) const {
  if (comm_.size() == 1) return;
  p.inv_mass = true_inv_mass_;
  p.inv_inertia = true_inv_inertia_;
}

void GhostLayer::remember_velocities(const Particles& p) {
  if (comm_.size() == 1) return;
  // Only what the exchange touches: the shared owned grains and the ghosts.
  const std::size_t ns = shared_.size();
  remembered_.resize(ns + p.size() - p.owned);
  for (std::size_t n = 0; n < ns; ++n) {
    const std::uint32_t k = shared_[n];
    remembered_[n] = {p.vx[k], p.vy[k], p.vz[k], p.wx[k], p.wy[k], p.wz[k]};
  }
  for (std::size_t k = p.owned; k < p.size(); ++k)
    remembered_[ns + k - p.owned] = {p.vx[k], p.vy[k], p.vz[k], p.wx[k], p.wy[k], p.wz[k]};
}

void GhostLayer::reduce_and_refresh(Particles& p) {
  if (comm_.size() == 1) return;
  ++sweeps_;
  const std::size_t ns = shared_.size(), nghost = p.size() - p.owned, n = graph_.size();
  // Ghost corrections back to the owners. The ghosts are stored by owner rank, in the order
  // the owners sent them, so they go out as one array.
  outgoing_.resize(nghost);
  for (std::size_t g = 0; g < nghost; ++g) {
    const std::size_t k = p.owned + g;
    const Velocity& v0 = remembered_[ns + g];
    outgoing_[g] = {p.vx[k] - v0.vx, p.vy[k] - v0.vy, p.vz[k] - v0.vz, p.wx[k] - v0.wx, p.wy[k] - v0.wy, p.wz[k] - v0.wz};
  }
  graph_.exchange_flat(outgoing_, ghost_count_, incoming_, send_counts_, sweep_);
  // Grains solved (also) elsewhere: start + (own change + copies' changes) / n, the copies
  // added in rank order. A grain solved on this rank only keeps its sweep's result (its
  // copies elsewhere were not touched, their corrections are zero).
  for (std::size_t n = 0; n < ns; ++n) {
    const std::uint32_t k = shared_[n];
    const Velocity& v0 = remembered_[n];
    change_[k] = {p.vx[k] - v0.vx, p.vy[k] - v0.vy, p.vz[k] - v0.vz, p.wx[k] - v0.wx, p.wy[k] - v0.wy, p.wz[k] - v0.wz};
  }
  std::size_t at = 0;
  for (std::size_t s = 0; s < n; ++s)
    for (std::uint32_t k : send_[s]) {
      const Velocity& c = incoming_[at++];
      if (!is_shared_[k]) continue;
      Velocity& d = change_[k];
      d.vx += c.vx, d.vy += c.vy, d.vz += c.vz, d.wx += c.wx, d.wy += c.wy, d.wz += c.wz;
    }
  for (std::size_t n = 0; n < ns; ++n) {
    const std::uint32_t k = shared_[n];
    const double inv = 1.0 / copies_[k];
    const Velocity& v0 = remembered_[n];
    const Velocity& d = change_[k];
    p.vx[k] = v0.vx + d.vx * inv, p.vy[k] = v0.vy + d.vy * inv, p.vz[k] = v0.vz + d.vz * inv;
    p.wx[k] = v0.wx + d.wx * inv, p.wy[k] = v0.wy + d.wy * inv, p.wz[k] = v0.wz + d.wz * inv;
  }
  // The owners' velocities to every ghost copy, received straight in ghost order.
  outgoing_.resize(incoming_.size());
  at = 0;
  for (std::size_t s = 0; s < n; ++s)
    for (std::uint32_t k : send_[s]) outgoing_[at++] = {p.vx[k], p.vy[k], p.vz[k], p.wx[k], p.wy[k], p.wz[k]};
  graph_.exchange_flat(outgoing_, send_counts_, incoming_, ghost_count_, sweep_);
  for (std::size_t g = 0; g < nghost; ++g) {
    const std::size_t k = p.owned + g;
    const Velocity& v = incoming_[g];
    p.vx[k] = v.vx, p.vy[k] = v.vy, p.vz[k] = v.vz;
    p.wx[k] = v.wx, p.wy[k] = v.wy, p.wz[k] = v.wz;
  }
}

void GhostLayer::value_counts(std::size_t width) {
  const std::size_t n = graph_.size();
  ghost_values_.resize(n);
  send_values_.resize(n);
  for (std::size_t s = 0; s < n; ++s) ghost_values_[s] = ghost_count_[s] * width, send_values_[s] = send_counts_[s] * width;
}

void GhostLayer::sum_over_copies(const Particles& p, std::vector<double>& values, std::size_t width) {
  combine_over_copies(p, values, width, false);
}

void GhostLayer::min_over_copies(const Particles& p, std::vector<double>& values, std::size_t width) {
  combine_over_copies(p, values, width, true);
}

void GhostLayer::combine_over_copies(const Particles& p, std::vector<double>& values, std::size_t width,
                                     bool minimum) {
  if (comm_.size() == 1) return;
  std::vector<double>& out = values_out_;
  std::vector<double>& in = values_in_;
  out.assign(values.begin() + std::ptrdiff_t(p.owned * width), values.end());
  value_counts(width);
  graph_.exchange_flat(out, ghost_values_, in, send_values_, step_);
  std::size_t at = 0;
  for (std::uint32_t s = 0; s < graph_.size(); ++s)
    for (std::uint32_t k : send_[s])
      for (std::size_t c = 0; c < width; ++c, ++at) {
        double& v = values[k * width + c];
        v = minimum ? std::min(v, in[at]) : v + in[at];
      }
  refresh(p, values, width);
}

void GhostLayer::refresh(const Particles& p, std::vector<double>& values, std::size_t width) {
  if (comm_.size() == 1) return;
  std::vector<double>& out = values_out_;
  std::vector<double>& in = values_in_;
  out.clear();
  value_counts(width);
  for (const auto& part : send_)
    for (std::uint32_t k : part)
      for (std::size_t c = 0; c < width; ++c) out.push_back(values[k * width + c]);
  graph_.exchange_flat(out, send_values_, in, ghost_values_, step_);
  std::copy(in.begin(), in.end(), values.begin() + std::ptrdiff_t(p.owned * width));
}

}  // namespace wetcd::parallel
