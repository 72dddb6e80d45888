#include "wetcd/liquid/pendular/pendular_kernels.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "wetcd/contact/contact_detection.hpp"
#include "wetcd/core/errors.hpp"

namespace wetcd {

using scene::LiquidSpec;

double pair_gap(const Domain& d, const Particles& p, std::uint32_t i, std::uint32_t j, double n[3]) {
  const double dx = d.minimum_image(0, p.x[j] - p.x[i]);
  const double dy = d.minimum_image(1, p.y[j] - p.y[i]);
  const double dz = d.minimum_image(2, p.z[j] - p.z[i]);
  const double dist = std::sqrt(dx * dx + dy * dy + dz * dz);
  n[0] = dx / dist, n[1] = dy / dist, n[2] = dz / dist;
  return dist - p.radius[i] - p.radius[j];
}

std::vector<parallel::BridgeRecord> initial_liquid(Particles& p, const Domain& domain, const std::vector<Wall>& walls,
                                                  const scene::LiquidSpec& spec, const liquid::BridgeLaw& law,
                                                  double touch_gap, const std::string& scene_file,
                                                  const std::vector<char>& dry) {
  const std::size_t n = p.size();
  p.film.assign(n, 0.0);
  if (spec.profile == scene::LiquidSpec::Profile::Uniform) {
    // The void of the region the grains occupy: their extent along bounded axes, the domain's
    // along periodic ones (a box with room above the grains does not dilute the content).
    double solid = 0;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (std::size_t k = 0; k < n; ++k) {
      solid += 4.0 / 3.0 * std::numbers::pi * std::pow(p.radius[k], 3);
      const double c[3] = {p.x[k], p.y[k], p.z[k]};
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], c[a] - p.radius[k]), hi[a] = std::max(hi[a], c[a] + p.radius[k]);
    }
    double region = 1;
    for (int a = 0; a < 3; ++a) region *= domain.periodic[a] ? domain.length(a) : hi[a] - lo[a];
    const double voids = region - solid;
    if (spec.content > 0 && !(voids > 0))
      throw InputError(scene_file + ": key 'liquid.content': the grains fill the whole domain, there is no void to wet");
    const double total = spec.content * voids;
    double wet_surface = 0;
    for (std::size_t k = 0; k < n; ++k) wet_surface += dry[k] ? 0.0 : p.radius[k] * p.radius[k];
    for (std::size_t k = 0; k < n; ++k) p.film[k] = dry[k] ? 0.0 : total * p.radius[k] * p.radius[k] / wet_surface;
  } else {
    for (std::size_t k = 0; k < n; ++k) {
      const double dz = (p.z[k] - spec.gaussian_center) / spec.gaussian_width;
      p.film[k] = dry[k] ? 0.0 : spec.gaussian_amplitude * std::exp(-dz * dz);
    }
  }
  // Bridges where grains touch at the start, drawn from the films like any new bridge.
  Particles probe = p;
  std::fill(probe.inv_mass.begin(), probe.inv_mass.end(), 1.0);  // pairs of fixed grains too
  ContactDetection detection(domain);
  ContactSet found, none;
  WallContactSet found_walls, none_walls;
  detection.detect(probe, walls, touch_gap, none, none_walls, found, found_walls);
  std::vector<double> count(n, 0.0);
  std::vector<std::size_t> pairs;
  for (std::size_t k = 0; k < found.size(); ++k)
    if (p.film[found.i[k]] + p.film[found.j[k]] > 0 && !dry[found.i[k]] && !dry[found.j[k]]) {
      pairs.push_back(k);
      count[found.i[k]] += 1, count[found.j[k]] += 1;
    }
  std::vector<parallel::BridgeRecord> bridges;
  std::vector<double> overflow(n, 0.0), formed(n, 0.0);
  const double f = spec.formation_fraction;
  for (std::size_t k : pairs) {
    const std::uint32_t i = found.i[k], j = found.j[k];
    double v = pendular::new_bridge_volume(f, p.film[i], count[i], p.film[j], count[j]);
    if (!(v >= pendular::formation_floor(spec.min_bridge_volume, p.radius[i], p.radius[j])))
      continue;  // below the formation floor: the liquid stays in the films
    formed[i] += 1, formed[j] += 1;
    const double vmax = law.max_volume(liquid::pair_radius(p.radius[i], p.radius[j]));
    if (v > vmax) {
      const double vi = pendular::share_of_first(v - vmax, p.radius[i], p.radius[j]);
      overflow[i] += vi;
      overflow[j] += (v - vmax) - vi;
      v = vmax;
    }
    bridges.push_back({std::min(p.id[i], p.id[j]), std::max(p.id[i], p.id[j]), v});
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (count[k] > 0 && formed[k] == count[k]) p.film[k] -= f * p.film[k];
    else if (formed[k] > 0) p.film[k] -= f * p.film[k] * (formed[k] / count[k]);
    p.film[k] += overflow[k];
  }
  std::sort(bridges.begin(), bridges.end(),
            [](const auto& x, const auto& y) { return x.lo != y.lo ? x.lo < y.lo : x.hi < y.hi; });
  return bridges;
}

namespace pendular {

namespace {

// True when pair (ai, aj) sorts before (bi, bj).
bool before(std::uint32_t ai, std::uint32_t aj, std::uint32_t bi, std::uint32_t bj) {
  return ai < bi || (ai == bi && aj < bj);
}

// A failure of the bridge law names the bridge (global ids of its grains).
template <class F>
double named(const Particles& p, std::uint32_t i, std::uint32_t j, F&& law_call) {
  try {
    return law_call();
  } catch (const RuntimeFailure& e) {
    throw RuntimeFailure("bridge between grains " + std::to_string(p.id[i]) + " and " + std::to_string(p.id[j]) + ": " +
                         e.what());
  }
}

}  // namespace

void remove_marked(BridgeSet& b, const std::vector<char>& gone) {
  std::size_t kept = 0;
  for (std::size_t k = 0; k < b.size(); ++k) {
    if (!gone[k]) b.copy_within(k, kept++);
  }
  b.resize(kept);
}

void capillary_cohesion(const Particles& p, const Domain& d, const liquid::BridgeLaw& law, double dt, BridgeSet& b,
                        ContactSet& c) {
  std::fill(c.cohesion.begin(), c.cohesion.end(), 0.0);
  std::size_t k = 0;
  for (std::size_t q = 0; q < b.size(); ++q) {
    const std::uint32_t i = b.i[q], j = b.j[q];
    double n[3];
    b.gap[q] = pair_gap(d, p, i, j, n);
    b.force[q] = named(p, i, j, [&] { return law.force(b.volume[q], b.gap[q], liquid::pair_radius(p.radius[i], p.radius[j])); });
    // both sets are ordered by (i, j): one forward walk pairs them up
    while (k < c.size() && before(c.i[k], c.j[k], i, j)) ++k;
    if (k < c.size() && c.i[k] == i && c.j[k] == j) c.cohesion[k] = dt * b.force[q];
  }
}

bool contact_forms_bridge(const SimulationState& s, const Domain& d, std::size_t k) {
  const Particles& p = s.particles;
  const ContactSet& c = s.contacts;
  const std::uint32_t i = c.i[k], j = c.j[k];
  if (!s.glued.empty() && (s.glued_wall(p.id[i]) >= 0 || s.glued_wall(p.id[j]) >= 0)) return false;  // dry walls
  // Touching: pressed against each other over this step, or overlapping now.
  const double rn = c.rx[k] * c.nx[k] + c.ry[k] * c.ny[k] + c.rz[k] * c.nz[k];
  double nn[3];
  return rn > 0 || !(pair_gap(d, p, i, j, nn) > 0);
}

double formation_floor(double min_bridge_volume, double ri, double rj) {
  return min_bridge_volume * std::pow(liquid::pair_radius(ri, rj), 3);
}

void new_bridge_pairs(const SimulationState& s, const Domain& d, std::vector<Pair>& fresh,
                      std::vector<double>& new_per_grain) {
  const Particles& p = s.particles;
  const BridgeSet& b = s.bridges;
  const ContactSet& c = s.contacts;
  new_per_grain.assign(p.size(), 0.0);
  fresh.clear();
  std::size_t q = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const std::uint32_t i = c.i[k], j = c.j[k];
    while (q < b.size() && before(b.i[q], b.j[q], i, j)) ++q;
    if (q < b.size() && b.i[q] == i && b.j[q] == j) continue;  // already bridged
    if (!(p.film[i] + p.film[j] > 0)) continue;
    if (!contact_forms_bridge(s, d, k)) continue;
    fresh.emplace_back(i, j);
    new_per_grain[i] += 1;
    new_per_grain[j] += 1;
  }
}

bool drop_below_floor(const Particles& p, const LiquidSpec& spec, const std::vector<double>& new_per_grain,
                      std::vector<Pair>& fresh) {
  const double f = spec.formation_fraction;
  std::size_t kept = 0;
  for (const auto& [i, j] : fresh) {
    const double volume = new_bridge_volume(f, p.film[i], new_per_grain[i], p.film[j], new_per_grain[j]);
    const double floor = formation_floor(spec.min_bridge_volume, p.radius[i], p.radius[j]);
    if (volume >= floor) fresh[kept++] = {i, j};
  }
  const bool refused = kept < fresh.size();
  fresh.resize(kept);
  return refused;
}

void count_per_grain(const std::vector<Pair>& pairs, std::size_t n, std::vector<double>& count) {
  count.assign(n, 0.0);
  for (const auto& [i, j] : pairs) count[i] += 1, count[j] += 1;
}

void add_new_bridges(Particles& p, BridgeSet& b, const std::vector<Pair>& fresh, const std::vector<double>& new_per_grain,
                     const std::vector<double>* formed, double f) {
  BridgeSet merged;
  merged.resize(b.size() + fresh.size());
  std::size_t a = 0, m = 0;
  for (std::size_t k = 0; k < merged.size(); ++k) {
    if (m == fresh.size() || (a < b.size() && before(b.i[a], b.j[a], fresh[m].first, fresh[m].second))) {
      merged.i[k] = b.i[a], merged.j[k] = b.j[a], merged.volume[k] = b.volume[a];
      merged.gap[k] = b.gap[a], merged.force[k] = b.force[a], merged.pressure[k] = b.pressure[a];
      ++a;
    } else {
      const auto [i, j] = fresh[m++];
      merged.i[k] = i, merged.j[k] = j;
      merged.volume[k] = new_bridge_volume(f, p.film[i], new_per_grain[i], p.film[j], new_per_grain[j]);
      merged.gap[k] = merged.force[k] = merged.pressure[k] = 0;
    }
  }
  std::swap(b, merged);
  for (std::size_t k = 0; k < p.owned; ++k) {
    if (!(new_per_grain[k] > 0)) continue;
    p.film[k] -= film_given(f, p.film[k], new_per_grain[k], formed ? (*formed)[k] : new_per_grain[k]);
  }
}

std::uint64_t mark_ruptures(const Particles& p, const Domain& d, const liquid::BridgeLaw& law, BridgeSet& b,
                            RuptureScratch& r) {
  // Per grain: liquid released by its ruptures, the volume-weighted direction of their contact
  // points (from the grain's centre), and the number of its bridges that remain.
  constexpr std::size_t W = kReleasedWidth;
  r.released.assign(p.size() * W, 0.0);
  r.gone.assign(b.size(), 0);
  r.normals.resize(3 * b.size());
  std::uint64_t ruptured = 0;
  for (std::size_t q = 0; q < b.size(); ++q) {
    const std::uint32_t i = b.i[q], j = b.j[q];
    double* nq = &r.normals[3 * q];
    b.gap[q] = pair_gap(d, p, i, j, nq);
    const double ri = p.radius[i], rj = p.radius[j];
    if (b.gap[q] > law.rupture_gap(b.volume[q], liquid::pair_radius(ri, rj))) {
      r.gone[q] = 1;
      ++ruptured;
      const double vi = share_of_first(b.volume[q], ri, rj), vj = b.volume[q] - vi;
      r.released[W * i] += vi;
      r.released[W * j] += vj;
      for (int a = 0; a < 3; ++a) {
        r.released[W * i + 1 + a] += vi * nq[a];
        r.released[W * j + 1 + a] -= vj * nq[a];
      }
    } else {
      r.released[W * i + 4] += 1;
      r.released[W * j + 4] += 1;
    }
  }
  return ruptured;
}

void redistribution_weights(const Particles& p, const liquid::BridgeLaw& law, const RedistributionRule& rule,
                            double surface_tension, const BridgeSet& b, RuptureScratch& r) {
  constexpr std::size_t W = kReleasedWidth;
  const std::vector<double>& released = r.released;
  // The weight of a remaining bridge on grain g (its contact point along `dir` from g's centre).
  auto weight = [&](std::uint32_t g, double pressure, const double dir[3]) {
    RemainingBridge rb{p.radius[g], surface_tension / p.radius[g], pressure, 0.0};
    if (rule.needs_distance) {
      const double* dg = &released[W * g + 1];
      const double len = std::sqrt(dg[0] * dg[0] + dg[1] * dg[1] + dg[2] * dg[2]);
      rb.distance = p.radius[g];  // opposite ruptures cancel: no preferred point
      if (len > 0) {
        const double ex = dir[0] - dg[0] / len, ey = dir[1] - dg[1] / len, ez = dir[2] - dg[2] / len;
        rb.distance = p.radius[g] * std::sqrt(ex * ex + ey * ey + ez * ez);  // chord between the two points
      }
    }
    return rule.weight(rb);
  };
  r.total_weight.assign(p.size(), 0.0);
  r.wi.assign(b.size(), 0.0);
  r.wj.assign(b.size(), 0.0);
  for (std::size_t q = 0; q < b.size(); ++q) {
    if (r.gone[q]) continue;
    const std::uint32_t i = b.i[q], j = b.j[q];
    if (!(released[W * i] > 0) && !(released[W * j] > 0)) continue;
    const double pr = rule.needs_pressure ? named(p, i, j, [&] {
      return law.pressure(b.volume[q], b.gap[q], liquid::pair_radius(p.radius[i], p.radius[j]));
    }) : 0.0;
    const double* nq = &r.normals[3 * q];
    const double back[3] = {-nq[0], -nq[1], -nq[2]};
    r.wi[q] = released[W * i] > 0 ? weight(i, pr, nq) : 0.0;
    r.wj[q] = released[W * j] > 0 ? weight(j, pr, back) : 0.0;
    r.total_weight[i] += r.wi[q];
    r.total_weight[j] += r.wj[q];
  }
}

void hand_out_released(Particles& p, BridgeSet& b, const RuptureScratch& r) {
  constexpr std::size_t W = kReleasedWidth;
  auto intake = [&](std::uint32_t g, double w) {
    const double released = r.released[W * g];
    if (!(released > 0)) return 0.0;
    // All weights zero (every remaining bridge above the film pressure): equal shares.
    return r.total_weight[g] > 0 ? released * w / r.total_weight[g] : released / r.released[W * g + 4];
  };
  for (std::size_t q = 0; q < b.size(); ++q)
    if (!r.gone[q]) b.volume[q] += intake(b.i[q], r.wi[q]) + intake(b.j[q], r.wj[q]);
  for (std::size_t k = 0; k < p.owned; ++k)
    if (r.released[W * k] > 0 && r.released[W * k + 4] == 0) p.film[k] += r.released[W * k];
  remove_marked(b, r.gone);
}

void film_flow_weights(const Particles& p, const liquid::BridgeLaw& law, double hk, BridgeSet& b, FilmFlowScratch& f) {
  // Rate law on each grain g: dV_b/dt = kappa (P_g - P_b) over the grain's bridges b, P_g their
  // mean pressure. Small bridges make it stiff (dP/dV ~ V^(-3/2)), so each grain's share is
  // taken linearly implicit: with h = dt, S_b = dP/dV and w_b = 1 / (1 + 2 h kappa S_b),
  //   dV_b = h kappa w_b (P_g - P_b),  P_g = sum w_b P_b / sum w_b,
  // which conserves each grain's liquid exactly (sum_b w_b (P_g - P_b) = 0), is the explicit
  // rate law for small h kappa S_b, and tends to the common linearised pressure (without
  // overshoot, the factor 2 sharing the bridge between its two grains) for large ones.
  f.sums.assign(2 * p.size(), 0.0);  // sum w_b P_b, sum w_b
  f.w.resize(b.size());
  for (std::size_t q = 0; q < b.size(); ++q) {
    const std::uint32_t i = b.i[q], j = b.j[q];
    const double R = liquid::pair_radius(p.radius[i], p.radius[j]);
    b.pressure[q] = named(p, i, j, [&] { return law.pressure(b.volume[q], b.gap[q], R); });
    f.w[q] = 1.0 / (1.0 + 2 * hk * std::max(0.0, law.pressure_slope(b.volume[q], b.gap[q], R)));
    f.sums[2 * i] += f.w[q] * b.pressure[q], f.sums[2 * i + 1] += f.w[q];
    f.sums[2 * j] += f.w[q] * b.pressure[q], f.sums[2 * j + 1] += f.w[q];
  }
}

void film_flow_changes(const BridgeSet& b, double hk, std::size_t n, FilmFlowScratch& f) {
  // Near rupture dP/dV turns flat or negative and the linearisation no longer bounds the
  // outflow. Each grain's flows are then slowed by one factor (so they still add to zero) until
  // no bridge gives more than a quarter of its volume to either of its grains in the step.
  f.dvi.resize(b.size());
  f.dvj.resize(b.size());
  f.slowdown.assign(n, 1.0);
  for (std::size_t q = 0; q < b.size(); ++q) {
    const std::uint32_t i = b.i[q], j = b.j[q];
    f.dvi[q] = hk * f.w[q] * (f.sums[2 * i] / f.sums[2 * i + 1] - b.pressure[q]);
    f.dvj[q] = hk * f.w[q] * (f.sums[2 * j] / f.sums[2 * j + 1] - b.pressure[q]);
    const double limit = 0.25 * b.volume[q];
    if (-f.dvi[q] > limit) f.slowdown[i] = std::min(f.slowdown[i], limit / -f.dvi[q]);
    if (-f.dvj[q] > limit) f.slowdown[j] = std::min(f.slowdown[j], limit / -f.dvj[q]);
  }
}

bool apply_film_flow(BridgeSet& b, const FilmFlowScratch& f) {
  bool negative = false;
  for (std::size_t q = 0; q < b.size(); ++q) {
    b.volume[q] += f.slowdown[b.i[q]] * f.dvi[q] + f.slowdown[b.j[q]] * f.dvj[q];
    negative = negative || !(b.volume[q] > 0);
  }
  return !negative;
}

void equalise_pressure_sets(std::span<const GatheredBridge> bridges, const liquid::BridgeLaw& law,
                            std::vector<double>& volume, std::vector<char>& drained) {
  // Newton on each set's common pressure P*, with volume changes (P* - P_b) / (dP/dV)_b that
  // add to zero in each set (plus what drained bridges released).
  const std::size_t m = bridges.size();
  // union-find over the grain ids
  std::vector<std::uint64_t> ids;
  for (const auto& e : bridges) ids.push_back(e.lo), ids.push_back(e.hi);
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  auto index = [&](std::uint64_t id) { return std::size_t(std::lower_bound(ids.begin(), ids.end(), id) - ids.begin()); };
  std::vector<std::size_t> parent(ids.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& e : bridges) {
    const std::size_t u = find(index(e.lo)), v = find(index(e.hi));
    if (u != v) parent[std::max(u, v)] = std::min(u, v);
  }
  std::vector<std::size_t> set_of(m);
  for (std::size_t q = 0; q < m; ++q) set_of[q] = find(index(bridges[q].lo));

  volume.resize(m);
  std::vector<double> pressure(m), slope(m), ceiling(m);
  auto evaluate = [&](std::size_t q) {
    pressure[q] = law.pressure(volume[q], bridges[q].gap, bridges[q].radius);
    slope[q] = law.pressure_slope(volume[q], bridges[q].gap, bridges[q].radius);
  };
  for (std::size_t q = 0; q < m; ++q) {
    volume[q] = bridges[q].volume;
    evaluate(q);
    ceiling[q] = law.table_volume_limit(bridges[q].radius);
  }
  // A bridge whose pressure does not rise with its volume (stretched close to rupture) cannot
  // be in equilibrium with the others: it drains into its set and ruptures. Its liquid is the
  // set's source in the first Newton step.
  std::vector<double> num(ids.size()), den(ids.size()), scale(ids.size()), source(ids.size());
  drained.assign(m, 0);
  {
    std::vector<char> has_stable(ids.size(), 0);
    for (std::size_t q = 0; q < m; ++q)
      if (slope[q] > 0) has_stable[set_of[q]] = 1;
    for (std::size_t q = 0; q < m; ++q)
      if (!(slope[q] > 0) && has_stable[set_of[q]]) {
        source[set_of[q]] += volume[q];
        drained[q] = 1;
        volume[q] = 0;
      }
  }
  for (int iteration = 0; iteration < 40; ++iteration) {
    std::fill(num.begin(), num.end(), 0.0);
    std::fill(den.begin(), den.end(), 0.0);
    for (std::size_t q = 0; q < m; ++q)
      if (slope[q] > 0) num[set_of[q]] += pressure[q] / slope[q], den[set_of[q]] += 1 / slope[q];
    // common pressure: sum_b (P* - P_b) / S_b = source
    auto target = [&](std::size_t set) { return (num[set] + source[set]) / den[set]; };
    double spread = 0;
    for (std::size_t q = 0; q < m; ++q) {
      if (!(slope[q] > 0)) continue;
      spread = std::max(spread, std::abs(pressure[q] - target(set_of[q])) / std::abs(target(set_of[q])));
    }
    if (spread < 1e-12 && iteration > 0) break;
    // Damping per set: no bridge loses more than 90 % of its volume in one Newton step or
    // leaves the range of the bridge table.
    std::fill(scale.begin(), scale.end(), 1.0);
    for (std::size_t q = 0; q < m; ++q) {
      if (!(slope[q] > 0)) continue;
      const double dv = (target(set_of[q]) - pressure[q]) / slope[q];
      while ((volume[q] + scale[set_of[q]] * dv <= 0.1 * volume[q] ||
              volume[q] + scale[set_of[q]] * dv >= ceiling[q]) && scale[set_of[q]] > 1e-6)
        scale[set_of[q]] *= 0.5;
    }
    for (std::size_t q = 0; q < m; ++q) {
      if (!(slope[q] > 0)) continue;
      const std::size_t set = set_of[q];
      volume[q] += scale[set] * (target(set) - pressure[q]) / slope[q];
      evaluate(q);
    }
    // what a damped step left of the source stays for the next one
    for (std::size_t set = 0; set < ids.size(); ++set) source[set] *= 1 - scale[set];
  }
  // Whatever a damped step left of a source goes to the set's bridges by their 1 / S share.
  std::fill(den.begin(), den.end(), 0.0);
  for (std::size_t q = 0; q < m; ++q)
    if (slope[q] > 0) den[set_of[q]] += 1 / slope[q];
  for (std::size_t q = 0; q < m; ++q) {
    const std::size_t set = set_of[q];
    if (source[set] > 0 && slope[q] > 0) volume[q] += source[set] * (1 / slope[q]) / den[set];
  }
}

void cap_volumes(const Particles& p, const liquid::BridgeLaw& law, BridgeSet& b, std::vector<double>& film_change) {
  for (std::size_t q = 0; q < b.size(); ++q) {
    const std::uint32_t i = b.i[q], j = b.j[q];
    const double vmax = law.max_volume(liquid::pair_radius(p.radius[i], p.radius[j]));
    if (!(b.volume[q] > vmax)) continue;
    const double excess = b.volume[q] - vmax;
    b.volume[q] = vmax;
    const double vi = share_of_first(excess, p.radius[i], p.radius[j]);
    film_change[i] += vi;
    film_change[j] += excess - vi;
  }
}

}  // namespace pendular
}  // namespace wetcd
