// The funicular liquid on moving grains (docs/FUNICULAR.md, "Moving grains"): the network
// follows the grains, is adopted anew once it is no longer Delaunay with the liquid carried over,
// and the liquid's forces on the grains.
#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "wetcd/core/errors.hpp"
#include "wetcd/liquid/funicular/funicular_liquid.hpp"
#include "wetcd/liquid/pendular/pendular_kernels.hpp"
#include "wetcd/pores/liquid_forces.hpp"
#include "wetcd/pores/pore_geometry.hpp"

namespace wetcd::funicular {

namespace {

// Centre distance minus radii over the minimum image, in the arithmetic of the set-up's
// pair_gap (from lo to hi), so that a restart's gaps are the running run's bit for bit.
double slot_gap(std::span<const Vec3> x, const Domain& d, std::uint32_t lo, std::uint32_t hi, double r_lo, double r_hi,
                Vec3* direction = nullptr) {
  const double dx = d.minimum_image(0, x[hi].x - x[lo].x);
  const double dy = d.minimum_image(1, x[hi].y - x[lo].y);
  const double dz = d.minimum_image(2, x[hi].z - x[lo].z);
  const double dist = std::sqrt(dx * dx + dy * dy + dz * dz);
  if (direction) *direction = {dx / dist, dy / dist, dz / dist};
  return dist - r_lo - r_hi;
}

// A vertex by its grain and, for a wall foot, the wall side it stands on (a grain's foot on the
// floor is not the grain, nor its foot on the lid).
std::uint32_t vertex_key(const pores::PoreNetwork& net, std::uint32_t v) {
  const std::uint32_t g = net.vertex_grain[v];
  const auto& foot = net.vertex_projection[v];
  for (std::uint32_t a = 0; a < 3; ++a)
    if (foot[a] != 0) return 8 * g + 2 + 2 * a + (foot[a] > 0 ? 1 : 0);
  return 8 * g;
}

bool is_foot(const pores::PoreNetwork& net, std::uint32_t v) { return net.vertex_kind[v] == pores::VertexKind::WallFoot; }

template <std::size_t N>
std::array<std::uint32_t, N> grain_key(const pores::PoreNetwork& net, const std::array<std::uint32_t, N>& vertices) {
  std::array<std::uint32_t, N> k{};
  for (std::size_t q = 0; q < N; ++q) k[q] = vertex_key(net, vertices[q]);
  std::sort(k.begin(), k.end());
  return k;
}

// (grain key, index) of every face or cell of a network, sorted for lookup; a key that occurs
// twice (a face and its periodic image with the same grains) resolves to the lowest index.
template <std::size_t N, class Items>
std::vector<std::pair<std::array<std::uint32_t, N>, std::uint32_t>> key_index(const pores::PoreNetwork& net,
                                                                              const Items& items) {
  std::vector<std::pair<std::array<std::uint32_t, N>, std::uint32_t>> out(items.size());
  for (std::size_t q = 0; q < items.size(); ++q) out[q] = {grain_key<N>(net, items[q]), std::uint32_t(q)};
  std::sort(out.begin(), out.end());
  return out;
}

template <std::size_t N>
std::int64_t find_key(const std::vector<std::pair<std::array<std::uint32_t, N>, std::uint32_t>>& index,
                      const std::array<std::uint32_t, N>& key) {
  const auto it = std::lower_bound(index.begin(), index.end(), std::make_pair(key, std::uint32_t(0)));
  return it != index.end() && it->first == key ? std::int64_t(it->second) : -1;
}

}  // namespace

void FunicularLiquid::set_gaps(std::span<const Vec3> x, const Domain& d) {
  if (x.size() != slot_radius_.size())
    throw RuntimeFailure("funicular model: " + std::to_string(x.size()) + " grain positions for " +
                         std::to_string(slot_radius_.size()) + " grains");
  for (BridgeSite& s : sites_) s.gap = slot_gap(x, d, s.lo, s.hi, slot_radius_[s.lo], slot_radius_[s.hi]);
  sites_ready_ = false;
  psi_volume_.assign(sites_.size(), -1.0);  // the filling angles depend on the gap
  psi_.assign(sites_.size(), 0.0);
}

pores::DelaunayCheck FunicularLiquid::move_grains(std::span<const Vec3> x, std::span<const Vec3> displacement,
                                                  const Domain& d, std::array<bool, 3> wall_axis,
                                                  const std::array<std::array<double, 2>, 3>& wall_at, double tolerance) {
  auto moved = std::make_shared<pores::PoreNetwork>(*net_);
  pores::displace_vertices(*moved, displacement, wall_axis);
  for (std::size_t v = 0; v < moved->vertices(); ++v)
    for (int a = 0; a < 3; ++a) {
      const int side = moved->vertex_projection[v][a];
      if (side == 0) continue;
      const double at = wall_at[a][side > 0 ? 1 : 0];
      (a == 0 ? moved->vx[v] : a == 1 ? moved->vy[v] : moved->vz[v]) = at;
    }
  pores::compute_geometry(*moved);
  const pores::DelaunayCheck check = pores::check_delaunay(*moved, tolerance);
  if (!check.holds()) return check;
  net_ = std::move(moved);
  moving_ = true;
  set_gaps(x, d);
  prepare_sites();
  // Same members, new shapes: each cluster's pressure from its conserved volume.
  for (Cluster& c : clusters_) {
    if (!c.alive) continue;
    c.pore_volume = 0;
    for (std::uint32_t cell : c.cells) c.pore_volume += net_->pore_volume[cell] - cell_gas_[cell];
    solve(c);
    hold_bridges(c);
  }
  return check;
}

void FunicularLiquid::adopt_network(pores::PoreNetwork rebuilt, std::span<const Vec3> x, const Domain& d) {
  const double before = liquid_volume();
  FunicularLiquid next(std::move(rebuilt), slot_radius_, law_, par_);
  next.report_ = report_;
  next.moving_ = true;
  next.film_ = film_;
  // Living bridges keep their grains and volumes (ascending (lo, hi), as before).
  std::vector<std::int64_t> new_bridge(sites_.size(), -1);
  for (std::uint32_t b = 0; b < sites_.size(); ++b) {
    if (!bridge_alive_[b]) continue;
    new_bridge[b] = std::int64_t(next.sites_.size());
    next.sites_.push_back(sites_[b]);
    next.bridge_volume_.push_back(bridge_volume_[b]);
    next.bridge_alive_.push_back(1);
    next.bridge_owner_.push_back(-1);
  }
  next.set_gaps(x, d);
  // Wet throats and filled pores by their grains.
  const pores::PoreNetwork& nn = *next.net_;
  const auto faces = key_index<3>(nn, nn.face_vertex);
  const auto cells = key_index<4>(nn, nn.cell_vertex);
  std::vector<std::int32_t> face_from(nn.faces(), -1), cell_from(nn.cells(), -1);  // old cluster
  for (std::uint32_t f = 0; f < net_->faces(); ++f) {
    if (!face_wet_[f]) continue;
    const std::int64_t g = find_key<3>(faces, grain_key<3>(*net_, net_->face_vertex[f]));
    if (g < 0) continue;
    next.face_wet_[g] = 1;
    face_from[g] = face_owner_[f];
  }
  for (std::uint32_t c = 0; c < net_->cells(); ++c) {
    if (!cell_filled_[c]) continue;
    const std::int64_t n = find_key<4>(cells, grain_key<4>(*net_, net_->cell_vertex[c]));
    if (n < 0) continue;
    next.cell_filled_[n] = 1;
    next.cell_gas_[n] = std::min(cell_gas_[c], nn.pore_volume[n]);  // (a bubble never exceeds its pore)
    cell_from[n] = cell_owner_[c];
    for (std::uint32_t g : nn.cell_face[n])  // a filled pore's faces are wet
      if (!next.face_wet_[g]) next.face_wet_[g] = 1, face_from[g] = cell_owner_[c];
  }
  next.prepare_sites();
  // The clusters the members form on the new network, and how many of each old cluster's
  // members each takes.
  const std::size_t nk = clusters_.size();
  std::vector<Cluster> parts;
  std::vector<std::vector<std::pair<std::int32_t, std::uint32_t>>> part_members;  // (old cluster, members)
  std::vector<std::uint32_t> mapped(nk, 0);
  std::vector<std::uint8_t> taken(next.sites_.size(), 0), seen(nn.faces(), 0);
  for (std::uint32_t f = 0; f < nn.faces(); ++f) {
    if (!next.face_wet_[f] || seen[f]) continue;
    Cluster c;
    next.collect(f, c);
    std::vector<std::uint32_t> count(nk, 0);
    for (std::uint32_t g : c.faces) {
      seen[g] = 1;
      if (face_from[g] >= 0) ++count[std::size_t(face_from[g])];
    }
    for (std::uint32_t cell : c.cells)
      if (cell_from[cell] >= 0) ++count[std::size_t(cell_from[cell])];
    for (const auto& bs : c.bridge_share) taken[bs.first] = 1;
    std::vector<std::pair<std::int32_t, std::uint32_t>> members;
    for (std::size_t k = 0; k < nk; ++k)
      if (count[k] > 0) members.push_back({std::int32_t(k), count[k]}), mapped[k] += count[k];
    parts.push_back(std::move(c));
    part_members.push_back(std::move(members));
  }
  // An old cluster's bridges that no new cluster takes are free bridges now, with the volume they
  // held at its pressure: that liquid leaves the cluster's volume.
  std::vector<double> available(nk, 0.0), freed(nk, 0.0);
  for (std::size_t k = 0; k < nk; ++k) available[k] = clusters_[k].alive ? clusters_[k].volume : 0.0;
  for (std::uint32_t b = 0; b < sites_.size(); ++b)
    if (new_bridge[b] >= 0 && bridge_owner_[b] >= 0 && !taken[std::size_t(new_bridge[b])])
      freed[std::size_t(bridge_owner_[b])] += bridge_volume_[b];
  for (std::size_t k = 0; k < nk; ++k) {
    if (!(freed[k] > 0)) continue;
    if (freed[k] <= available[k]) {
      available[k] -= freed[k];
      continue;
    }
    // They held more than the cluster has (a cluster of mostly bridges that lost its throats):
    // they share what there is.
    const double scale = available[k] / freed[k];
    for (std::uint32_t b = 0; b < sites_.size(); ++b)
      if (new_bridge[b] >= 0 && bridge_owner_[b] == std::int32_t(k) && !taken[std::size_t(new_bridge[b])])
        next.bridge_volume_[std::size_t(new_bridge[b])] *= scale;
    available[k] = 0;
  }
  // Shares of the old clusters' liquid, in proportion to the members each part took.
  std::vector<double> rest = available;
  std::vector<std::uint32_t> left = mapped;
  for (std::size_t q = 0; q < parts.size(); ++q) {
    double v = 0;
    for (const auto& [k, n] : part_members[q]) {
      left[std::size_t(k)] -= n;
      const double share = left[std::size_t(k)] == 0 ? rest[std::size_t(k)] : available[std::size_t(k)] * n / mapped[std::size_t(k)];
      rest[std::size_t(k)] -= share;
      v += share;
    }
    parts[q].volume = v;
  }
  // A cluster none of whose members is left gives its liquid to the films of its grains.
  for (std::size_t k = 0; k < nk; ++k) {
    if (!clusters_[k].alive || mapped[k] > 0 || !(available[k] > 0)) continue;
    std::vector<std::uint32_t> grains;
    for (std::uint32_t f : clusters_[k].faces)
      for (std::uint32_t v : net_->face_vertex[f])
        if (!is_foot(*net_, v)) grains.push_back(net_->vertex_grain[v]);
    std::sort(grains.begin(), grains.end());
    grains.erase(std::unique(grains.begin(), grains.end()), grains.end());
    double r = available[k];
    for (std::size_t q = 0; q < grains.size(); ++q) {
      const double v = q + 1 == grains.size() ? r : available[k] / double(grains.size());
      next.film_[grains[q]] += v;
      r -= v;
    }
  }
  for (Cluster& c : parts) {
    const std::int32_t k = next.install(std::move(c));
    next.solve(next.clusters_[std::size_t(k)]);
    next.hold_bridges(next.clusters_[std::size_t(k)]);
  }
  next.canonicalize();
  ++next.report_.rebuilds;
  next.report_.rebuild_change += next.liquid_volume() - before;
  *this = std::move(next);
}

std::uint64_t FunicularLiquid::form_bridges(std::span<const std::pair<std::uint32_t, std::uint32_t>> pairs,
                                            std::span<const Vec3> x, const Domain& d, double fraction,
                                            double min_bridge_volume) {
  if (pairs.empty()) return 0;  // (most steps)
  const std::size_t n = slot_radius_.size();
  // The pendular rule (pendular_kernels.hpp): each grain's new bridges share `fraction` of its
  // film; a bridge below the floor is refused and its shares stay in the films.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> fresh;
  std::vector<double> count(n, 0.0), formed(n, 0.0), volume;
  for (std::size_t q = 0; q < pairs.size(); ++q) {
    const auto [lo, hi] = pairs[q];
    if (!(lo < hi) || hi >= n || (q > 0 && !(pairs[q - 1] < pairs[q])))
      throw RuntimeFailure("funicular model: new bridges must be ordered pairs of grain slots, ascending");
    if (bridged(lo, hi) || !(film_[lo] + film_[hi] > 0)) continue;
    fresh.push_back({lo, hi});
    count[lo] += 1, count[hi] += 1;
  }
  std::size_t kept = 0;
  for (const auto& [lo, hi] : fresh) {
    const double v = pendular::new_bridge_volume(fraction, film_[lo], count[lo], film_[hi], count[hi]);
    if (!(v >= pendular::formation_floor(min_bridge_volume, slot_radius_[lo], slot_radius_[hi]))) continue;
    fresh[kept++] = {lo, hi};
    volume.push_back(v);
    formed[lo] += 1, formed[hi] += 1;
  }
  fresh.resize(kept);
  for (std::size_t g = 0; g < n; ++g)
    if (formed[g] > 0) film_[g] -= pendular::film_given(fraction, film_[g], count[g], formed[g]);
  if (fresh.empty()) return 0;
  // Into the site list in (lo, hi) order (restarts add the sites in that order); a ruptured site
  // of the pair is revived in place.
  const std::size_t nb = sites_.size();
  std::vector<BridgeSite> sites;
  std::vector<double> bv, pv, pa;
  std::vector<std::uint8_t> alive;
  std::vector<std::int32_t> owner;
  std::vector<std::uint32_t> index(nb), added;  // old site -> new site; the new bridges' sites
  sites.reserve(nb + kept), bv.reserve(nb + kept), pv.reserve(nb + kept), pa.reserve(nb + kept);
  alive.reserve(nb + kept), owner.reserve(nb + kept);
  const bool cached = psi_volume_.size() == nb;
  std::size_t a = 0;
  for (std::size_t m = 0; m <= kept; ++m) {
    const auto key = m < kept ? fresh[m] : std::make_pair(std::uint32_t(n), std::uint32_t(n));
    for (; a < nb && std::make_pair(sites_[a].lo, sites_[a].hi) < key; ++a) {
      index[a] = std::uint32_t(sites.size());
      sites.push_back(sites_[a]), bv.push_back(bridge_volume_[a]), alive.push_back(bridge_alive_[a]);
      owner.push_back(bridge_owner_[a]);
      pv.push_back(cached ? psi_volume_[a] : -1.0), pa.push_back(cached ? psi_[a] : 0.0);
    }
    if (m == kept) break;
    const auto [lo, hi] = key;
    const bool revived = a < nb && sites_[a].lo == lo && sites_[a].hi == hi;
    if (revived) index[a++] = std::uint32_t(sites.size());
    added.push_back(std::uint32_t(sites.size()));
    sites.push_back({lo, hi, slot_gap(x, d, lo, hi, slot_radius_[lo], slot_radius_[hi]),
                     liquid::pair_radius(slot_radius_[lo], slot_radius_[hi])});
    bv.push_back(0.0), alive.push_back(1), owner.push_back(-1), pv.push_back(-1.0), pa.push_back(0.0);
  }
  sites_ = std::move(sites), bridge_volume_ = std::move(bv), bridge_alive_ = std::move(alive);
  bridge_owner_ = std::move(owner), psi_volume_ = std::move(pv), psi_ = std::move(pa);
  for (Cluster& c : clusters_)
    for (auto& bs : c.bridge_share) bs.first = index[bs.first];
  sites_ready_ = false;
  prepare_sites();
  // Each new bridge is a free body with its liquid (the table's largest volume at most: the excess
  // goes to the films, as for any free bridge) ...
  for (std::size_t m = 0; m < kept; ++m) add_to_body(-1 - std::int64_t(added[m]), volume[m]);
  // ... unless it sits on an edge of a wet throat: the liquid there wets the new contact, so the
  // bridge is one of the cluster's (Eq. 7 counts it) and its liquid joins the cluster's volume;
  // the cluster is re-collected (taking any other cluster with a throat on that edge) and solved.
  // No criterion is asked here: a cluster that can no longer hold its menisci drains in the
  // relaxation that follows (d1, d2), like one whose grains moved.
  bool joined = false;
  for (std::uint32_t b : added) {
    if (bridge_owner_[b] >= 0) continue;  // taken by an earlier new bridge's cluster
    std::int64_t seed = -1;
    for (std::uint32_t q = bridge_face_start_[b]; q < bridge_face_start_[b + 1] && seed < 0; ++q)
      if (face_wet_[bridge_face_[q]]) seed = bridge_face_[q];
    if (seed < 0) continue;
    Cluster c;
    collect(std::uint32_t(seed), c);
    std::vector<std::int32_t> old;
    c.volume = absorbed_volume(c, old);
    solve(c);
    for (std::int32_t k : old) drop(k);
    hold_bridges(clusters_[std::size_t(install(std::move(c)))]);
    joined = true;
  }
  if (joined) canonicalize();
  report_.formed += kept;
  return kept;
}

double FunicularLiquid::grain_forces(std::span<const Vec3> x, const Domain& d, std::vector<double>& force) const {
  force.assign(3 * slot_radius_.size(), 0.0);
  auto add = [&](std::uint32_t slot, Vec3 f) {
    force[3 * slot] += f.x, force[3 * slot + 1] += f.y, force[3 * slot + 2] += f.z;
  };
  const pores::PoreNetwork& net = *net_;
  std::vector<std::uint8_t>& submerged = forces_submerged_;
  submerged.assign(sites_.size(), 0);
  std::vector<std::pair<std::int64_t, Vec3>>& part = forces_part_;  // one cluster's forces on its grains (-1: a wall)
  double net_sum = 0, magnitude_sum = 0;
  for (const Cluster& c : clusters_) {
    if (!c.alive) continue;
    for (const auto& [b, n] : c.bridge_share) submerged[b] = n == 0;
    if (!std::isfinite(c.radius)) continue;  // saturated and closed: no interface, no pressure
    part.clear();
    // Pore bodies: -P R^2 S on each grain, S the vector area of its surface in the cell (a pore
    // holding a bubble in proportion to its liquid).
    for (std::uint32_t cell : c.cells) {
      const double pv = net.pore_volume[cell];
      const double wet = pv > 0 ? std::clamp((pv - cell_gas_[cell]) / pv, 0.0, 1.0) : 1.0;
      const auto& cv = net.cell_vertex[cell];
      for (int k = 0; k < 4; ++k) {
        const double R = net.vradius[cv[k]];
        const Vec3 S = pores::cone_patch_vector_area(net.vertex(cv[k]), net.vertex(cv[(k + 1) % 4]),
                                                     net.vertex(cv[(k + 2) % 4]), net.vertex(cv[(k + 3) % 4]));
        part.push_back({is_foot(net, cv[k]) ? -1 : std::int64_t(net.vertex_grain[cv[k]]), (-c.pressure * wet * R * R) * S});
      }
    }
    for (const MeniscusSite& m : c.menisci) {
      if (m.closed || !m.geometry.exists) continue;
      const std::array<Vec3, 3> f = pores::meniscus_grain_forces(throat(m.face, m.side), m.geometry.axis_point, c.pressure);
      for (int q = 0; q < 3; ++q) {
        const std::uint32_t v = sides_[m.face][m.side].corner[q];
        part.push_back({is_foot(net, v) ? -1 : std::int64_t(net.vertex_grain[v]), f[q]});
      }
    }
    // A liquid body has no mass: its forces on the grains (and walls) sum to zero. The pore-body
    // and meniscus forces of the model do not quite (their closure is approximate), so the sum
    // is taken back from the solids in proportion to the force each gets; its size is reported.
    // A wall's part (at its feet) is not applied: walls feel no liquid in this version.
    Vec3 total{};
    double magnitude = 0;
    for (const auto& [g, f] : part) total = total + f, magnitude += norm(f);
    if (magnitude > 0)
      for (auto& [g, f] : part)
        if (g >= 0) add(std::uint32_t(g), f - (norm(f) / magnitude) * total);
    net_sum += norm(total), magnitude_sum += magnitude;
  }
  for (std::uint32_t b = 0; b < sites_.size(); ++b) {
    if (!bridge_alive_[b] || submerged[b] || !(bridge_volume_[b] > 0)) continue;
    const BridgeSite& s = sites_[b];
    Vec3 n{};
    const double gap = slot_gap(x, d, s.lo, s.hi, slot_radius_[s.lo], slot_radius_[s.hi], &n);
    const double F = law_->force(bridge_volume_[b], gap, s.radius);  // attraction
    add(s.lo, F * n);
    add(s.hi, -F * n);
  }
  return magnitude_sum > 0 ? net_sum / magnitude_sum : 0.0;
}

}  // namespace wetcd::funicular
