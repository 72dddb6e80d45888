#include "wetcd/packing/generator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <ostream>
#include <random>

#include "wetcd/contact/contact_detection.hpp"
#include "wetcd/contact/wall_shapes.hpp"
#include "wetcd/contact/nlgs_solver.hpp"
#include "wetcd/core/errors.hpp"

namespace wetcd::packing {

namespace {

double sphere_volume(double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; }

// Spheres placed so far, binned for the overlap test of random sequential addition.
class PlacementGrid {
 public:
  PlacementGrid(const Domain& d, double cell) : d_(d) {
    for (int a = 0; a < 3; ++a) {
      dims_[a] = std::max(1, int(d.length(a) / cell));
      dims_[a] = std::min(dims_[a], 256);
    }
    cells_.resize(std::size_t(dims_[0]) * dims_[1] * dims_[2]);
  }
  bool fits(const Vec3& x, double r, const std::vector<Vec3>& pos, const std::vector<double>& rad) const {
    int c[3];
    locate(x, c);
    for (int a2 = -1; a2 <= 1; ++a2)
      for (int a1 = -1; a1 <= 1; ++a1)
        for (int a0 = -1; a0 <= 1; ++a0) {
          int q[3] = {c[0] + a0, c[1] + a1, c[2] + a2};
          bool skip = false;
          for (int a = 0; a < 3; ++a) {
            if (d_.periodic[a]) q[a] = (q[a] + dims_[a]) % dims_[a];
            else if (q[a] < 0 || q[a] >= dims_[a]) skip = true;
          }
          if (skip) continue;
          for (std::uint32_t k : cells_[index(q)]) {
            const double dx = d_.minimum_image(0, pos[k].x - x.x), dy = d_.minimum_image(1, pos[k].y - x.y),
                         dz = d_.minimum_image(2, pos[k].z - x.z);
            const double reach = rad[k] + r;
            if (dx * dx + dy * dy + dz * dz < reach * reach) return false;
          }
        }
    return true;
  }
  void add(const Vec3& x, std::uint32_t k) {
    int c[3];
    locate(x, c);
    cells_[index(c)].push_back(k);
  }

 private:
  void locate(const Vec3& x, int c[3]) const {
    for (int a = 0; a < 3; ++a)
      c[a] = std::clamp(int(std::floor((x[a] - d_.lo[a]) / d_.length(a) * dims_[a])), 0, dims_[a] - 1);
  }
  std::size_t index(const int c[3]) const { return (std::size_t(c[2]) * dims_[1] + c[1]) * dims_[0] + c[0]; }
  Domain d_;
  int dims_[3];
  std::vector<std::vector<std::uint32_t>> cells_;
};

}  // namespace

Packing generate_packing(const scene::GenerateSpec& spec, const Domain& domain, const std::vector<Wall>& walls_in,
                         const std::string& scene_file, std::ostream* log) {
  const std::string where = scene_file + ": key 'particles.generate': ";
  std::mt19937_64 rng(spec.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Packing out;
  const std::size_t n = spec.count;
  out.radius.resize(n);
  for (auto& r : out.radius) r = spec.radius + (spec.radius_max - spec.radius) * unit(rng);
  // Largest first: random sequential addition fills best that way.
  std::sort(out.radius.begin(), out.radius.end(), std::greater<>());

  // Along an axis where the domain is periodic and the region spans it, placement wraps;
  // elsewhere the spheres stay inside the region.
  bool wraps[3];
  for (int a = 0; a < 3; ++a)
    wraps[a] = domain.periodic[a] && spec.region_min[a] <= domain.lo[a] && spec.region_max[a] >= domain.hi[a];

  PlacementGrid grid(domain, 2 * spec.radius_max);
  out.position.reserve(n);
  const std::uint64_t attempts_per_sphere = 20000;
  for (std::size_t k = 0; k < n; ++k) {
    const double r = out.radius[k];
    bool placed = false;
    for (std::uint64_t t = 0; t < attempts_per_sphere && !placed; ++t) {
      Vec3 x;
      for (int a = 0; a < 3; ++a) {
        const double lo = wraps[a] ? spec.region_min[a] : spec.region_min[a] + r;
        const double hi = wraps[a] ? spec.region_max[a] : spec.region_max[a] - r;
        x[a] = lo + (hi - lo) * unit(rng);
        if (hi < lo) throw InputError(where + "radius " + std::to_string(r) + " does not fit into the region");
      }
      bool inside = true;
      // on every wall's side (its shape's gap: a plane's dot(x - point, normal) - r >= 0 is
      // dot(...) >= r exactly; an annulus does not hold the grains beyond its edges)
      for (const Wall& w : walls_in) inside = inside && wall_shapes()[w.shape].gap(w, x, r) >= 0;
      if (!inside || !grid.fits(x, r, out.position, out.radius)) continue;
      grid.add(x, std::uint32_t(k));
      out.position.push_back(x);
      placed = true;
    }
    if (!placed)
      throw InputError(where + "random sequential addition placed only " + std::to_string(k) + " of " +
                       std::to_string(n) + " spheres; lower count or radius and use solid_fraction to grow them");
  }

  double region_volume = 1;
  for (int a = 0; a < 3; ++a) region_volume *= spec.region_max[a] - spec.region_min[a];
  double grain_volume = 0;
  for (double r : out.radius) grain_volume += sphere_volume(r);
  out.solid_fraction = grain_volume / region_volume;
  if (spec.solid_fraction <= 0) return out;

  if (spec.solid_fraction <= out.solid_fraction) {
    const double f = std::cbrt(spec.solid_fraction / out.solid_fraction);
    for (auto& r : out.radius) r *= f;
    out.solid_fraction = spec.solid_fraction;
    return out;
  }

  // Growth by quasi-static frictionless projections. Unit density and dt = 1: the gap term
  // then moves each overlapping pair apart by its overlap in one step.
  Particles p;
  p.resize(n);
  p.owned = n;
  for (std::size_t k = 0; k < n; ++k) p.id[k] = k;
  std::vector<Wall> walls = walls_in;
  for (Wall& w : walls) {
    w.control = Wall::Control::Kinematic;  // held in place while the packing is made
    w.velocity = {};
    w.angular_velocity = 0;
    w.friction = 0;
  }
  // A region smaller than the domain along an axis acts as a pair of frictionless walls.
  for (int a = 0; a < 3; ++a) {
    if (wraps[a]) continue;
    for (int side = 0; side < 2; ++side) {
      Wall w;
      w.name = "region";
      w.normal[a] = side == 0 ? 1.0 : -1.0;
      w.point[a] = side == 0 ? spec.region_min[a] : spec.region_max[a];
      walls.push_back(w);
    }
  }
  ContactDetection detection(domain);
  NlgsSolver solver;
  NlgsParameters prm;
  prm.dt = 1.0;
  prm.friction = 0.0;
  prm.tolerance = 1e-4;
  prm.max_iterations = 200;
  // the growth's own solve: a packing does not change with the scene's solver.* keys
  prm.seed = 12345;
  prm.block_size = 128;
  ContactSet contacts, next;
  WallContactSet wall_contacts, next_walls;
  std::vector<double> scale(n, 1.0);
  double factor = 1.0;  // common growth factor of all radii
  const double target_factor = std::cbrt(spec.solid_fraction / out.solid_fraction);
  const double rmin = spec.radius * target_factor;
  const double tolerance = spec.overlap_tolerance * rmin;

  auto project = [&](std::uint64_t step) {
    for (std::size_t k = 0; k < n; ++k) {
      const double r = out.radius[k] * factor;
      p.radius[k] = r;
      p.inv_mass[k] = 1.0 / sphere_volume(r);
      p.inv_inertia[k] = p.inv_mass[k] / (0.4 * r * r);
      p.vx[k] = p.vy[k] = p.vz[k] = p.wx[k] = p.wy[k] = p.wz[k] = 0;
    }
    detection.detect(p, walls, 0.05 * rmin, contacts, wall_contacts, next, next_walls);
    std::swap(contacts, next);
    std::swap(wall_contacts, next_walls);
    solver.solve(p, walls, contacts, wall_contacts, prm, step);
    for (std::size_t k = 0; k < n; ++k) {
      p.x[k] = domain.wrap(0, p.x[k] + p.vx[k]);
      p.y[k] = domain.wrap(1, p.y[k] + p.vy[k]);
      p.z[k] = domain.wrap(2, p.z[k] + p.vz[k]);
    }
    return detection.max_overlap(p, walls, contacts, wall_contacts);
  };

  for (std::size_t k = 0; k < n; ++k) {
    p.x[k] = out.position[k].x;
    p.y[k] = out.position[k].y;
    p.z[k] = out.position[k].z;
  }
  const std::uint64_t max_steps = 200000;
  std::uint64_t step = 0;
  double overlap = 0;
  while (factor < target_factor) {
    factor = std::min(target_factor, factor * (1.0 + spec.growth_rate));
    overlap = project(step++);
    if (log && step % 200 == 0) {
      *log << "packing: growth step " << step << ", solid fraction "
           << out.solid_fraction * factor * factor * factor << ", max overlap " << overlap / rmin << " R\n";
    }
    if (step > max_steps) break;
  }
  out.growth_steps = step;
  // The impulses of the last growth step remain as warm start; project until the overlaps
  // are gone. Overlaps that do not shrink mean the packing is jammed below the target.
  double best = overlap;
  std::uint64_t stalled = 0;
  while (overlap > tolerance && step < max_steps) {
    overlap = project(step++);
    ++out.relaxation_steps;
    if (overlap < 0.99 * best) {
      best = overlap;
      stalled = 0;
    } else if (++stalled > 2000) {
      break;
    }
  }
  // project() measures the pairs it solved; a step that moves grains far (a jammed packing whose
  // solve stops at its cap) overlaps pairs that were apart (0.36 R at solid fraction 0.64 on 100
  // grains, reported as 0). All pairs are measured before the packing is accepted, and the
  // relaxation goes on while they overlap.
  if (overlap <= tolerance) {
    ContactDetection all_pairs(domain);
    auto measure = [&] {
      ContactSet none, found;
      WallContactSet no_walls, found_walls;
      all_pairs.detect(p, walls, 0.05 * rmin, none, no_walls, found, found_walls);
      return all_pairs.max_overlap(p, walls, found, found_walls);
    };
    overlap = measure();
    best = overlap;
    stalled = 0;
    while (overlap > tolerance && step < max_steps) {
      project(step++);
      ++out.relaxation_steps;
      overlap = measure();
      if (overlap < 0.99 * best) {
        best = overlap;
        stalled = 0;
      } else if (++stalled > 2000) {
        break;
      }
    }
  }
  if (overlap > tolerance)
    throw InputError(where + "solid_fraction " + std::to_string(spec.solid_fraction) +
                     " not reached without overlap (overlaps stay at " + std::to_string(overlap / rmin) +
                     " R); the packing jams below it");
  for (std::size_t k = 0; k < n; ++k) {
    out.position[k] = {p.x[k], p.y[k], p.z[k]};
    out.radius[k] *= factor;
  }
  out.max_overlap = overlap;
  double v = 0;
  for (double r : out.radius) v += sphere_volume(r);
  out.solid_fraction = v / region_volume;
  if (log) *log << "packing: " << n << " grains, solid fraction " << out.solid_fraction << " after "
                << out.growth_steps << " growth and " << out.relaxation_steps << " relaxation steps, max overlap "
                << overlap / rmin << " R\n";
  return out;
}

}  // namespace wetcd::packing
