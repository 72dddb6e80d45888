#include "wetcd/parallel/records.hpp"

#include <algorithm>
#include <numeric>

namespace wetcd::parallel {

ParticleRecord pack(const Particles& p, std::size_t k) {
  return {p.id[k], p.x[k], p.y[k], p.z[k], p.vx[k], p.vy[k], p.vz[k], p.wx[k], p.wy[k], p.wz[k],
          p.radius[k], p.inv_mass[k], p.inv_inertia[k], p.film[k]};
}

void append(Particles& p, const ParticleRecord& r) {
  const std::size_t k = p.size();
  p.resize(k + 1);
  p.id[k] = r.id;
  p.x[k] = r.x, p.y[k] = r.y, p.z[k] = r.z;
  p.vx[k] = r.vx, p.vy[k] = r.vy, p.vz[k] = r.vz;
  p.wx[k] = r.wx, p.wy[k] = r.wy, p.wz[k] = r.wz;
  p.radius[k] = r.radius, p.inv_mass[k] = r.inv_mass, p.inv_inertia[k] = r.inv_inertia;
  p.film[k] = r.film;
}

void to_records(const Particles& p, const ContactSet& c, const WallContactSet& w, std::vector<ContactRecord>& out,
                std::vector<WallContactRecord>& out_walls) {
  out.clear();
  for (std::size_t k = 0; k < c.size(); ++k) {
    const std::uint64_t a = p.id[c.i[k]], b = p.id[c.j[k]];
    if (a < b) out.push_back({a, b, c.rx[k], c.ry[k], c.rz[k]});
    else out.push_back({b, a, -c.rx[k], -c.ry[k], -c.rz[k]});
  }
  out_walls.clear();
  for (std::size_t k = 0; k < w.size(); ++k)
    out_walls.push_back({p.id[w.particle[k]], w.wall[k], w.rx[k], w.ry[k], w.rz[k]});
}

namespace {
// id -> local index of every locally relevant particle
class LocalIndex {
 public:
  explicit LocalIndex(const Particles& p) : index_(p.size()) {
    for (std::size_t k = 0; k < p.size(); ++k) index_[k] = {p.id[k], std::uint32_t(k)};
    std::sort(index_.begin(), index_.end());
  }
  bool find(std::uint64_t id, std::uint32_t& out) const {
    const auto it = std::lower_bound(index_.begin(), index_.end(), std::make_pair(id, std::uint32_t(0)));
    if (it == index_.end() || it->first != id) return false;
    out = it->second;
    return true;
  }

 private:
  std::vector<std::pair<std::uint64_t, std::uint32_t>> index_;
};
}  // namespace

void to_records(const Particles& p, const BridgeSet& b, std::vector<BridgeRecord>& out) {
  out.clear();
  for (std::size_t k = 0; k < b.size(); ++k) {
    const std::uint64_t x = p.id[b.i[k]], y = p.id[b.j[k]];
    out.push_back({std::min(x, y), std::max(x, y), b.volume[k]});
  }
}

std::size_t from_records(const Particles& p, const std::vector<BridgeRecord>& in, BridgeSet& b) {
  const LocalIndex index(p);
  struct Entry {
    std::uint32_t i, j;
    double volume;
  };
  std::vector<Entry> entries;
  entries.reserve(in.size());
  std::size_t lost = 0;
  for (const auto& r : in) {
    std::uint32_t x = 0, y = 0;
    if (!index.find(r.lo, x) || !index.find(r.hi, y)) {
      ++lost;
      continue;
    }
    entries.push_back({std::min(x, y), std::max(x, y), r.volume});
  }
  std::sort(entries.begin(), entries.end(),
            [](const Entry& u, const Entry& v) { return u.i != v.i ? u.i < v.i : u.j < v.j; });
  b.resize(entries.size());
  for (std::size_t k = 0; k < entries.size(); ++k) {
    b.i[k] = entries[k].i;
    b.j[k] = entries[k].j;
    b.volume[k] = entries[k].volume;
    b.gap[k] = b.force[k] = b.pressure[k] = 0;
  }
  return lost;
}

void from_records(const Particles& p, const std::vector<ContactRecord>& in, const std::vector<WallContactRecord>& in_walls,
                  ContactSet& c, WallContactSet& w) {
  const LocalIndex index(p);
  auto local = [&](std::uint64_t id, std::uint32_t& out) { return index.find(id, out); };
  struct Entry {
    std::uint32_t i, j;
    double rx, ry, rz;
  };
  std::vector<Entry> entries;
  entries.reserve(in.size());
  for (const auto& r : in) {
    std::uint32_t a = 0, b = 0;
    if (!local(r.lo, a) || !local(r.hi, b)) continue;
    if (a < b) entries.push_back({a, b, r.rx, r.ry, r.rz});
    else entries.push_back({b, a, -r.rx, -r.ry, -r.rz});
  }
  std::sort(entries.begin(), entries.end(),
            [](const Entry& x, const Entry& y) { return x.i != y.i ? x.i < y.i : x.j < y.j; });
  c.resize(entries.size());
  for (std::size_t k = 0; k < entries.size(); ++k) {
    c.i[k] = entries[k].i;
    c.j[k] = entries[k].j;
    c.nx[k] = c.ny[k] = c.nz[k] = c.gap[k] = c.inv_an[k] = c.inv_at[k] = c.cohesion[k] = 0;
    c.rx[k] = entries[k].rx;
    c.ry[k] = entries[k].ry;
    c.rz[k] = entries[k].rz;
  }
  struct WallEntry {
    std::uint32_t particle, wall;
    double rx, ry, rz;
  };
  std::vector<WallEntry> wall_entries;
  for (const auto& r : in_walls) {
    std::uint32_t a = 0;
    if (local(r.particle, a)) wall_entries.push_back({a, r.wall, r.rx, r.ry, r.rz});
  }
  std::sort(wall_entries.begin(), wall_entries.end(), [](const WallEntry& x, const WallEntry& y) {
    return x.particle != y.particle ? x.particle < y.particle : x.wall < y.wall;
  });
  w.resize(wall_entries.size());
  for (std::size_t k = 0; k < wall_entries.size(); ++k) {
    w.particle[k] = wall_entries[k].particle;
    w.wall[k] = wall_entries[k].wall;
    w.gap[k] = w.inv_an[k] = w.inv_at[k] = 0;
    w.rx[k] = wall_entries[k].rx;
    w.ry[k] = wall_entries[k].ry;
    w.rz[k] = wall_entries[k].rz;
  }
}

}  // namespace wetcd::parallel
