#include "wetcd/liquid/funicular/funicular_liquid.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "wetcd/core/errors.hpp"

namespace wetcd::funicular {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kVolumeTolerance = 1e-13;  // relative: a cluster's volume matched by its radius

// Liquid of a split or a rupture goes to the grains in proportion to their surfaces (as in the
// pendular model, Sec. 3.2).
double share_of_first(double volume, double ri, double rj) { return volume * (ri * ri) / (ri * ri + rj * rj); }

double angle_between(Vec3 a, Vec3 b) { return std::atan2(norm(cross(a, b)), dot(a, b)); }

// The volume a cluster's bridge is held at where no stable bridge exists at the cluster's
// pressure: the marginal (smallest stable) bridge, which d3 ruptures next. Where no bridge of the
// table spans the gap at all (the smallest stable volume is infinite) it holds nothing, at every
// pressure, and d3 ruptures it as well (the cluster's liquid stays with the cluster).
double held_without_stable(double stable_volume) { return std::isfinite(stable_volume) ? stable_volume : 0.0; }

}  // namespace

const char* morphology_name(Morphology m) {
  switch (m) {
    case Morphology::Bridge: return "bridges";
    case Morphology::Trimer: return "trimers";
    case Morphology::Pentamer: return "pentamers";
    case Morphology::Heptamer: return "heptamers";
    case Morphology::Tetrahedral: return "tetrahedral";
    case Morphology::Large: return "large";
  }
  return "?";
}

const char* criterion_name(int c) {
  static const char* names[kCriteria] = {"i1", "i2", "i3", "i4", "d1", "d2", "d3"};
  return c >= 0 && c < kCriteria ? names[c] : "?";
}

double toroidal_bridge_area(double psi, double gap, double radius, double theta) {
  // Fisher (1926), sphere radius 1, half gap h: meridian radius r1, neck r2; the arc spans
  // +-phi about the neck, phi = pi/2 - psi - theta. Area = 2 pi int y ds over the arc.
  const double h = 0.5 * std::max(gap, 0.0) / radius;
  const double r1 = (1 + h - std::cos(psi)) / std::cos(psi + theta);
  const double r2 = std::sin(psi) - r1 * (1 - std::sin(psi + theta));
  const double phi = 0.5 * kPi - psi - theta;
  const double area = 2 * kPi * r1 * (2 * phi * (r1 + r2) - 2 * r1 * std::sin(phi));
  return std::max(area, 0.0) * radius * radius;
}

FunicularLiquid::FunicularLiquid(pores::PoreNetwork net, std::vector<double> slot_radius,
                                 std::shared_ptr<const liquid::BridgeLaw> law, Parameters par)
    : net_(std::make_shared<const pores::PoreNetwork>(std::move(net))), slot_radius_(std::move(slot_radius)), law_(std::move(law)), par_(par) {
  for (double r : slot_radius_) point_radius_ = std::max(point_radius_, 1e-9 * r);
  const std::size_t nf = net_->faces(), nc = net_->cells();
  sides_.resize(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    for (int s = 0; s < 2; ++s) {
      Side& side = sides_[f][s];
      side.cell = net_->face_cell[f][s];
      if (side.cell == pores::kNoCell) {
        side.corner = net_->face_vertex[f];
        continue;
      }
      const auto& cv = net_->cell_vertex[side.cell];
      int k = 0;
      while (k < 4 && net_->cell_face[side.cell][k] != f) ++k;
      if (k == 4) throw RuntimeFailure("pore network: a face is not a face of its cell");
      side.fourth = cv[k];
      int m = 0;
      // The cell's own copies of the face's vertices, in the face's corner order (same grains;
      // a grain and its foot on a wall are told apart by their projection).
      for (int c = 0; c < 3; ++c) {
        const std::uint32_t fv = net_->face_vertex[f][c];
        const std::uint32_t g = net_->vertex_grain[fv];
        std::uint32_t found = kNone;
        for (int q = 0; q < 4; ++q)
          if (q != k && net_->vertex_grain[cv[q]] == g && net_->vertex_projection[cv[q]] == net_->vertex_projection[fv] &&
              found == kNone)
            found = cv[q];
        if (found == kNone) throw RuntimeFailure("pore network: a cell's face has other grains than the face");
        side.corner[m++] = found;
      }
    }
  }
  face_wet_.assign(nf, 0);
  face_owner_.assign(nf, -1);
  cell_filled_.assign(nc, 0);
  cell_owner_.assign(nc, -1);
  cell_gas_.assign(nc, 0.0);
  face_meniscus_.assign(nf, {MeniscusRef{}, MeniscusRef{}});
  film_.assign(slot_radius_.size(), 0.0);
}

// ---------------------------------------------------------------- bridges

void FunicularLiquid::add_bridge(const BridgeSite& site, double volume) {
  if (!(site.lo < site.hi) || site.hi >= slot_radius_.size())
    throw InputError("funicular bridge between grain slots " + std::to_string(site.lo) + " and " +
                     std::to_string(site.hi) + ": not an ordered pair of grains");
  if (!sites_.empty() && !(std::make_pair(sites_.back().lo, sites_.back().hi) < std::make_pair(site.lo, site.hi)))
    throw InputError("funicular bridges must be added in (lo, hi) order");
  sites_.push_back(site);
  bridge_volume_.push_back(volume);
  bridge_alive_.push_back(volume > 0 ? 1 : 0);
  bridge_owner_.push_back(-1);
  sites_ready_ = false;
}

void FunicularLiquid::prepare_sites() {
  if (sites_ready_) return;
  const std::size_t nb = sites_.size(), nf = net_->faces();
  rupture_volume_.resize(nb);
  for (std::size_t b = 0; b < nb; ++b) {
    // The smallest bridge that spans the gap: rupture_gap(V) = gap (rupture_gap rises with V).
    const double R = sites_[b].radius, g = sites_[b].gap;
    if (!(g > 0)) {
      rupture_volume_[b] = 0;
      continue;
    }
    double lo = 1e-12 * R * R * R, hi = law_->table_volume_limit(R);
    if (law_->rupture_gap(hi, R) < g) {
      rupture_volume_[b] = std::numeric_limits<double>::infinity();  // no bridge of the table spans it
      continue;
    }
    for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
      const double mid = std::sqrt(lo * hi);
      (law_->rupture_gap(mid, R) < g ? lo : hi) = mid;
    }
    rupture_volume_[b] = hi;
  }
  // The minimum of P(V) at each gap (golden section on log V): the start of the stable branch.
  stable_volume_.resize(nb);
  stable_pressure_.resize(nb);
  for (std::size_t b = 0; b < nb; ++b) {
    const double R = sites_[b].radius;
    double lo = std::max(rupture_volume_[b], 1e-12 * R * R * R), hi = law_->table_volume_limit(R);
    if (!(lo < hi)) {
      stable_volume_[b] = lo, stable_pressure_[b] = std::numeric_limits<double>::infinity();
      continue;
    }
    if (!(sites_[b].gap > 0)) {  // at contact P(V) rises from the smallest bridges on
      stable_volume_[b] = lo, stable_pressure_[b] = bridge_pressure_of(std::uint32_t(b), lo);
      continue;
    }
    const double g = 0.5 * (std::sqrt(5.0) - 1);
    double a = std::log(lo), d = std::log(hi);
    double x1 = d - g * (d - a), x2 = a + g * (d - a);
    double f1 = bridge_pressure_of(std::uint32_t(b), std::exp(x1)), f2 = bridge_pressure_of(std::uint32_t(b), std::exp(x2));
    for (int it = 0; it < 200 && d - a > 1e-12; ++it) {
      if (f1 < f2) d = x2, x2 = x1, f2 = f1, x1 = d - g * (d - a), f1 = bridge_pressure_of(std::uint32_t(b), std::exp(x1));
      else a = x1, x1 = x2, f1 = f2, x2 = a + g * (d - a), f2 = bridge_pressure_of(std::uint32_t(b), std::exp(x2));
    }
    stable_volume_[b] = std::exp(0.5 * (a + d));
    stable_pressure_[b] = bridge_pressure_of(std::uint32_t(b), stable_volume_[b]);
  }
  face_bridge_.assign(nf, {-1, -1, -1});
  std::vector<std::uint32_t> count(nb + 1, 0);
  for (std::size_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t va = net_->face_vertex[f][(k + 1) % 3], vc = net_->face_vertex[f][(k + 2) % 3];
      const std::uint32_t a = net_->vertex_grain[va], c = net_->vertex_grain[vc];
      // An edge to a wall foot (radius 0; its vertex_grain is the grain whose foot it is) is no
      // grain pair: the walls are dry, so it carries no bridge.
      const std::int64_t b = net_->vradius[va] == 0 || net_->vradius[vc] == 0 ? -1 : bridge_of(a, c);
      face_bridge_[f][k] = b;
      if (b >= 0) ++count[b + 1];
    }
  bridge_face_start_.assign(nb + 1, 0);
  for (std::size_t b = 0; b < nb; ++b) bridge_face_start_[b + 1] = bridge_face_start_[b] + count[b + 1];
  bridge_face_.assign(bridge_face_start_[nb], 0);
  std::vector<std::uint32_t> fill(bridge_face_start_.begin(), bridge_face_start_.end() - 1);
  for (std::size_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k)
      if (face_bridge_[f][k] >= 0) bridge_face_[fill[face_bridge_[f][k]]++] = std::uint32_t(f);
  meniscus_memo_.assign(2 * nf, {});
  entry_memo_.assign(2 * nf, std::numeric_limits<double>::quiet_NaN());
  bridge_memo_.assign(nb, {});
  node_memo_.assign(nb, {});
  p_high_memo_.assign(nb, std::numeric_limits<double>::quiet_NaN());
  slot_bridge_start_.assign(slot_radius_.size() + 1, 0);
  for (const BridgeSite& s : sites_) ++slot_bridge_start_[s.lo + 1], ++slot_bridge_start_[s.hi + 1];
  for (std::size_t g = 0; g < slot_radius_.size(); ++g) slot_bridge_start_[g + 1] += slot_bridge_start_[g];
  slot_bridge_.assign(slot_bridge_start_.back(), 0);
  std::vector<std::uint32_t> at(slot_bridge_start_.begin(), slot_bridge_start_.end() - 1);
  for (std::uint32_t b = 0; b < nb; ++b) slot_bridge_[at[sites_[b].lo]++] = b, slot_bridge_[at[sites_[b].hi]++] = b;
  for (std::uint32_t b = 0; b < nb && !moving_; ++b)
    if (bridge_alive_[b] && bridge_owner_[b] < 0 && bridge_volume_[b] < rupture_volume_[b])
      throw InputError("a funicular bridge between grain slots " + std::to_string(sites_[b].lo) + " and " +
                       std::to_string(sites_[b].hi) + " holds less liquid than spans its gap");
  sites_ready_ = true;
}

std::int64_t FunicularLiquid::bridge_of(std::uint32_t a, std::uint32_t b) const {
  if (a > b) std::swap(a, b);
  const auto it = std::lower_bound(sites_.begin(), sites_.end(), std::make_pair(a, b),
                                   [](const BridgeSite& s, const std::pair<std::uint32_t, std::uint32_t>& k) {
                                     return std::make_pair(s.lo, s.hi) < k;
                                   });
  return it != sites_.end() && it->lo == a && it->hi == b ? std::int64_t(it - sites_.begin()) : -1;
}

double FunicularLiquid::bridge_pressure_of(std::uint32_t b, double volume) const {
  return law_->pressure(volume, sites_[b].gap, sites_[b].radius);
}

std::optional<double> FunicularLiquid::bridge_volume_at(std::uint32_t b, double pressure) const {
  if (!sites_ready_ || b >= bridge_memo_.size()) return bridge_volume_solve(b, pressure);
  // Memoised (most recent first): the result is a function of the pressure and the bridge's
  // present volume only, between two recomputations of prepare_sites.
  const std::uint64_t kp = std::bit_cast<std::uint64_t>(pressure), kv = std::bit_cast<std::uint64_t>(bridge_volume_[b]);
  std::array<BridgeMemo, kMemo>& memo = bridge_memo_[b];
  for (int i = 0; i < kMemo; ++i) {
    if (!memo[i].valid || memo[i].pressure != kp || memo[i].v0 != kv) continue;
    const BridgeMemo hit = memo[i];
    for (int j = i; j > 0; --j) memo[j] = memo[j - 1];
    memo[0] = hit;
    return hit.spans ? std::optional<double>(hit.volume) : std::nullopt;
  }
  const std::optional<double> v = bridge_volume_solve(b, pressure);
  for (int j = kMemo - 1; j > 0; --j) memo[j] = memo[j - 1];
  memo[0] = BridgeMemo{kp, kv, v ? *v : 0.0, v.has_value(), true};
  return v;
}

double FunicularLiquid::bridge_high_pressure(std::uint32_t b) const {
  const double hi0 = law_->table_volume_limit(sites_[b].radius);
  if (!sites_ready_ || b >= p_high_memo_.size()) return bridge_pressure_of(b, hi0);
  double& p = p_high_memo_[b];
  if (std::isnan(p)) p = bridge_pressure_of(b, hi0);
  return p;
}

double FunicularLiquid::bridge_node_pressure(std::uint32_t b, bool up, int k, double log_volume) const {
  const double v0 = bridge_volume_[b];
  if (!sites_ready_ || b >= node_memo_.size()) return bridge_pressure_of(b, k < 0 ? v0 : std::exp(log_volume));
  NodeMemo& m = node_memo_[b];
  const std::uint64_t key = std::bit_cast<std::uint64_t>(v0);
  if (!m.valid || m.v0 != key) m = NodeMemo{}, m.v0 = key, m.valid = true, m.p0 = bridge_pressure_of(b, v0);
  if (k < 0) return m.p0;
  std::uint8_t& n = up ? m.n_up : m.n_down;
  std::array<double, kNodes>& at = up ? m.up : m.down;
  // The nodes are visited in order (x, then x +- step, ...), each the same log V for the same v0.
  if (k < n) return at[std::size_t(k)];
  const double p = bridge_pressure_of(b, std::exp(log_volume));
  if (k == n && n < kNodes) at[std::size_t(n++)] = p;
  return p;
}

void FunicularLiquid::bridge_volume_bounds(std::uint32_t b, double pressure, double& lo, double& hi) const {
  // The steps of bridge_volume_solve up to its bracket, from the same (memoised) table values:
  // the inversion returns exp(x) with x in that bracket [a, c] (each Illinois iterate stays in
  // the bracket, which only shrinks). The factors 1 -+ 1e-15 cover exp's rounding.
  const double lo0 = stable_volume_[b], hi0 = law_->table_volume_limit(sites_[b].radius);
  if (!(lo0 < hi0) || pressure < stable_pressure_[b] || pressure == stable_pressure_[b]) {
    lo = hi = held_without_stable(lo0);  // nullopt (Eq. 7 takes the stable volume, 0 where none) or lo0
    return;
  }
  if (!(pressure == pressure)) {
    lo = hi = pressure;  // NaN: the bound decides nothing, as the exact sum would not
    return;
  }
  const double p_hi = bridge_high_pressure(b);
  if (pressure >= p_hi) {
    lo = hi = hi0;
    return;
  }
  double a = std::log(lo0), c = std::log(hi0);
  const double v0 = bridge_volume_[b];
  if (v0 > lo0 && v0 < hi0) {
    const double f0 = bridge_node_pressure(b, true, -1, 0.0) - pressure;
    if (f0 == 0) {
      lo = hi = v0;
      return;
    }
    const double step = std::log(1.25);
    double x = std::log(v0);
    for (int it = 0; it < 60; ++it) {
      const double y = f0 < 0 ? std::min(x + step, c) : std::max(x - step, a);
      const double fy = (y == c)   ? p_hi - pressure
                        : (y == a) ? stable_pressure_[b] - pressure
                                   : bridge_node_pressure(b, f0 < 0, it, y) - pressure;
      if ((fy >= 0) != (f0 >= 0) || y == a || y == c) {
        if (f0 < 0) a = x, c = y;
        else c = x, a = y;
        break;
      }
      x = y;
    }
  }
  lo = std::exp(a) * (1 - 1e-15);
  hi = std::exp(c) * (1 + 1e-15);
}

std::optional<double> FunicularLiquid::bridge_volume_solve(std::uint32_t b, double pressure) const {
  // A bridge that belongs to a cluster is held at the cluster's pressure, so only bridges with
  // dP/dV > 0 are stable: at a gap s > 0, P(V) first falls from the rupture volume to a minimum
  // and then rises (docs/FUNICULAR.md); the stable bridges are the rising branch from that
  // minimum on. Below the minimum pressure no stable bridge spans the gap (nullopt: d3).
  const double lo0 = stable_volume_[b], hi0 = law_->table_volume_limit(sites_[b].radius);
  if (!(lo0 < hi0)) return std::nullopt;
  if (pressure < stable_pressure_[b]) return std::nullopt;
  if (pressure == stable_pressure_[b]) return lo0;
  double p_hi = bridge_high_pressure(b);
  if (pressure >= p_hi) return hi0;  // clamped: the cluster holds more than the table
  // Illinois (regula falsi, halving the stale end) in log V on the rising branch, bracketed near
  // the bridge's present volume when that is on the branch (a cluster's pressure moves little
  // between solves), else over the whole branch. (The table values before the Illinois steps
  // depend on the present volume alone: memoised, bridge_node_pressure.)
  double a = std::log(lo0), c = std::log(hi0);
  double fa = stable_pressure_[b] - pressure, fc = p_hi - pressure;
  const double v0 = bridge_volume_[b];
  if (v0 > lo0 && v0 < hi0) {
    const double f0 = bridge_node_pressure(b, true, -1, 0.0) - pressure;
    if (f0 == 0) return v0;
    const double step = std::log(1.25);
    double x = std::log(v0), fx = f0;
    for (int it = 0; it < 60; ++it) {
      const double y = f0 < 0 ? std::min(x + step, c) : std::max(x - step, a);
      const double fy = (y == c) ? fc : (y == a) ? fa : bridge_node_pressure(b, f0 < 0, it, y) - pressure;
      if ((fy >= 0) != (f0 >= 0) || y == a || y == c) {
        if (f0 < 0) a = x, fa = fx, c = y, fc = fy;
        else c = x, fc = fx, a = y, fa = fy;
        break;
      }
      x = y, fx = fy;
    }
  }
  int stale = 0;
  double x = a;
  for (int it = 0; it < 100; ++it) {
    x = a - fa * (c - a) / (fc - fa);
    if (!(x > a && x < c)) x = 0.5 * (a + c);
    const double fx = bridge_pressure_of(b, std::exp(x)) - pressure;
    if (fx == 0 || c - a < 1e-14) break;
    if (fx < 0) {
      a = x, fa = fx;
      if (stale == -1) fc *= 0.5;
      stale = -1;
    } else {
      c = x, fc = fx;
      if (stale == 1) fa *= 0.5;
      stale = 1;
    }
    if (std::abs(fx) <= 1e-14 * std::abs(pressure)) break;
  }
  return std::exp(x);
}

double FunicularLiquid::filling_angle(std::uint32_t b, double volume) const {
  if (!(volume > 0)) return 0.0;
  // Cached per bridge for the volume it was last asked at (the criteria ask again and again).
  if (psi_volume_.size() != sites_.size()) psi_volume_.assign(sites_.size(), -1.0), psi_.assign(sites_.size(), 0.0);
  if (psi_volume_[b] == volume) return psi_[b];
  psi_volume_[b] = volume;
  psi_[b] = law_->filling_angle(volume, sites_[b].gap, sites_[b].radius);  // the Young-Laplace table's
  return psi_[b];
}

double FunicularLiquid::bridge_area(std::uint32_t b, double volume) const {
  const double psi = filling_angle(b, volume);
  return psi > 0 ? toroidal_bridge_area(psi, sites_[b].gap, sites_[b].radius, par_.contact_angle) : 0.0;
}

// ---------------------------------------------------------------- geometry

pores::Throat FunicularLiquid::throat(std::uint32_t f, int s) const {
  const Side& side = sides_[f][s];
  pores::Throat t;
  for (int c = 0; c < 3; ++c) t.p[c] = vertex(side.corner[c]), t.R[c] = vertex_radius(side.corner[c]);
  const Vec3 mid = (1.0 / 3.0) * (t.p[0] + t.p[1] + t.p[2]);
  if (side.fourth != kNone) {
    t.normal_into_gas = vertex(side.fourth) - mid;
  } else {  // outside: away from the cell on the other side
    // (the outside side is side 1, and side 0's corners are the face's own vertices)
    t.normal_into_gas = mid - vertex(sides_[f][1 - s].fourth);
  }
  return t;
}

// ---------------------------------------------------------------- clusters

void FunicularLiquid::collect(std::uint32_t seed, Cluster& c) {
  c.faces.clear(), c.cells.clear(), c.menisci.clear(), c.bridge_share.clear();
  ++stamp_;
  if (face_stamp_.size() != net_->faces()) face_stamp_.assign(net_->faces(), 0);
  if (cell_stamp_.size() != net_->cells()) cell_stamp_.assign(net_->cells(), 0);
  queue_.clear();
  queue_.push_back(seed);
  face_stamp_[seed] = stamp_;
  for (std::size_t q = 0; q < queue_.size(); ++q) {
    const std::uint32_t f = queue_[q];
    c.faces.push_back(f);
    for (int s = 0; s < 2; ++s) {
      const std::int64_t cell = sides_[f][s].cell;
      if (cell == pores::kNoCell || !cell_filled_[cell] || cell_stamp_[cell] == stamp_) continue;
      cell_stamp_[cell] = stamp_;
      c.cells.push_back(std::uint32_t(cell));
      for (int k = 0; k < 4; ++k) {
        const std::uint32_t g = net_->cell_face[cell][k];
        if (face_stamp_[g] != stamp_ && face_wet_[g]) face_stamp_[g] = stamp_, queue_.push_back(g);
      }
    }
    for (int k = 0; k < 3; ++k) {
      const std::int64_t b = face_bridge_[f][k];
      if (b < 0 || !bridge_alive_[b]) continue;
      for (std::uint32_t q2 = bridge_face_start_[b]; q2 < bridge_face_start_[b + 1]; ++q2) {
        const std::uint32_t g = bridge_face_[q2];
        if (face_stamp_[g] != stamp_ && face_wet_[g]) face_stamp_[g] = stamp_, queue_.push_back(g);
      }
    }
  }
  std::sort(c.faces.begin(), c.faces.end());
  std::sort(c.cells.begin(), c.cells.end());
  c.pore_volume = 0;
  for (std::uint32_t cell : c.cells) c.pore_volume += net_->pore_volume[cell] - cell_gas_[cell];
  // Menisci: each side of a wet face that is an empty cell. Bridge shares: (0.5 + epsilon)
  // once per cell in which the cluster has a meniscus touching the bridge (the
  // pentamer rule); bridges of wet faces with no such cell are submerged (counted in the pores).
  // Each living bridge of a member face is listed once (ascending), its count from the member
  // faces on its edge (face_stamp_ marks the members), without sorting every (bridge, cell) pair.
  if (bridge_stamp_.size() != sites_.size()) bridge_stamp_.assign(sites_.size(), 0);
  bridge_list_.clear();
  for (std::uint32_t f : c.faces) {
    for (int k = 0; k < 3; ++k) {
      const std::int64_t b = face_bridge_[f][k];
      if (b >= 0 && bridge_alive_[b] && bridge_stamp_[b] != stamp_) bridge_stamp_[b] = stamp_, bridge_list_.push_back(std::uint32_t(b));
    }
    for (int s = 0; s < 2; ++s) {
      // The outside of the network (an open side's hull) is taken as solid: no meniscus there.
      const std::int64_t cell = sides_[f][s].cell;
      if (cell == pores::kNoCell || cell_filled_[cell]) continue;
      c.menisci.push_back({f, std::uint8_t(s), {}});
    }
  }
  std::sort(bridge_list_.begin(), bridge_list_.end());
  for (std::uint32_t b : bridge_list_) {
    cell_list_.clear();
    for (std::uint32_t q = bridge_face_start_[b]; q < bridge_face_start_[b + 1]; ++q) {
      const std::uint32_t g = bridge_face_[q];
      if (face_stamp_[g] != stamp_) continue;
      for (int s = 0; s < 2; ++s) {
        const std::int64_t cell = sides_[g][s].cell;
        if (cell == pores::kNoCell || cell_filled_[cell]) continue;
        if (std::find(cell_list_.begin(), cell_list_.end(), cell) == cell_list_.end()) cell_list_.push_back(cell);
      }
    }
    c.bridge_share.push_back({b, std::uint32_t(cell_list_.size())});
  }
}

double FunicularLiquid::menisci_volume_at(Cluster& c, double r, bool place) const {
  double v = c.pore_volume;
  const bool memo = sites_ready_ && meniscus_memo_.size() == 2 * net_->faces();
  const std::uint64_t kr = std::bit_cast<std::uint64_t>(r);
  for (MeniscusSite& m : c.menisci) {
    if (m.closed) continue;
    std::array<MeniscusMemo, kMemo>* slot = memo ? &meniscus_memo_[2 * std::size_t(m.face) + m.side] : nullptr;
    if (slot && !place) {  // memoised (most recent first): a function of the radius alone
      int i = 0;
      while (i < kMemo && !((*slot)[i].valid && (*slot)[i].r == kr)) ++i;
      if (i < kMemo) {
        const MeniscusMemo hit = (*slot)[i];
        for (int j = i; j > 0; --j) (*slot)[j] = (*slot)[j - 1];
        (*slot)[0] = hit;
        if (hit.exists) v += hit.volume;
        continue;
      }
    }
    const pores::Meniscus g = pores::place_meniscus(throat(m.face, m.side), r, par_.contact_angle);
    if (g.exists) v += g.volume;
    if (place) m.geometry = g;
    if (slot) {
      for (int j = kMemo - 1; j > 0; --j) (*slot)[j] = (*slot)[j - 1];
      (*slot)[0] = MeniscusMemo{kr, g.volume, g.exists, true};
    }
  }
  return v;
}

double FunicularLiquid::cluster_volume_at(Cluster& c, double r, bool place) const {
  double v = menisci_volume_at(c, r, place);
  const double P = pores::laplace_pressure(par_.surface_tension, r);
  for (const auto& [b, n] : c.bridge_share) {
    if (n == 0) continue;
    const std::optional<double> vb = bridge_volume_at(b, P);
    const double vol = vb ? *vb : held_without_stable(stable_volume_[b]);  // (d3 ruptures it next)
    v += (0.5 + par_.epsilon) * n * vol;
  }
  return v;
}

double FunicularLiquid::cluster_volume_below(Cluster& c, double r) const {
  double v = menisci_volume_at(c, r, false);
  const double P = pores::laplace_pressure(par_.surface_tension, r);
  for (const auto& [b, n] : c.bridge_share) {
    if (n == 0) continue;
    double lo = 0, hi = 0;
    bridge_volume_bounds(b, P, lo, hi);
    v += (0.5 + par_.epsilon) * n * lo;
  }
  return v;
}

void FunicularLiquid::bracket(Cluster& c) const {
  c.entry = 0;
  c.limiting = 0;
  for (std::size_t k = 0; k < c.menisci.size(); ++k) {
    MeniscusSite& m = c.menisci[k];
    // A throat of one grain and a dry wall (two or three wall feet among its corners) holds no
    // meniscus: the three-sphere meniscus has no meaning there (entry radii of 5-20 R, cylinder
    // volumes of -1e3 R^3 at them, which let a cluster of almost no liquid fill every pore of a
    // closed wall box), and the walls are dry. Closed, as the hull of an open side is.
    int feet = 0;
    for (int k = 0; k < 3; ++k) feet += net_->vradius[net_->face_vertex[m.face][k]] == 0;
    const double e = feet >= 2 ? std::numeric_limits<double>::infinity() : entry_of(m.face, m.side);
    m.closed = !std::isfinite(e);
    if (!m.closed && e > c.entry) c.entry = e, c.limiting = k;
  }
}

double FunicularLiquid::entry_of(std::uint32_t face, int side) const {
  // A function of the throat's geometry alone (fixed between two recomputations of prepare_sites).
  if (!sites_ready_ || entry_memo_.size() != 2 * net_->faces()) return pores::entry_radius(throat(face, side), par_.contact_angle);
  double& e = entry_memo_[2 * std::size_t(face) + side];
  if (std::isnan(e)) e = pores::entry_radius(throat(face, side), par_.contact_angle);
  return e;
}

void FunicularLiquid::place(Cluster& c, double r) {
  c.radius = r;
  c.pressure = std::isfinite(r) ? pores::laplace_pressure(par_.surface_tension, r) : 0.0;
  if (std::isfinite(r)) cluster_volume_at(c, r, true);
}

void FunicularLiquid::hold_bridges(const Cluster& c) {
  // The bridges of an installed cluster at its pressure (never for a tentative one: a free
  // bridge's volume is its state until the cluster that takes it is installed).
  if (!std::isfinite(c.radius)) return;
  for (const auto& bs : c.bridge_share) {
    const std::optional<double> vb = bridge_volume_at(bs.first, c.pressure);
    bridge_volume_[bs.first] = vb ? *vb : held_without_stable(stable_volume_[bs.first]);
  }
}

void FunicularLiquid::solve(Cluster& c) {
  ++report_.solves;
  bracket(c);
  bool any = false;
  for (const MeniscusSite& m : c.menisci) any = any || !m.closed;
  c.feasible = true;
  if (!any) {  // saturated and closed: no interface fixes a pressure
    place(c, std::numeric_limits<double>::infinity());
    return;
  }
  const double target = c.volume;
  double a = c.entry * (1 + 1e-12);
  double va = cluster_volume_at(c, a, false);
  if (target < va) {  // it cannot hold every meniscus: d1 or d2 drains the limiting one
    c.feasible = false;
    place(c, a);
    return;
  }
  double rmax = 0;
  for (std::uint32_t f : c.faces)
    for (int k = 0; k < 3; ++k) rmax = std::max(rmax, vertex_radius(net_->face_vertex[f][k]));
  // Bracket from the previous radius where there is one (a re-solve after a small change).
  if (c.radius > a && std::isfinite(c.radius)) {
    const double r0 = c.radius, v0 = cluster_volume_at(c, r0, false);
    if (v0 >= target) {
      double lo = std::max(a, r0 / 1.05);
      double vlo = lo == a ? va : cluster_volume_at(c, lo, false);
      for (int it = 0; it < 60 && vlo > target && lo > a; ++it) {
        lo = std::max(a, lo / 1.05);
        vlo = lo == a ? va : cluster_volume_at(c, lo, false);
      }
      if (vlo <= target) a = lo, va = vlo;
    } else {
      a = r0, va = v0;
    }
  }
  double b = a * 1.05, vb = cluster_volume_at(c, b, false);
  while (vb < target) {
    if (b > 1e3 * rmax) {  // more liquid than the bracket holds: it stays at the flattest menisci
      ++report_.overfull;
      place(c, b);
      return;
    }
    a = b, va = vb;
    b *= 1.25;
    vb = cluster_volume_at(c, b, false);
  }
  // Illinois (regula falsi with halving of the stale end), bracketed.
  int stale = 0;
  double r = b;
  for (int it = 0; it < 200; ++it) {
    r = a + (b - a) * (target - va) / (vb - va);
    if (!(r > a && r < b)) r = 0.5 * (a + b);
    const double v = cluster_volume_at(c, r, false);
    if (std::abs(v - target) <= kVolumeTolerance * target || b - a <= 1e-15 * b) break;
    if (v < target) {
      a = r, va = v;
      if (stale == -1) vb = target + 0.5 * (vb - target);
      stale = -1;
    } else {
      b = r, vb = v;
      if (stale == 1) va = target + 0.5 * (va - target);
      stale = 1;
    }
  }
  place(c, r);
}

std::int32_t FunicularLiquid::install(Cluster&& c) {
  std::int32_t k = 0;
  while (k < std::int32_t(clusters_.size()) && clusters_[k].alive) ++k;
  if (k == std::int32_t(clusters_.size())) clusters_.emplace_back();
  c.alive = true;
  clusters_[k] = std::move(c);
  Cluster& in = clusters_[k];
  for (std::uint32_t f : in.faces) face_owner_[f] = k, face_meniscus_[f] = {MeniscusRef{}, MeniscusRef{}};
  for (std::uint32_t cell : in.cells) cell_owner_[cell] = k;
  for (const auto& bs : in.bridge_share) bridge_owner_[bs.first] = k;
  for (std::uint32_t q = 0; q < in.menisci.size(); ++q) face_meniscus_[in.menisci[q].face][in.menisci[q].side] = {k, q};
  return k;
}

void FunicularLiquid::drop(std::int32_t k) {
  Cluster& c = clusters_[k];
  for (std::uint32_t f : c.faces)
    if (face_owner_[f] == k) face_owner_[f] = -1, face_meniscus_[f] = {MeniscusRef{}, MeniscusRef{}};
  for (std::uint32_t cell : c.cells)
    if (cell_owner_[cell] == k) cell_owner_[cell] = -1;
  for (const auto& bs : c.bridge_share)
    if (bridge_owner_[bs.first] == k) bridge_owner_[bs.first] = -1;
  c = Cluster{};
}

double FunicularLiquid::absorbed_volume(const Cluster& c, std::vector<std::int32_t>& old) const {
  // The liquid of the bodies the new component takes over: old clusters of its members and the
  // free bridges on its faces.
  old.clear();
  double v = 0;
  for (std::uint32_t f : c.faces)
    if (face_owner_[f] >= 0) old.push_back(face_owner_[f]);
  for (std::uint32_t cell : c.cells)
    if (cell_owner_[cell] >= 0) old.push_back(cell_owner_[cell]);
  for (const auto& bs : c.bridge_share) {
    if (bridge_owner_[bs.first] >= 0) old.push_back(bridge_owner_[bs.first]);
    else v += bridge_volume_[bs.first];
  }
  std::sort(old.begin(), old.end());
  old.erase(std::unique(old.begin(), old.end()), old.end());
  for (std::int32_t k : old) v += clusters_[k].volume;
  return v;
}

bool FunicularLiquid::try_merge(std::uint32_t seed, std::uint32_t new_face, bool check_new_face) {
  // A fresh cluster in the scratch one, whose lists keep their capacity from the last candidate
  // (a large cluster's menisci are thousands of sites).
  Cluster& c = trial_;
  {
    Cluster blank;
    blank.faces.swap(c.faces), blank.cells.swap(c.cells), blank.menisci.swap(c.menisci), blank.bridge_share.swap(c.bridge_share);
    c = std::move(blank);
  }
  collect(seed, c);
  std::vector<std::int32_t>& old = trial_old_;
  c.volume = absorbed_volume(c, old);
  // Quick refusal (most candidates): V_c(r) rises with r, so the merge holds only if the liquid
  // reaches V_c at the smallest radius where every meniscus exists and the new throat's menisci
  // pass d1 (their axis height rises with r: bisection on the geometry alone).
  bracket(c);
  double need = c.entry * (1 + 1e-12);
  if (check_new_face)
    for (const MeniscusSite& m : c.menisci) {
      if (m.face != new_face || m.closed) continue;
      const pores::Throat t = throat(m.face, m.side);
      const double h_min = par_.drainage_lambda * pores::throat_reference_radius(t);
      auto thin = [&](double r) {
        const pores::Meniscus g = pores::place_meniscus(t, r, par_.contact_angle);
        return !g.exists || g.height_axis < h_min;
      };
      double lo = need, hi = 2 * need;
      for (int it = 0; it < 60 && thin(hi); ++it) lo = hi, hi *= 2;
      if (!thin(need)) continue;
      for (int it = 0; it < 60 && hi - lo > 1e-12 * hi; ++it) {
        const double mid = 0.5 * (lo + hi);
        (thin(mid) ? lo : hi) = mid;
      }
      need = std::max(need, hi);
    }
  bool any = false;
  for (const MeniscusSite& m : c.menisci) any = any || !m.closed;
  // (The lower bound decides most refusals without inverting every bridge's P(V).)
  if (any && (c.volume < cluster_volume_below(c, need) || c.volume < cluster_volume_at(c, need, false))) return false;
  solve(c);
  if (!c.feasible) return false;
  if (check_new_face)
    for (const MeniscusSite& m : c.menisci)
      if (m.face == new_face && !m.closed &&
          (!m.geometry.exists ||
           pores::drainage_d1_thin_meniscus(throat(m.face, m.side), m.geometry, par_.drainage_lambda).fires))
        return false;
  for (std::int32_t k : old) drop(k);
  hold_bridges(clusters_[install(std::move(c))]);
  return true;
}

bool FunicularLiquid::try_wet_face(std::uint32_t f) {
  face_wet_[f] = 1;
  if (try_merge(f, f, true)) return true;
  face_wet_[f] = 0;
  return false;
}

double FunicularLiquid::bubble_volume(std::uint32_t cell) const {
  // The gas left in a cell whose four faces carry menisci: its free volume minus the liquid of
  // the four menisci's cylinders and their bridges' shares in it.
  double liquid = 0;
  std::vector<std::int64_t> seen;
  for (int k = 0; k < 4; ++k) {
    const std::uint32_t f = net_->cell_face[cell][k];
    const int s = sides_[f][0].cell == std::int64_t(cell) ? 0 : 1;
    const MeniscusRef& ref = face_meniscus_[f][s];
    if (ref.cluster < 0) continue;
    const MeniscusSite& m = clusters_[ref.cluster].menisci[ref.index];
    if (m.geometry.exists) liquid += m.geometry.volume;
    for (int e = 0; e < 3; ++e) {
      const std::int64_t b = face_bridge_[f][e];
      if (b >= 0 && bridge_alive_[b] && std::find(seen.begin(), seen.end(), b) == seen.end()) {
        seen.push_back(b);
        liquid += (0.5 + par_.epsilon) * bridge_volume_[b];
      }
    }
  }
  return std::max(net_->pore_volume[cell] - liquid, 0.0);
}

bool FunicularLiquid::try_fill_cell(std::uint32_t cell) {
  std::array<std::uint8_t, 4> was{};
  bool all_wet = true;
  for (int k = 0; k < 4; ++k) {
    was[k] = face_wet_[net_->cell_face[cell][k]];
    all_wet = all_wet && was[k];
  }
  const double gas = all_wet ? bubble_volume(cell) : 0.0;  // four menisci: the gas is trapped (i3)
  cell_filled_[cell] = 1;
  cell_gas_[cell] = gas;
  for (int k = 0; k < 4; ++k) face_wet_[net_->cell_face[cell][k]] = 1;
  if (try_merge(net_->cell_face[cell][0], kNone, false)) return true;
  cell_filled_[cell] = 0;
  cell_gas_[cell] = 0;
  for (int k = 0; k < 4; ++k) face_wet_[net_->cell_face[cell][k]] = was[k];
  return false;
}

void FunicularLiquid::split(std::int32_t k) {
  // The structure of cluster k has lost members (a throat or pore drained, a bridge ruptured):
  // its remaining members form components (clusters and free bridges), which share its liquid
  // at one pressure, as they were one body just before.
  const double total = clusters_[k].volume;
  std::vector<std::uint32_t> faces = clusters_[k].faces;
  std::vector<std::uint32_t> bridges;
  for (const auto& bs : clusters_[k].bridge_share)
    if (bridge_alive_[bs.first]) bridges.push_back(bs.first);
  std::vector<std::uint32_t> grains;
  for (std::uint32_t f : faces)
    for (int c = 0; c < 3; ++c) grains.push_back(net_->vertex_grain[net_->face_vertex[f][c]]);
  drop(k);
  std::vector<Cluster> parts;
  for (std::uint32_t f : faces) {
    if (!face_wet_[f] || face_owner_[f] == -2) continue;
    Cluster c;
    collect(f, c);
    for (std::uint32_t g : c.faces) face_owner_[g] = -2;  // taken by this part
    parts.push_back(std::move(c));
  }
  for (Cluster& c : parts) {
    for (std::uint32_t g : c.faces) face_owner_[g] = -1;
    bracket(c);
  }
  std::vector<std::uint32_t> free_bridges;
  for (std::uint32_t b : bridges) {
    bool in_part = false;
    for (const Cluster& c : parts)
      for (const auto& bs : c.bridge_share) in_part = in_part || bs.first == b;
    if (!in_part) free_bridges.push_back(b);
  }
  if (parts.empty() && free_bridges.empty()) {  // nothing left to hold it: into the grains' films
    std::sort(grains.begin(), grains.end());
    grains.erase(std::unique(grains.begin(), grains.end()), grains.end());
    for (std::size_t q = 0; q < grains.size(); ++q) film_[grains[q]] += total / double(grains.size());
    return;
  }
  // One pressure P = -2 gamma / r for all parts: sum_k V_k(r) = total (each part held at its
  // entry radius at least, each bridge at its marginal volume at least).
  auto part_volume = [&](Cluster& c, double r) {
    bool any = false;
    for (const MeniscusSite& m : c.menisci) any = any || !m.closed;
    // (Eq. 6-7 can be negative for a small filled pore whose menisci bulge into it at their
    // entry radius: such a part takes no liquid and is dissolved below.)
    if (!any) return std::max(c.pore_volume, 0.0);
    return std::max(cluster_volume_at(c, std::max(r, c.entry * (1 + 1e-12)), false), 0.0);
  };
  auto bridge_part = [&](std::uint32_t b, double r) {
    const std::optional<double> v = bridge_volume_at(b, pores::laplace_pressure(par_.surface_tension, r));
    return v ? *v : held_without_stable(stable_volume_[b]);
  };
  auto sum = [&](double r) {
    double v = 0;
    for (Cluster& c : parts) v += part_volume(c, r);
    for (std::uint32_t b : free_bridges) v += bridge_part(b, r);
    return v;
  };
  double rmax = 0;
  for (std::uint32_t g : grains) rmax = std::max(rmax, slot_radius_[g]);
  double rlo = 1e-6 * rmax;
  double rhi = 1e3 * rmax;
  double r = rhi;
  if (sum(rlo) >= total) {
    r = rlo;
  } else if (sum(rhi) > total) {
    for (int it = 0; it < 200 && rhi - rlo > 1e-15 * rhi; ++it) {
      const double mid = std::sqrt(rlo * rhi);
      (sum(mid) < total ? rlo : rhi) = mid;
    }
    r = rhi;
  }
  // Hand out; the largest recipient takes the remainder, so that the sum is exact.
  std::vector<double> share;
  for (Cluster& c : parts) share.push_back(part_volume(c, r));
  for (std::uint32_t b : free_bridges) share.push_back(bridge_part(b, r));
  double given = 0;
  std::size_t largest = 0;
  for (std::size_t q = 0; q < share.size(); ++q) {
    if (share[q] > share[largest]) largest = q;
    given += share[q];
  }
  const double scale = given > 0 ? total / given : 0.0;  // exact match where the bracket ran out
  double rest = total;
  for (std::size_t q = 0; q < share.size(); ++q)
    if (q != largest) share[q] *= scale, rest -= share[q];
  share[largest] = rest;
  for (std::size_t q = 0; q < parts.size(); ++q) {
    if (!(share[q] > 0)) {
      // A part that holds no liquid at the common pressure cannot keep its shape (the cylinder
      // approximation's artefact above): its throats dry, its pores empty, its bridges (which it
      // held at no volume) rupture. Nothing is lost: it had no liquid.
      for (std::uint32_t f : parts[q].faces) face_wet_[f] = 0;
      for (std::uint32_t cell : parts[q].cells) cell_filled_[cell] = 0, cell_gas_[cell] = 0;
      for (const auto& bs : parts[q].bridge_share) bridge_alive_[bs.first] = 0, bridge_volume_[bs.first] = 0;
      ++report_.dissolved;
      continue;
    }
    parts[q].volume = share[q];
    const std::int32_t kk = install(std::move(parts[q]));
    solve(clusters_[kk]);
    hold_bridges(clusters_[kk]);
  }
  for (std::size_t q = 0; q < free_bridges.size(); ++q) {
    const std::uint32_t b = free_bridges[q];
    bridge_owner_[b] = -1;
    bridge_volume_[b] = 0;
    add_to_body(-1 - std::int64_t(b), share[parts.size() + q]);
  }
}

// ---------------------------------------------------------------- criteria

std::uint64_t FunicularLiquid::i1_trimer_formation() {
  // Two bridges of grain i touch when their wetted caps meet: psi_ij + psi_ik >= the angle jik
  // at grain i (the chapter's 0.5 (beta_ij + beta_ik) > 2 alpha_jk with beta the full opening
  // angles 2 psi and alpha_jk half the angle jik; docs/FUNICULAR.md).
  std::uint64_t fired = 0;
  for (std::uint32_t f = 0; f < net_->faces(); ++f) {
    if (face_wet_[f] || deferred_face_[f]) continue;
    for (int m = 0; m < 3; ++m) {
      const std::int64_t b1 = face_bridge_[f][(m + 1) % 3], b2 = face_bridge_[f][(m + 2) % 3];
      if (b1 < 0 || b2 < 0 || !bridge_alive_[b1] || !bridge_alive_[b2]) continue;
      const Vec3 pi = vertex(net_->face_vertex[f][m]);
      const double angle = angle_between(vertex(net_->face_vertex[f][(m + 1) % 3]) - pi,
                                         vertex(net_->face_vertex[f][(m + 2) % 3]) - pi);
      if (filling_angle(b1, bridge_volume_[b1]) + filling_angle(b2, bridge_volume_[b2]) < angle) continue;
      if (try_wet_face(f)) ++fired;
      else deferred_face_[f] = 1, ++report_.deferred;
      break;
    }
  }
  return fired;
}

template <class Test>
std::uint64_t FunicularLiquid::fill_where(Test&& test) {
  // Scans every meniscus that faces an empty cell; where test(cluster, meniscus) fires, fills it.
  std::uint64_t fired = 0;
  for (std::uint32_t cell = 0; cell < net_->cells(); ++cell) {
    if (cell_filled_[cell] || deferred_cell_[cell]) continue;
    bool fire = false;
    for (int k = 0; k < 4 && !fire; ++k) {
      const std::uint32_t f = net_->cell_face[cell][k];
      if (!face_wet_[f]) continue;
      const int s = sides_[f][0].cell == std::int64_t(cell) ? 0 : 1;
      const MeniscusRef& ref = face_meniscus_[f][s];
      if (ref.cluster < 0) continue;
      const MeniscusSite& m = clusters_[ref.cluster].menisci[ref.index];
      if (m.closed || !m.geometry.exists) continue;
      fire = test(cell, ref.cluster, m);
    }
    if (!fire) continue;
    if (try_fill_cell(cell)) ++fired;
    else deferred_cell_[cell] = 1, ++report_.deferred;
  }
  return fired;
}

std::uint64_t FunicularLiquid::i2_melrose() {
  return fill_where([&](std::uint32_t cell, std::int32_t k, const MeniscusSite& m) {
    const Side& side = sides_[m.face][m.side];
    const std::uint32_t l = side.fourth;
    const std::uint32_t gl = net_->vertex_grain[l];
    if (net_->vradius[l] == 0) return false;  // a wall foot: no bridge to it (dry walls)
    const pores::Throat t = throat(m.face, m.side);
    for (int i = 0; i < 3; ++i) {
      if (net_->vradius[side.corner[i]] == 0) continue;
      const std::int64_t b = bridge_of(net_->vertex_grain[side.corner[i]], gl);
      if (b < 0 || !bridge_alive_[b] || bridge_owner_[b] == k) continue;
      const double beta = 2 * filling_angle(std::uint32_t(b), bridge_volume_[b]);
      if (pores::imbibition_i2_melrose(t, m.geometry, i, vertex(l), beta).fires) return true;
    }
    (void)cell;
    return false;
  });
}

std::uint64_t FunicularLiquid::i3_menisci_touch() {
  return fill_where([&](std::uint32_t cell, std::int32_t, const MeniscusSite& first) {
    pores::PoreBody body;
    for (int q = 0; q < 4; ++q) body.p[q] = vertex(net_->cell_vertex[cell][q]), body.R[q] = vertex_radius(net_->cell_vertex[cell][q]);
    for (int k = 0; k < 4; ++k) {
      const std::uint32_t g = net_->cell_face[cell][k];
      if (g == first.face || !face_wet_[g]) continue;
      const int s = sides_[g][0].cell == std::int64_t(cell) ? 0 : 1;
      const MeniscusRef& ref = face_meniscus_[g][s];
      if (ref.cluster < 0) continue;
      const MeniscusSite& second = clusters_[ref.cluster].menisci[ref.index];
      if (second.closed || !second.geometry.exists) continue;
      if (pores::imbibition_i3_menisci_touch(body, first.geometry, second.geometry)) return true;
    }
    return false;
  });
}

std::uint64_t FunicularLiquid::i4_grain_touch() {
  return fill_where([&](std::uint32_t, std::int32_t, const MeniscusSite& m) {
    const std::uint32_t l = sides_[m.face][m.side].fourth;
    return pores::imbibition_i4_grain_touch(m.geometry, vertex(l), vertex_radius(l), par_.contact_angle).fires;
  });
}

std::uint64_t FunicularLiquid::d1_throat_drainage() {
  // A liquid throat (wet, no filled cell on either side) drains when a meniscus is thinner than
  // lambda R at its axis (or the cluster cannot hold it at all).
  std::uint64_t fired = 0;
  for (std::int32_t k = 0; k < std::int32_t(clusters_.size()); ++k) {
    if (!clusters_[k].alive) continue;
    const Cluster& c = clusters_[k];
    std::int64_t drain = -1;
    for (std::size_t q = 0; q < c.menisci.size() && drain < 0; ++q) {
      const MeniscusSite& m = c.menisci[q];
      const std::int64_t other = sides_[m.face][1 - m.side].cell;
      if (other != pores::kNoCell && cell_filled_[other]) continue;  // a pore's meniscus: d2
      if (m.closed) continue;
      const bool thin = (!c.feasible && c.limiting == q) || !m.geometry.exists ||
                        pores::drainage_d1_thin_meniscus(throat(m.face, m.side), m.geometry, par_.drainage_lambda).fires;
      if (thin) drain = m.face;
    }
    if (drain < 0) continue;
    face_wet_[drain] = 0;
    split(k);
    ++fired;
  }
  return fired;
}

std::uint64_t FunicularLiquid::d2_pore_drainage() {
  // A filled pore drains when the cluster's pressure falls below what one of its menisci on a
  // neighbouring cell withstands (the meniscus centre reaches the throat plane, h < 0).
  std::uint64_t fired = 0;
  for (std::int32_t k = 0; k < std::int32_t(clusters_.size()); ++k) {
    if (!clusters_[k].alive || clusters_[k].feasible) continue;
    const Cluster& c = clusters_[k];
    const MeniscusSite& m = c.menisci[c.limiting];
    const std::int64_t pore = sides_[m.face][1 - m.side].cell;
    if (pore == pores::kNoCell || !cell_filled_[pore]) continue;  // a liquid throat: d1
    cell_filled_[pore] = 0;
    cell_gas_[pore] = 0;
    split(k);
    ++fired;
  }
  return fired;
}

std::uint64_t FunicularLiquid::d3_bridge_rupture() {
  // Eq. 5: a bridge ruptures where its gap exceeds its rupture distance, i.e. it holds less than
  // the smallest bridge that spans the gap (only where grains do not touch).
  std::uint64_t fired = 0;
  for (std::uint32_t b = 0; b < sites_.size(); ++b) {
    if (!bridge_alive_[b] || !(sites_[b].gap > 0)) continue;
    const std::int32_t k = bridge_owner_[b];
    if (k < 0) {
      if (bridge_volume_[b] >= rupture_volume_[b]) continue;
      const double v = bridge_volume_[b];
      bridge_alive_[b] = 0;
      bridge_volume_[b] = 0;
      const double vi = share_of_first(v, slot_radius_[sites_[b].lo], slot_radius_[sites_[b].hi]);
      give_to_grain_bodies(sites_[b].lo, vi);
      give_to_grain_bodies(sites_[b].hi, v - vi);
      ++fired;
      continue;
    }
    const Cluster& c = clusters_[k];
    std::uint32_t n = 0;
    for (const auto& bs : c.bridge_share)
      if (bs.first == b) n = bs.second;
    if (n == 0 || bridge_volume_at(b, c.pressure)) continue;
    bridge_alive_[b] = 0;
    bridge_volume_[b] = 0;
    split(k);
    ++fired;
  }
  return fired;
}

// ---------------------------------------------------------------- bodies on grains

void FunicularLiquid::grain_bodies(std::uint32_t slot, std::vector<std::int64_t>& bodies) const {
  // Body codes: cluster k -> k, free bridge b -> -1 - b.
  bodies.clear();
  for (std::uint32_t q = slot_bridge_start_[slot]; q < slot_bridge_start_[slot + 1]; ++q) {
    const std::uint32_t b = slot_bridge_[q];
    if (!bridge_alive_[b]) continue;
    bodies.push_back(bridge_owner_[b] >= 0 ? std::int64_t(bridge_owner_[b]) : -1 - std::int64_t(b));
  }
  std::sort(bodies.begin(), bodies.end());
  bodies.erase(std::unique(bodies.begin(), bodies.end()), bodies.end());
}

void FunicularLiquid::give_to_grain_bodies(std::uint32_t slot, double volume) {
  // Equal shares to the bodies on the grain (the pendular model's "equal" rule); a grain
  // without one keeps the liquid in its film.
  std::vector<std::int64_t> bodies;
  grain_bodies(slot, bodies);
  if (bodies.empty()) {
    film_[slot] += volume;
    return;
  }
  const double each = volume / double(bodies.size());
  double rest = volume;
  for (std::size_t q = 0; q < bodies.size(); ++q) {
    const double v = q + 1 == bodies.size() ? rest : each;
    rest -= v;
    add_to_body(bodies[q], v);
  }
}

void FunicularLiquid::add_to_body(std::int64_t body, double v) {
  if (body >= 0) {
    clusters_[body].volume += v;
    dirty_.push_back(std::int32_t(body));
    return;
  }
  // A free bridge holds at most the table's largest volume; the excess goes to its grains' films
  // (in proportion to their surfaces), where it waits for another body on the grain.
  const std::uint32_t b = std::uint32_t(-1 - body);
  const double vmax = law_->table_volume_limit(sites_[b].radius);
  const double after = bridge_volume_[b] + v;
  if (after <= vmax) {
    bridge_volume_[b] = after;
    return;
  }
  const double excess = after - vmax;
  const double vi = share_of_first(excess, slot_radius_[sites_[b].lo], slot_radius_[sites_[b].hi]);
  film_[sites_[b].lo] += vi;
  film_[sites_[b].hi] += excess - vi;
  bridge_volume_[b] = vmax;
}

double FunicularLiquid::body_pressure(std::int64_t body) const {
  if (body >= 0) return clusters_[body].pressure;
  const std::uint32_t b = std::uint32_t(-1 - body);
  return bridge_pressure_of(b, bridge_volume_[b]);
}

double FunicularLiquid::body_volume(std::int64_t body) const {
  return body >= 0 ? clusters_[body].volume : bridge_volume_[-1 - body];
}

void FunicularLiquid::resolve_dirty() {
  std::sort(dirty_.begin(), dirty_.end());
  dirty_.erase(std::unique(dirty_.begin(), dirty_.end()), dirty_.end());
  for (std::int32_t k : dirty_)
    if (clusters_[k].alive) solve(clusters_[k]), hold_bridges(clusters_[k]);
  dirty_.clear();
}

// ---------------------------------------------------------------- evolution

void FunicularLiquid::relax() {
  prepare_sites();
  ++report_.relaxations;
  deferred_face_.assign(net_->faces(), 0);
  deferred_cell_.assign(net_->cells(), 0);
  // Film liquid (from ruptures without a neighbour body) joins the grain's bodies once it has one.
  for (std::uint32_t g = 0; g < film_.size(); ++g) {
    if (!(film_[g] > 0)) continue;
    std::vector<std::int64_t> bodies;
    grain_bodies(g, bodies);
    if (bodies.empty()) continue;
    const double v = film_[g];
    film_[g] = 0;
    give_to_grain_bodies(g, v);
  }
  resolve_dirty();
  std::uint64_t events = 0;
  for (;;) {
    std::uint64_t n = 0;
    for (int c = 0; c < kCriteria && n == 0; ++c) {
      switch (c) {
        case kI1: n = i1_trimer_formation(); break;
        case kI2: n = i2_melrose(); break;
        case kI3: n = i3_menisci_touch(); break;
        case kI4: n = i4_grain_touch(); break;
        case kD1: n = d1_throat_drainage(); break;
        case kD2: n = d2_pore_drainage(); break;
        case kD3: n = d3_bridge_rupture(); break;
      }
      report_.fired[c] += n;
    }
    resolve_dirty();
    if (n == 0) break;
    events += n;
    if (events > par_.max_events)
      throw RuntimeFailure("funicular model: " + std::to_string(events) +
                           " criteria fired in one relaxation without reaching a stable state (liquid.max_events)");
  }
  canonicalize();
}

void FunicularLiquid::canonicalize() {
  // Cluster slots in canonical order, so that the state (and every later loop over clusters)
  // is the same after a restart, which installs the clusters in that order.
  const std::vector<std::int32_t> canon = canonical_order();
  std::size_t n = 0;
  for (std::int32_t k : canon) n += k >= 0;
  std::vector<Cluster> out(n);
  for (std::size_t k = 0; k < clusters_.size(); ++k)
    if (canon[k] >= 0) out[canon[k]] = std::move(clusters_[k]);
  clusters_ = std::move(out);
  std::fill(face_owner_.begin(), face_owner_.end(), -1);
  std::fill(cell_owner_.begin(), cell_owner_.end(), -1);
  std::fill(bridge_owner_.begin(), bridge_owner_.end(), -1);
  std::fill(face_meniscus_.begin(), face_meniscus_.end(), std::array<MeniscusRef, 2>{});
  for (std::int32_t k = 0; k < std::int32_t(clusters_.size()); ++k) {
    const Cluster& c = clusters_[k];
    for (std::uint32_t f : c.faces) face_owner_[f] = k;
    for (std::uint32_t cell : c.cells) cell_owner_[cell] = k;
    for (const auto& bs : c.bridge_share) bridge_owner_[bs.first] = k;
    for (std::uint32_t q = 0; q < c.menisci.size(); ++q) face_meniscus_[c.menisci[q].face][c.menisci[q].side] = {k, q};
  }
}

void FunicularLiquid::film_flux(double dt) {
  prepare_sites();
  if (!(par_.film_conductance > 0)) return;
  // Eq. 8 per grain: dV_i/dt = omega (R^4 / gamma) sum_j (P_j - P_i) over the bodies j that share
  // the grain (R^4 / gamma turns the chapter's dimensionless rate into volume per time). Each
  // pair's exchange is capped at half of what would equalise the two pressures alone, divided
  // by the larger number of partners, so the explicit step cannot overshoot.
  // Scratch arrays kept between steps (FilmFluxScratch): no allocation once they have grown.
  FilmFluxScratch& w = film_scratch_;
  auto& pairs = w.pairs;
  auto& pair_rate = w.pair_rate;
  auto& bodies = w.bodies;
  pairs.clear(), pair_rate.clear();
  for (std::uint32_t g = 0; g < slot_radius_.size(); ++g) {
    grain_bodies(g, bodies);
    const double R = slot_radius_[g];
    for (std::size_t a = 0; a < bodies.size(); ++a)
      for (std::size_t b = a + 1; b < bodies.size(); ++b) {
        pairs.push_back({bodies[a], bodies[b]});
        pair_rate.push_back(par_.film_conductance * R * R * R * R / par_.surface_tension);
      }
  }
  if (pairs.empty()) return;
  // Merge repeated pairs (bodies sharing several grains).
  auto& order = w.order;
  order.resize(pairs.size());
  for (std::size_t q = 0; q < order.size(); ++q) order[q] = q;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return pairs[a] < pairs[b]; });
  auto& up = w.up;
  auto& rate = w.rate;
  up.clear(), rate.clear();
  for (std::size_t q : order) {
    if (!up.empty() && up.back() == pairs[q]) rate.back() += pair_rate[q];
    else up.push_back(pairs[q]), rate.push_back(pair_rate[q]);
  }
  // Pressures, compliances dV/dP, partner counts.
  auto& keys = w.keys;
  keys.clear();
  for (const auto& pr : up) keys.push_back(pr.first), keys.push_back(pr.second);
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  auto index = [&](std::int64_t key) { return std::size_t(std::lower_bound(keys.begin(), keys.end(), key) - keys.begin()); };
  auto &P = w.P, &C = w.C, &dV = w.dV;
  P.assign(keys.size(), 0.0), C.assign(keys.size(), 0.0), dV.assign(keys.size(), 0.0);
  auto& deg = w.deg;
  deg.assign(keys.size(), 0);
  for (std::size_t q = 0; q < keys.size(); ++q) {
    const std::int64_t key = keys[q];
    P[q] = body_pressure(key);
    if (key < 0) {  // one-sided at the table's largest volume
      const std::uint32_t b = std::uint32_t(-1 - key);
      const double v = bridge_volume_[b], vmax = law_->table_volume_limit(sites_[b].radius);
      const double hi = std::min(v * (1 + 1e-4), vmax), lo = v * (1 - 1e-4);
      const double slope = (bridge_pressure_of(b, hi) - bridge_pressure_of(b, lo)) / (hi - lo);
      C[q] = 1.0 / slope;
    } else {
      Cluster& c = clusters_[key];
      if (!std::isfinite(c.radius) || !c.feasible) {
        C[q] = 0;  // no interface (or held at its entry radius): it takes no film flux
      } else {
        const double r1 = c.radius * (1 + 1e-6);
        const double dv = cluster_volume_at(c, r1, false) - cluster_volume_at(c, c.radius, false);
        const double dp = pores::laplace_pressure(par_.surface_tension, r1) - c.pressure;
        C[q] = dp != 0 ? std::max(dv / dp, 0.0) : 0.0;
      }
    }
  }
  for (const auto& pr : up) ++deg[index(pr.first)], ++deg[index(pr.second)];
  bool limited = false;
  auto &flow = w.flow, &outflow = w.outflow;
  flow.assign(up.size(), 0.0), outflow.assign(keys.size(), 0.0);
  for (std::size_t q = 0; q < up.size(); ++q) {
    const std::size_t i = index(up[q].first), j = index(up[q].second);
    if (!(C[i] > 0) || !(C[j] > 0)) continue;
    double f = rate[q] * (P[j] - P[i]) * dt;  // into i
    // The exchange may not reverse the pair's pressure difference: where the step f would (the
    // pressures after it from the table for a bridge, linearised for a cluster), it is cut to
    // half of the exchange that equalises them (bisection), over the larger partner count.
    const double d = double(std::max(deg[i], deg[j]));
    auto after = [&](std::size_t k, double dv) {
      const std::int64_t key = keys[k];
      if (key >= 0) return P[k] + dv / C[k];
      const std::uint32_t b = std::uint32_t(-1 - key);
      const double v = std::clamp(bridge_volume_[b] + dv, 1e-12 * bridge_volume_[b], law_->table_volume_limit(sites_[b].radius));
      return bridge_pressure_of(b, v);
    };
    auto gap_after = [&](double x) { return (after(j, -x) - after(i, x)) * (P[j] - P[i] > 0 ? 1 : -1); };
    if (f != 0) {
      const double g1 = gap_after(f * d);
      if (g1 < 0) {  // Illinois on the equalising exchange in [0, f d]: a cap needs no more digits
        double x0 = 0, g0 = std::abs(P[j] - P[i]), x1 = f * d, gg1 = g1;
        int stale = 0;
        for (int it = 0; it < 8; ++it) {
          const double x = x0 - g0 * (x1 - x0) / (gg1 - g0);
          const double g = gap_after(x);
          if (g > 0) {
            x0 = x, g0 = g;
            if (stale == -1) gg1 *= 0.5;
            stale = -1;
          } else {
            x1 = x, gg1 = g;
            if (stale == 1) g0 *= 0.5;
            stale = 1;
          }
        }
        f = 0.5 * x0 / d;
        limited = true;
      }
    }
    flow[q] = f;
    outflow[f > 0 ? j : i] += std::abs(f);
  }
  // No body gives more than half of its liquid in one step (a flat P(V) makes its compliance,
  // and so the cap above, large): its outgoing exchanges are scaled down together.
  auto& scale = w.scale;
  scale.assign(keys.size(), 1.0);
  for (std::size_t q = 0; q < keys.size(); ++q)
    if (outflow[q] > 0.5 * body_volume(keys[q])) scale[q] = 0.5 * body_volume(keys[q]) / outflow[q], limited = true;
  for (std::size_t q = 0; q < up.size(); ++q) {
    const std::size_t i = index(up[q].first), j = index(up[q].second);
    const double f = flow[q] * scale[flow[q] > 0 ? j : i];
    dV[i] += f;
    dV[j] -= f;
  }
  if (limited) ++report_.film_limited;
  for (std::size_t q = 0; q < keys.size(); ++q)
    if (dV[q] != 0) add_to_body(keys[q], dV[q]);
  resolve_dirty();
}

double FunicularLiquid::condense(double volume) {
  prepare_sites();
  // Bodies and their liquid-gas areas: a free bridge its toroidal surface; a cluster its menisci's
  // caps (within their cylinders) and, per bridge, half its surface per cell with its menisci.
  std::vector<std::int64_t> bodies;
  std::vector<double> area;
  for (std::uint32_t b = 0; b < sites_.size(); ++b)
    if (bridge_alive_[b] && bridge_owner_[b] < 0) bodies.push_back(-1 - std::int64_t(b)), area.push_back(bridge_area(b, bridge_volume_[b]));
  for (std::int32_t k = 0; k < std::int32_t(clusters_.size()); ++k) {
    const Cluster& c = clusters_[k];
    if (!c.alive) continue;
    double a = 0;
    for (const MeniscusSite& m : c.menisci) {
      if (m.closed || !m.geometry.exists) continue;
      const double r = m.geometry.radius, cyl = m.geometry.cylinder_radius;
      a += 2 * kPi * r * (r - std::sqrt(std::max(r * r - cyl * cyl, 0.0)));
    }
    for (const auto& [b, n] : c.bridge_share) a += 0.5 * n * bridge_area(b, bridge_volume_[b]);
    bodies.push_back(k), area.push_back(a);
  }
  double total = 0;
  for (double a : area) total += a;
  if (!(total > 0)) return 0.0;
  double applied = 0;
  for (std::size_t q = 0; q < bodies.size(); ++q) {
    double v = volume * area[q] / total;
    if (v < 0) v = std::max(v, -0.5 * body_volume(bodies[q]));  // evaporation takes at most half a body
    add_to_body(bodies[q], v);  // (a free bridge passes what the table cannot hold to its films)
    applied += v;
  }
  resolve_dirty();
  report_.source_volume += applied;
  return applied;
}

std::int64_t FunicularLiquid::locate(Vec3 x) const {
  for (std::size_t c = 0; c < net_->cells(); ++c) {
    const auto& v = net_->cell_vertex[c];
    const Vec3 a = vertex(v[0]), b = vertex(v[1]), d = vertex(v[2]), e = vertex(v[3]);
    const double vol = dot(b - a, cross(d - a, e - a));
    const double l1 = dot(x - a, cross(d - a, e - a)) / vol, l2 = dot(b - a, cross(x - a, e - a)) / vol,
                 l3 = dot(b - a, cross(d - a, x - a)) / vol;
    if (l1 >= 0 && l2 >= 0 && l3 >= 0 && l1 + l2 + l3 <= 1) return std::int64_t(c);
  }
  return -1;
}

std::int64_t FunicularLiquid::body_at(Vec3 point) const {
  // The body that an injection at `point` feeds: the cluster of its cell (filled, or a wet face),
  // else the living bridge of the cell whose edge passes closest to the point. kNoBody if none.
  const std::int64_t cell = locate(point);
  if (cell < 0) return kNoBody;
  if (cell_filled_[cell]) return cell_owner_[cell];
  for (int k = 0; k < 4; ++k) {
    const std::uint32_t f = net_->cell_face[cell][k];
    if (face_wet_[f] && face_owner_[f] >= 0) return face_owner_[f];
  }
  std::int64_t best = kNoBody;
  double best_d = std::numeric_limits<double>::infinity();
  const auto& v = net_->cell_vertex[cell];
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b) {
      const std::int64_t br = bridge_of(net_->vertex_grain[v[a]], net_->vertex_grain[v[b]]);
      if (br < 0 || !bridge_alive_[br]) continue;
      const Vec3 pa = vertex(v[a]), pb = vertex(v[b]);
      const double t = std::clamp(dot(point - pa, pb - pa) / dot(pb - pa, pb - pa), 0.0, 1.0);
      const double d = norm(point - (pa + t * (pb - pa)));
      if (d < best_d) best_d = d, best = bridge_owner_[br] >= 0 ? bridge_owner_[br] : -1 - br;
    }
  return best;
}

double FunicularLiquid::inject(double volume, Vec3 point) {
  prepare_sites();
  const std::int64_t body = body_at(point);
  if (body == kNoBody)
    throw RuntimeFailure("funicular injection: the cell at the injection point holds no liquid body (no bridge "
                         "on its edges); move liquid.source.point next to a wetted contact");
  add_to_body(body, volume);
  resolve_dirty();
  report_.source_volume += volume;
  return volume;
}

double FunicularLiquid::pressure_at(Vec3 point) const {
  const std::int64_t body = body_at(point);
  return body == kNoBody ? std::numeric_limits<double>::quiet_NaN() : body_pressure(body);
}

// ---------------------------------------------------------------- state out and in

std::string FunicularLiquid::negative_liquid() const {
  for (std::size_t b = 0; b < sites_.size(); ++b)
    if (bridge_alive_[b] && bridge_owner_[b] < 0 && !(bridge_volume_[b] >= 0))
      return "bridge " + std::to_string(b) + " holds " + std::to_string(bridge_volume_[b]);
  for (std::size_t k = 0; k < clusters_.size(); ++k)
    if (clusters_[k].alive && !(clusters_[k].volume >= 0))
      return "cluster " + std::to_string(k) + " holds " + std::to_string(clusters_[k].volume);
  for (std::size_t g = 0; g < film_.size(); ++g)
    if (!(film_[g] >= 0)) return "the film of grain slot " + std::to_string(g) + " holds " + std::to_string(film_[g]);
  return "";
}

double FunicularLiquid::film_volume() const {
  double v = 0;
  for (double f : film_) v += f;
  return v;
}

double FunicularLiquid::liquid_volume() const {
  double v = film_volume();
  for (std::size_t b = 0; b < sites_.size(); ++b)
    if (bridge_alive_[b] && bridge_owner_[b] < 0) v += bridge_volume_[b];
  for (const Cluster& c : clusters_)
    if (c.alive) v += c.volume;
  return v;
}

std::vector<std::int32_t> FunicularLiquid::canonical_order() const {
  // Internal cluster slot -> canonical index (ascending smallest wet face).
  std::vector<std::pair<std::uint32_t, std::int32_t>> first;
  for (std::int32_t k = 0; k < std::int32_t(clusters_.size()); ++k)
    if (clusters_[k].alive) first.push_back({clusters_[k].faces.front(), k});
  std::sort(first.begin(), first.end());
  std::vector<std::int32_t> canon(clusters_.size(), -1);
  for (std::size_t q = 0; q < first.size(); ++q) canon[first[q].second] = std::int32_t(q);
  return canon;
}

std::vector<std::int32_t> FunicularLiquid::bridge_cluster() const {
  const std::vector<std::int32_t> canon = canonical_order();
  std::vector<std::int32_t> out(sites_.size(), -1);
  for (std::size_t b = 0; b < sites_.size(); ++b)
    if (bridge_alive_[b] && bridge_owner_[b] >= 0) out[b] = canon[bridge_owner_[b]];
  return out;
}

std::vector<std::int32_t> FunicularLiquid::face_cluster() const {
  const std::vector<std::int32_t> canon = canonical_order();
  std::vector<std::int32_t> out(net_->faces(), -1);
  for (std::size_t f = 0; f < out.size(); ++f)
    if (face_wet_[f] && face_owner_[f] >= 0) out[f] = canon[face_owner_[f]];
  return out;
}

std::vector<std::int32_t> FunicularLiquid::cell_cluster() const {
  const std::vector<std::int32_t> canon = canonical_order();
  std::vector<std::int32_t> out(net_->cells(), -1);
  for (std::size_t c = 0; c < out.size(); ++c)
    if (cell_filled_[c] && cell_owner_[c] >= 0) out[c] = canon[cell_owner_[c]];
  return out;
}

std::vector<double> FunicularLiquid::bridge_pressure() const {
  std::vector<double> out(sites_.size(), 0.0);
  for (std::size_t b = 0; b < sites_.size(); ++b) {
    if (!bridge_alive_[b]) continue;
    out[b] = bridge_owner_[b] >= 0 ? clusters_[bridge_owner_[b]].pressure : bridge_pressure_of(std::uint32_t(b), bridge_volume_[b]);
  }
  return out;
}

Morphology FunicularLiquid::classify(const Cluster& c) const {
  const std::size_t pores = c.cells.size(), throats = c.faces.size();
  if (pores == 0 && throats == 1) return Morphology::Trimer;
  if (pores == 0 && throats == 2) return Morphology::Pentamer;
  if (pores == 0 && throats == 3) return Morphology::Heptamer;
  if (throats == 4 && pores <= 1) {
    // The four faces of one cell (that cell filled, holding a bubble, or empty).
    for (int s = 0; s < 2; ++s) {
      const std::int64_t cell = sides_[c.faces[0]][s].cell;
      if (cell == pores::kNoCell) continue;
      std::array<std::uint32_t, 4> f = net_->cell_face[cell];
      std::sort(f.begin(), f.end());
      if (std::equal(f.begin(), f.end(), c.faces.begin()) && (pores == 0 || c.cells[0] == std::uint32_t(cell)))
        return Morphology::Tetrahedral;
    }
  }
  return Morphology::Large;
}

std::vector<ClusterSummary> FunicularLiquid::clusters() const {
  const std::vector<std::int32_t> canon = canonical_order();
  std::size_t n = 0;
  for (std::int32_t k : canon) n += k >= 0;
  std::vector<ClusterSummary> out(n);
  for (std::size_t k = 0; k < clusters_.size(); ++k) {
    if (canon[k] < 0) continue;
    const Cluster& c = clusters_[k];
    ClusterSummary& s = out[canon[k]];
    s.volume = c.volume, s.pressure = c.pressure, s.radius = c.radius;
    s.pores = std::uint32_t(c.cells.size()), s.throats = std::uint32_t(c.faces.size());
    for (const MeniscusSite& m : c.menisci) s.menisci += !m.closed;
    s.bridges = std::uint32_t(c.bridge_share.size());
    for (std::uint32_t cell : c.cells) s.trapped_gas += cell_gas_[cell];
    s.morphology = classify(c);
  }
  return out;
}

double FunicularLiquid::cluster_volume_at_radius(std::size_t k, double radius) {
  if (k >= clusters_.size() || !clusters_[k].alive) throw std::out_of_range("no cluster " + std::to_string(k));
  Cluster c = clusters_[k];  // (a copy: the menisci stay placed at the cluster's own radius)
  return cluster_volume_at(c, radius, false);
}

std::size_t FunicularLiquid::menisci() const {
  std::size_t n = 0;
  for (const Cluster& c : clusters_)
    if (c.alive)
      for (const MeniscusSite& m : c.menisci) n += !m.closed;
  return n;
}

void FunicularLiquid::restore(const std::vector<double>& bridge_volume, const std::vector<std::uint8_t>& alive,
                              const std::vector<std::int32_t>& face_cluster, const std::vector<std::int32_t>& cell_cluster,
                              const std::vector<double>& cell_gas, const std::vector<double>& cluster_volume,
                              const std::vector<double>& cluster_radius, double source_volume, const std::string& what) {
  const std::size_t nb = sites_.size(), nf = net_->faces(), nc = net_->cells(), nk = cluster_volume.size();
  if (bridge_volume.size() != nb || alive.size() != nb)
    throw InputError(what + ": /bridges holds " + std::to_string(bridge_volume.size()) + " rows, the packing gives " +
                     std::to_string(nb) + " bridge sites");
  if (face_cluster.size() != nf || cell_cluster.size() != nc || cell_gas.size() != nc)
    throw InputError(what + ": /clusters does not match the pore network of the grains (" + std::to_string(nf) +
                     " faces, " + std::to_string(nc) + " cells)");
  if (cluster_radius.size() != nk) throw InputError(what + ": /clusters/radius and /clusters/volume differ in length");
  for (std::int32_t k : face_cluster)
    if (k < -1 || k >= std::int32_t(nk)) throw InputError(what + ": /clusters/face_cluster names cluster " + std::to_string(k));
  for (std::int32_t k : cell_cluster)
    if (k < -1 || k >= std::int32_t(nk)) throw InputError(what + ": /clusters/cell_cluster names cluster " + std::to_string(k));
  bridge_volume_ = bridge_volume;
  bridge_alive_ = alive;
  bridge_owner_.assign(nb, -1);
  for (std::size_t f = 0; f < nf; ++f) face_wet_[f] = face_cluster[f] >= 0;
  for (std::size_t c = 0; c < nc; ++c) cell_filled_[c] = cell_cluster[c] >= 0;
  cell_gas_ = cell_gas;
  sites_ready_ = false;
  clusters_.clear();
  face_owner_.assign(nf, -1);
  cell_owner_.assign(nc, -1);
  prepare_sites();
  std::vector<std::uint8_t> done(nk, 0);
  for (std::size_t f = 0; f < nf; ++f) {
    const std::int32_t id = face_cluster[f];
    if (id < 0 || done[id]) continue;
    done[id] = 1;
    Cluster c;
    collect(std::uint32_t(f), c);
    for (std::uint32_t g : c.faces)
      if (face_cluster[g] != id) throw InputError(what + ": /clusters/face_cluster splits or joins cluster " + std::to_string(id));
    c.volume = cluster_volume[id];
    if (!(c.volume > 0)) throw InputError(what + ": /clusters/volume of cluster " + std::to_string(id) + " is not positive");
    // Placed at the radius written (no new solve), so that the run continues bitwise.
    bracket(c);
    bool any = false;
    for (const MeniscusSite& m : c.menisci) any = any || !m.closed;
    c.feasible = !any || !(c.volume < cluster_volume_at(c, c.entry * (1 + 1e-12), false));
    // (the bridges keep the volumes written: they are what the run held, and the next solves
    // start from them)
    place(c, any ? cluster_radius[id] : std::numeric_limits<double>::infinity());
    install(std::move(c));
  }
  for (std::size_t k = 0; k < nk; ++k)
    if (!done[k]) throw InputError(what + ": /clusters names cluster " + std::to_string(k) + " on no throat");
  report_.source_volume = source_volume;
}

}  // namespace wetcd::funicular
