#include "wetcd/parallel/ghost_layer.hpp"

#include <algorithm>

namespace wetcd::parallel {

void GhostLayer::count(std::size_t bytes, int messages) {
  bytes_sent_ += bytes;
  messages_sent_ += std::uint64_t(messages);
}

void GhostLayer::migrate(Particles& p, const Decomposition& d, std::vector<ContactRecord>& contacts,
                         std::vector<WallContactRecord>& wall_contacts, std::vector<BridgeRecord>& bridges) {
  p.resize(p.owned);
  const int P = comm_.size(), me = comm_.rank();
  if (P == 1) return;
  std::vector<std::vector<ParticleRecord>> out(P);
  std::vector<std::vector<ContactRecord>> out_contacts(P);
  std::vector<std::vector<WallContactRecord>> out_walls(P);
  std::vector<std::vector<BridgeRecord>> out_bridges(P);
  // id -> destination, for the records
  std::vector<std::pair<std::uint64_t, int>> leaving;
  std::size_t kept = 0;
  for (std::size_t k = 0; k < p.owned; ++k) {
    const int o = d.owner_of(p, k);
    if (o != me) {
      out[o].push_back(pack(p, k));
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
    else out_contacts[o].push_back(r);
  }
  contacts.swap(stay);
  std::vector<WallContactRecord> stay_walls;
  for (const auto& r : wall_contacts) {
    const int o = where(r.particle);
    if (o == me) stay_walls.push_back(r);
    else out_walls[o].push_back(r);
  }
  wall_contacts.swap(stay_walls);
  std::vector<BridgeRecord> stay_bridges;
  for (const auto& r : bridges) {
    const int o = where(r.lo);
    if (o == me) stay_bridges.push_back(r);
    else out_bridges[o].push_back(r);
  }
  bridges.swap(stay_bridges);
  std::size_t bytes = 0;
  for (int r = 0; r < P; ++r)
    bytes += out[r].size() * sizeof(ParticleRecord) + out_contacts[r].size() * sizeof(ContactRecord) +
             out_walls[r].size() * sizeof(WallContactRecord) + out_bridges[r].size() * sizeof(BridgeRecord);
  count(bytes, 4 * (P - 1));
  const auto in = comm_.exchange(out);
  const auto in_contacts = comm_.exchange(out_contacts);
  const auto in_walls = comm_.exchange(out_walls);
  const auto in_bridges = comm_.exchange(out_bridges);
  for (int r = 0; r < P; ++r) {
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
  send_.assign(P, {});
  ghost_first_.assign(P, p.owned);
  ghost_count_.assign(P, 0);
  if (P == 1) return;
  const BinGrid& grid = d.grid();
  std::vector<char> seen(P);
  for (std::size_t k = 0; k < p.owned; ++k) {
    std::fill(seen.begin(), seen.end(), 0);
    for (std::uint32_t b : grid.neighbours(grid.bin_of(p.x[k], p.y[k], p.z[k]))) {
      const int o = d.owner(b);
      if (o != me && !seen[o]) {
        seen[o] = 1;
        send_[o].push_back(std::uint32_t(k));
      }
    }
  }
  std::vector<std::vector<ParticleRecord>> out(P);
  std::size_t bytes = 0;
  int messages = 0;
  for (int r = 0; r < P; ++r) {
    for (std::uint32_t k : send_[r]) out[r].push_back(pack(p, k));
    bytes += out[r].size() * sizeof(ParticleRecord);
    messages += out[r].empty() ? 0 : 1;
  }
  count(bytes, messages);
  const auto in = comm_.exchange(out);
  for (int r = 0; r < P; ++r) {
    ghost_first_[r] = p.size();
    ghost_count_[r] = in[r].size();
    for (const auto& rec : in[r]) append(p, rec);
  }
  send_counts_.resize(P);
  for (int r = 0; r < P; ++r) send_counts_[r] = send_[r].size();
}

void GhostLayer::split_masses(Particles& p, const ContactSet& c, const WallContactSet& w) {
  const int P = comm_.size();
  if (P == 1) return;
  std::vector<std::uint32_t> touched(p.size(), 0);
  for (std::size_t k = 0; k < c.size(); ++k) touched[c.i[k]] = touched[c.j[k]] = 1;
  for (std::size_t k = 0; k < w.size(); ++k) touched[w.particle[k]] = 1;
  // ghosts' flags to their owners, counts back to the ghosts
  std::vector<std::vector<std::uint32_t>> flags(P);
  for (int r = 0; r < P; ++r)
    for (std::size_t g = 0; g < ghost_count_[r]; ++g) flags[r].push_back(touched[ghost_first_[r] + g]);
  const auto received = comm_.exchange(flags);
  copies_.assign(p.size(), 1);
  for (std::size_t k = 0; k < p.owned; ++k) copies_[k] = touched[k];
  for (int r = 0; r < P; ++r)
    for (std::size_t n = 0; n < received[r].size(); ++n) copies_[send_[r][n]] += received[r][n];
  std::vector<std::vector<std::uint32_t>> counts(P);
  for (int r = 0; r < P; ++r)
    for (std::uint32_t k : send_[r]) counts[r].push_back(copies_[k]);
  const auto back = comm_.exchange(counts);
  for (int r = 0; r < P; ++r)
    for (std::size_t g = 0; g < back[r].size(); ++g) copies_[ghost_first_[r] + g] = back[r][g];
  count((flags.size() + counts.size()) * sizeof(std::uint32_t), 2 * (P - 1));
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
  const int P = comm_.size();
  if (P == 1) return;
  const std::size_t ns = shared_.size(), nghost = p.size() - p.owned;
  // Ghost corrections back to the owners. The ghosts are stored by owner rank, in the order
  // the owners sent them, so they go out as one array.
  outgoing_.resize(nghost);
  for (std::size_t g = 0; g < nghost; ++g) {
    const std::size_t k = p.owned + g;
    const Velocity& v0 = remembered_[ns + g];
    outgoing_[g] = {p.vx[k] - v0.vx, p.vy[k] - v0.vy, p.vz[k] - v0.vz, p.wx[k] - v0.wx, p.wy[k] - v0.wy, p.wz[k] - v0.wz};
  }
  comm_.exchange_flat(outgoing_, ghost_count_, incoming_, send_counts_);
  // Grains solved (also) elsewhere: start + (own change + copies' changes) / n, the copies
  // added in rank order. A grain solved on this rank only keeps its sweep's result (its
  // copies elsewhere were not touched, their corrections are zero).
  for (std::size_t n = 0; n < ns; ++n) {
    const std::uint32_t k = shared_[n];
    const Velocity& v0 = remembered_[n];
    change_[k] = {p.vx[k] - v0.vx, p.vy[k] - v0.vy, p.vz[k] - v0.vz, p.wx[k] - v0.wx, p.wy[k] - v0.wy, p.wz[k] - v0.wz};
  }
  std::size_t at = 0;
  for (int r = 0; r < P; ++r)
    for (std::uint32_t k : send_[r]) {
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
  for (int r = 0; r < P; ++r)
    for (std::uint32_t k : send_[r]) outgoing_[at++] = {p.vx[k], p.vy[k], p.vz[k], p.wx[k], p.wy[k], p.wz[k]};
  comm_.exchange_flat(outgoing_, send_counts_, incoming_, ghost_count_);
  for (std::size_t g = 0; g < nghost; ++g) {
    const std::size_t k = p.owned + g;
    const Velocity& v = incoming_[g];
    p.vx[k] = v.vx, p.vy[k] = v.vy, p.vz[k] = v.vz;
    p.wx[k] = v.wx, p.wy[k] = v.wy, p.wz[k] = v.wz;
  }
  int messages = 0;
  for (int r = 0; r < P; ++r) messages += (send_counts_[r] > 0) + (ghost_count_[r] > 0);
  count((nghost + outgoing_.size()) * sizeof(Velocity), messages);
}

void GhostLayer::value_counts(std::size_t width) {
  const int P = comm_.size();
  ghost_values_.resize(P);
  send_values_.resize(P);
  for (int r = 0; r < P; ++r) ghost_values_[r] = ghost_count_[r] * width, send_values_[r] = send_counts_[r] * width;
}

void GhostLayer::sum_over_copies(const Particles& p, std::vector<double>& values, std::size_t width) {
  combine_over_copies(p, values, width, false);
}

void GhostLayer::min_over_copies(const Particles& p, std::vector<double>& values, std::size_t width) {
  combine_over_copies(p, values, width, true);
}

void GhostLayer::combine_over_copies(const Particles& p, std::vector<double>& values, std::size_t width,
                                     bool minimum) {
  const int P = comm_.size();
  if (P == 1) return;
  const std::size_t nghost = p.size() - p.owned;
  std::vector<double>& out = values_out_;
  std::vector<double>& in = values_in_;
  out.assign(values.begin() + std::ptrdiff_t(p.owned * width), values.end());
  value_counts(width);
  comm_.exchange_flat(out, ghost_values_, in, send_values_);
  std::size_t at = 0;
  for (int r = 0; r < P; ++r)
    for (std::uint32_t k : send_[r])
      for (std::size_t c = 0; c < width; ++c, ++at) {
        double& v = values[k * width + c];
        v = minimum ? std::min(v, in[at]) : v + in[at];
      }
  count(nghost * width * sizeof(double), 0);
  refresh(p, values, width);
}

void GhostLayer::refresh(const Particles& p, std::vector<double>& values, std::size_t width) {
  const int P = comm_.size();
  if (P == 1) return;
  std::vector<double>& out = values_out_;
  std::vector<double>& in = values_in_;
  out.clear();
  value_counts(width);
  for (int r = 0; r < P; ++r)
    for (std::uint32_t k : send_[r])
      for (std::size_t c = 0; c < width; ++c) out.push_back(values[k * width + c]);
  comm_.exchange_flat(out, send_values_, in, ghost_values_);
  std::copy(in.begin(), in.end(), values.begin() + std::ptrdiff_t(p.owned * width));
  int messages = 0;
  for (int r = 0; r < P; ++r) messages += (send_counts_[r] > 0) + (ghost_count_[r] > 0);
  count(out.size() * sizeof(double), messages);
}

}  // namespace wetcd::parallel
