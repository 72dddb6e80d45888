#include "wetcd/contact/contact_detection.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "wetcd/contact/wall_shapes.hpp"
#include "wetcd/core/errors.hpp"

namespace wetcd {

namespace {
// The minimum-image separation of grains i and j and whether they are within reach (radii plus
// margin): one test for the bin search and for the Verlet candidates, so that both find the
// same contacts bit for bit.
struct Separation {
  double dx, dy, dz, d2;
};
inline bool within_reach(const Domain& domain, const Particles& p, std::size_t i, std::uint32_t j, double margin,
                         Separation& s) {
  s.dx = domain.minimum_image(0, p.x[j] - p.x[i]);
  s.dy = domain.minimum_image(1, p.y[j] - p.y[i]);
  s.dz = domain.minimum_image(2, p.z[j] - p.z[i]);
  const double reach = p.radius[i] + p.radius[j] + margin;
  s.d2 = s.dx * s.dx + s.dy * s.dy + s.dz * s.dz;
  return s.d2 < reach * reach;
}
}  // namespace

void compute_delassus(const Particles& p, const std::vector<Wall>& walls, ContactSet& c, WallContactSet& w) {
  for (std::size_t k = 0; k < c.size(); ++k) {
    const std::uint32_t i = c.i[k], j = c.j[k];
    const double an = p.inv_mass[i] + p.inv_mass[j];
    const double at = an + p.radius[i] * p.radius[i] * p.inv_inertia[i] + p.radius[j] * p.radius[j] * p.inv_inertia[j];
    c.inv_an[k] = 1.0 / an;
    c.inv_at[k] = 1.0 / at;
  }
  for (std::size_t k = 0; k < w.size(); ++k) {
    const std::uint32_t i = w.particle[k];
    w.inv_an[k] = 1.0 / (p.inv_mass[i] + walls[w.wall[k]].inv_mass());
    w.inv_at[k] = 1.0 / (p.inv_mass[i] + p.radius[i] * p.radius[i] * p.inv_inertia[i]);
  }
}

bool ContactDetection::range_fits(double cutoff) const {
  for (int a = 0; a < 3; ++a)
    if (domain_.periodic[a] && domain_.length(a) < 2 * cutoff) return false;
  return true;
}

void ContactDetection::build_cells(const Particles& p, double cutoff) {
  const std::size_t n = p.size();
  // Cells no smaller than the cutoff; at most a few per particle so that huge empty domains
  // do not cost memory.
  double edge = cutoff;
  for (;;) {
    double cells = 1;
    for (int a = 0; a < 3; ++a) {
      dims_[a] = std::max(1, int(std::floor(domain_.length(a) / edge)));
      cells *= dims_[a];
    }
    if (cells <= 8.0 * double(n) + 64) break;
    edge *= 1.5;
  }
  const std::size_t ncells = std::size_t(dims_[0]) * dims_[1] * dims_[2];
  cell_start_.assign(ncells + 1, 0);
  cell_of_.resize(n);
  cell_items_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double pos[3] = {p.x[k], p.y[k], p.z[k]};
    int c[3];
    for (int a = 0; a < 3; ++a) {
      const double q = std::floor((pos[a] - domain_.lo[a]) / domain_.length(a) * dims_[a]);
      c[a] = q < 0 ? 0 : (q >= dims_[a] ? dims_[a] - 1 : int(q));
    }
    cell_of_[k] = std::uint32_t((c[2] * dims_[1] + c[1]) * dims_[0] + c[0]);
    ++cell_start_[cell_of_[k] + 1];
  }
  for (std::size_t c = 0; c < ncells; ++c) cell_start_[c + 1] += cell_start_[c];
  // Counting sort keeps the particle order inside each cell.
  std::vector<std::uint32_t>& fill = fill_;
  fill.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t k = 0; k < n; ++k) cell_items_[fill[cell_of_[k]]++] = std::uint32_t(k);
}

// Visits, for each owned particle i in memory order, every partner j whose surface gap is below
// `margin` (pair(i, j, dx, dy, dz, d2), separation from i to j), then calls done(i). The rules
// of which pairs this rank solves are here, so that detect and the candidate search agree.
template <class Pair, class Done>
void ContactDetection::visit_pairs(const Particles& p, double margin, Pair&& pair, Done&& done) {
  const std::size_t n = p.size();
  double rmax = 0;
  for (std::size_t k = 0; k < n; ++k) rmax = std::max(rmax, p.radius[k]);
  const double cutoff = 2 * rmax + margin;
  if (!range_fits(cutoff))
    throw RuntimeFailure("the interaction range " + std::to_string(cutoff) +
                         " exceeds half of a periodic extent of the domain");
  build_cells(p, cutoff);

  // Distinct neighbour cells along each axis (a periodic axis with fewer than 3 cells must not
  // visit a cell twice).
  auto neighbours = [&](int a, int c, int list[3]) {
    int count = 0;
    for (int d = -1; d <= 1; ++d) {
      int q = c + d;
      if (domain_.periodic[a]) {
        q = (q + dims_[a]) % dims_[a];
      } else if (q < 0 || q >= dims_[a]) {
        continue;
      }
      bool seen = false;
      for (int k = 0; k < count; ++k) seen = seen || list[k] == q;
      if (!seen) list[count++] = q;
    }
    return count;
  };

  // Each pair is solved by exactly one rank, the owner of its lower id: pairs of two ghosts
  // are skipped, and a pair of an owned grain and a ghost only when the owned id is lower.
  for (std::size_t i = 0; i < p.owned; ++i) {
    const std::uint32_t ci = cell_of_[i];
    const int c0 = int(ci % dims_[0]), c1 = int((ci / dims_[0]) % dims_[1]), c2 = int(ci / (dims_[0] * dims_[1]));
    int nb0[3], nb1[3], nb2[3];
    const int n0 = neighbours(0, c0, nb0), n1 = neighbours(1, c1, nb1), n2 = neighbours(2, c2, nb2);
    for (int a2 = 0; a2 < n2; ++a2)
      for (int a1 = 0; a1 < n1; ++a1)
        for (int a0 = 0; a0 < n0; ++a0) {
          const std::uint32_t cell = std::uint32_t((nb2[a2] * dims_[1] + nb1[a1]) * dims_[0] + nb0[a0]);
          for (std::uint32_t s = cell_start_[cell]; s < cell_start_[cell + 1]; ++s) {
            const std::uint32_t j = cell_items_[s];
            if (j <= i) continue;
            if (j >= p.owned && p.id[j] < p.id[i]) continue;
            if (p.inv_mass[i] == 0 && p.inv_mass[j] == 0) continue;  // two immobile grains
            Separation sep;
            if (!within_reach(domain_, p, i, j, margin, sep)) continue;
            pair(std::uint32_t(i), j, sep.dx, sep.dy, sep.dz, sep.d2);
          }
        }
    done(std::uint32_t(i));
  }
}

namespace {
// Orders the entries [first, out.size()) of one particle by j (insertion sort: a handful of
// entries), then takes the warm start from `previous`, ordered the same way; `prev` walks it.
void order_and_warm_start(std::uint32_t i, std::size_t first, const ContactSet& previous, std::size_t& prev,
                          ContactSet& out) {
  for (std::size_t a = first + 1; a < out.size(); ++a)
    for (std::size_t b = a; b > first && out.j[b - 1] > out.j[b]; --b) {
      std::swap(out.j[b - 1], out.j[b]);
      std::swap(out.nx[b - 1], out.nx[b]);
      std::swap(out.ny[b - 1], out.ny[b]);
      std::swap(out.nz[b - 1], out.nz[b]);
      std::swap(out.gap[b - 1], out.gap[b]);
    }
  const std::size_t nprev = previous.size();
  for (std::size_t m = first; m < out.size(); ++m) {
    while (prev < nprev && (previous.i[prev] < i || (previous.i[prev] == i && previous.j[prev] < out.j[m]))) ++prev;
    if (prev < nprev && previous.i[prev] == i && previous.j[prev] == out.j[m]) {
      out.rx[m] = previous.rx[prev];
      out.ry[m] = previous.ry[prev];
      out.rz[m] = previous.rz[prev];
    }
  }
}

// One contact from its separation (the same arithmetic wherever a pair is found).
void push_contact(const Particles& p, std::uint32_t i, std::uint32_t j, double dx, double dy, double dz, double d2,
                  ContactSet& out) {
  const double d = std::sqrt(d2);
  const std::size_t m = out.size();
  out.resize(m + 1);
  out.i[m] = i;
  out.j[m] = j;
  out.nx[m] = dx / d;
  out.ny[m] = dy / d;
  out.nz[m] = dz / d;
  out.gap[m] = d - p.radius[i] - p.radius[j];
  out.rx[m] = out.ry[m] = out.rz[m] = 0;
}
}  // namespace

void ContactDetection::detect(const Particles& p, const std::vector<Wall>& walls, double margin,
                              const ContactSet& previous, const WallContactSet& previous_walls, ContactSet& out,
                              WallContactSet& out_walls) {
  out.clear();
  std::size_t prev = 0, first = 0;
  visit_pairs(
      p, margin,
      [&](std::uint32_t i, std::uint32_t j, double dx, double dy, double dz, double d2) {
        push_contact(p, i, j, dx, dy, dz, d2, out);
      },
      [&](std::uint32_t i) {
        order_and_warm_start(i, first, previous, prev, out);
        first = out.size();
      });
  detect_walls(p, walls, margin, previous_walls, out_walls);
  compute_delassus(p, walls, out, out_walls);
}

void ContactDetection::find_candidates(const Particles& p, double margin, std::vector<std::uint32_t>& start,
                                       std::vector<std::uint32_t>& partner) {
  start.assign(p.owned + 1, 0);
  partner.clear();
  visit_pairs(
      p, margin, [&](std::uint32_t, std::uint32_t j, double, double, double, double) { partner.push_back(j); },
      [&](std::uint32_t i) {
        std::sort(partner.begin() + start[i], partner.end());
        start[i + 1] = std::uint32_t(partner.size());
      });
}

void ContactDetection::detect_among(const Particles& p, const std::vector<Wall>& walls, double margin,
                                    const std::vector<std::uint32_t>& start, const std::vector<std::uint32_t>& partner,
                                    const ContactSet& previous, const WallContactSet& previous_walls, ContactSet& out,
                                    WallContactSet& out_walls) {
  // detect's tests and arithmetic on the candidates, which are already ordered by (i, j).
  out.clear();
  std::size_t prev = 0;
  for (std::size_t i = 0; i < p.owned; ++i) {
    const std::size_t first = out.size();
    for (std::uint32_t s = start[i]; s < start[i + 1]; ++s) {
      const std::uint32_t j = partner[s];
      if (p.inv_mass[i] == 0 && p.inv_mass[j] == 0) continue;
      Separation sep;
      if (!within_reach(domain_, p, i, j, margin, sep)) continue;
      push_contact(p, std::uint32_t(i), j, sep.dx, sep.dy, sep.dz, sep.d2, out);
    }
    order_and_warm_start(std::uint32_t(i), first, previous, prev, out);  // (already ordered: a no-op sort)
  }
  detect_walls(p, walls, margin, previous_walls, out_walls);
  compute_delassus(p, walls, out, out_walls);
}

void ContactDetection::detect_walls(const Particles& p, const std::vector<Wall>& walls, double margin,
                                    const WallContactSet& previous_walls, WallContactSet& out_walls) {
  // One call per wall (its shape's, contact/wall_shapes.hpp) appends that wall's contacts in
  // grain order; a counting sort by grain, stable (walls ascending within a grain), then gives
  // the (grain, wall) order in which the sets are kept and warm-started.
  WallContactSet& found = wall_found_;
  found.clear();
  const std::vector<WallShapeEntry>& shapes = wall_shapes();
  for (std::uint32_t w = 0; w < walls.size(); ++w) shapes[walls[w].shape].detect(walls[w], w, p, margin, found);
  wall_start_.assign(p.owned + 1, 0);
  for (std::size_t k = 0; k < found.size(); ++k) ++wall_start_[found.particle[k] + 1];
  for (std::size_t i = 0; i < p.owned; ++i) wall_start_[i + 1] += wall_start_[i];
  out_walls.resize(found.size());
  for (std::size_t k = 0; k < found.size(); ++k) {
    const std::size_t m = wall_start_[found.particle[k]]++;
    out_walls.wall[m] = found.wall[k], out_walls.particle[m] = found.particle[k];
    out_walls.gap[m] = found.gap[k];
    out_walls.nx[m] = found.nx[k], out_walls.ny[m] = found.ny[k], out_walls.nz[m] = found.nz[k];
    out_walls.vx[m] = found.vx[k], out_walls.vy[m] = found.vy[k];
    out_walls.lx[m] = found.lx[k], out_walls.ly[m] = found.ly[k];
    out_walls.rx[m] = out_walls.ry[m] = out_walls.rz[m] = 0;
  }
  std::size_t wprev = 0;
  const std::size_t nwprev = previous_walls.size();
  for (std::size_t m = 0; m < out_walls.size(); ++m) {
    const std::uint32_t i = out_walls.particle[m], w = out_walls.wall[m];
    while (wprev < nwprev && (previous_walls.particle[wprev] < i ||
                              (previous_walls.particle[wprev] == i && previous_walls.wall[wprev] < w)))
      ++wprev;
    if (wprev < nwprev && previous_walls.particle[wprev] == i && previous_walls.wall[wprev] == w) {
      out_walls.rx[m] = previous_walls.rx[wprev];
      out_walls.ry[m] = previous_walls.ry[wprev];
      out_walls.rz[m] = previous_walls.rz[wprev];
    }
  }
}

namespace {
// Index of pair (i, j) in a set ordered by (i, j), or size() when absent.
std::size_t find_pair(const ContactSet& c, std::uint32_t i, std::uint32_t j) {
  std::size_t lo = 0, hi = c.size();
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (c.i[mid] < i || (c.i[mid] == i && c.j[mid] < j)) lo = mid + 1;
    else hi = mid;
  }
  return lo < c.size() && c.i[lo] == i && c.j[lo] == j ? lo : c.size();
}
}  // namespace

void ContactDetection::include_pairs(const Particles& p, const std::vector<std::uint32_t>& pi,
                                     const std::vector<std::uint32_t>& pj, const ContactSet& previous,
                                     ContactSet& out) {
  std::vector<std::size_t> missing;
  for (std::size_t k = 0; k < pi.size(); ++k)
    if ((p.inv_mass[pi[k]] != 0 || p.inv_mass[pj[k]] != 0) && find_pair(out, pi[k], pj[k]) == out.size())
      missing.push_back(k);
  if (missing.empty()) return;
  ContactSet merged;
  merged.resize(out.size() + missing.size());
  std::size_t a = 0, m = 0;
  for (std::size_t k = 0; k < merged.size(); ++k) {
    const bool take_old =
        m == missing.size() ||
        (a < out.size() && (out.i[a] < pi[missing[m]] || (out.i[a] == pi[missing[m]] && out.j[a] < pj[missing[m]])));
    if (take_old) {
      merged.i[k] = out.i[a], merged.j[k] = out.j[a];
      merged.nx[k] = out.nx[a], merged.ny[k] = out.ny[a], merged.nz[k] = out.nz[a];
      merged.gap[k] = out.gap[a], merged.inv_an[k] = out.inv_an[a], merged.inv_at[k] = out.inv_at[a];
      merged.rx[k] = out.rx[a], merged.ry[k] = out.ry[a], merged.rz[k] = out.rz[a];
      merged.cohesion[k] = out.cohesion[a];
      ++a;
      continue;
    }
    const std::uint32_t i = pi[missing[m]], j = pj[missing[m]];
    ++m;
    const double dx = domain_.minimum_image(0, p.x[j] - p.x[i]);
    const double dy = domain_.minimum_image(1, p.y[j] - p.y[i]);
    const double dz = domain_.minimum_image(2, p.z[j] - p.z[i]);
    const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
    merged.i[k] = i, merged.j[k] = j;
    merged.nx[k] = dx / d, merged.ny[k] = dy / d, merged.nz[k] = dz / d;
    merged.gap[k] = d - p.radius[i] - p.radius[j];
    const double an = p.inv_mass[i] + p.inv_mass[j];
    const double at = an + p.radius[i] * p.radius[i] * p.inv_inertia[i] + p.radius[j] * p.radius[j] * p.inv_inertia[j];
    merged.inv_an[k] = 1.0 / an;
    merged.inv_at[k] = 1.0 / at;
    const std::size_t q = find_pair(previous, i, j);
    merged.rx[k] = q < previous.size() ? previous.rx[q] : 0.0;
    merged.ry[k] = q < previous.size() ? previous.ry[q] : 0.0;
    merged.rz[k] = q < previous.size() ? previous.rz[q] : 0.0;
    merged.cohesion[k] = 0;
  }
  std::swap(out, merged);
}

double ContactDetection::max_overlap(const Particles& p, const std::vector<Wall>& walls, const ContactSet& c,
                                     const WallContactSet& w) const {
  double worst = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const std::uint32_t i = c.i[k], j = c.j[k];
    const double dx = domain_.minimum_image(0, p.x[j] - p.x[i]);
    const double dy = domain_.minimum_image(1, p.y[j] - p.y[i]);
    const double dz = domain_.minimum_image(2, p.z[j] - p.z[i]);
    const double gap = std::sqrt(dx * dx + dy * dy + dz * dz) - p.radius[i] - p.radius[j];
    worst = std::max(worst, -gap);
  }
  // one call per wall (its shape's); a maximum does not depend on the order
  const std::vector<WallShapeEntry>& shapes = wall_shapes();
  for (std::uint32_t k = 0; k < walls.size(); ++k)
    if (w.size() > 0) worst = std::max(worst, shapes[walls[k].shape].max_overlap(walls[k], k, p, w));
  return worst;
}

}  // namespace wetcd
