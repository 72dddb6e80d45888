#include "wetcd/contact/nlgs_solver.hpp"

#include <algorithm>
#include <cmath>

namespace wetcd {

namespace {

std::uint64_t splitmix64(std::uint64_t& s) {
  std::uint64_t z = (s += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

struct Sums {
  double change = 0, total = 0;
};

// One grain-grain contact. Velocities are read, the local problem solved, and the impulse
// increment applied to both grains at once (Gauss-Seidel).
inline void relax_pair(Particles& p, ContactSet& c, std::size_t k, double inv_dt, double mu, Sums& s) {
  const std::uint32_t i = c.i[k], j = c.j[k];
  const double nx = c.nx[k], ny = c.ny[k], nz = c.nz[k];
  const double ri = p.radius[i], rj = p.radius[j];
  // relative velocity of the contact points: u = v_j - v_i - (R_j w_j + R_i w_i) x n
  const double ax = rj * p.wx[j] + ri * p.wx[i], ay = rj * p.wy[j] + ri * p.wy[i], az = rj * p.wz[j] + ri * p.wz[i];
  const double ux = p.vx[j] - p.vx[i] - (ay * nz - az * ny);
  const double uy = p.vy[j] - p.vy[i] - (az * nx - ax * nz);
  const double uz = p.vz[j] - p.vz[i] - (ax * ny - ay * nx);
  const double un = ux * nx + uy * ny + uz * nz;
  const double r0x = c.rx[k], r0y = c.ry[k], r0z = c.rz[k];
  const double rn0 = r0x * nx + r0y * ny + r0z * nz;
  // Signorini with the gap term: the normal velocity that closes the gap exactly in one step.
  const double rn = std::max(0.0, rn0 - (un + c.gap[k] * inv_dt) * c.inv_an[k]);
  // Sticking trial, projected onto the Coulomb disc.
  const double inv_at = c.inv_at[k];
  double tx = (r0x - rn0 * nx) - (ux - un * nx) * inv_at;
  double ty = (r0y - rn0 * ny) - (uy - un * ny) * inv_at;
  double tz = (r0z - rn0 * nz) - (uz - un * nz) * inv_at;
  const double t2 = tx * tx + ty * ty + tz * tz, bound = mu * rn;
  if (t2 > bound * bound) {
    const double scale = bound / std::sqrt(t2);
    tx *= scale;
    ty *= scale;
    tz *= scale;
  }
  const double rx = rn * nx + tx, ry = rn * ny + ty, rz = rn * nz + tz;
  const double dx = rx - r0x, dy = ry - r0y, dz = rz - r0z;
  c.rx[k] = rx;
  c.ry[k] = ry;
  c.rz[k] = rz;
  const double mi = p.inv_mass[i], mj = p.inv_mass[j];
  p.vx[i] -= mi * dx;
  p.vy[i] -= mi * dy;
  p.vz[i] -= mi * dz;
  p.vx[j] += mj * dx;
  p.vy[j] += mj * dy;
  p.vz[j] += mj * dz;
  // both grains turn by -I^-1 R (n x dr)
  const double cx = ny * dz - nz * dy, cy = nz * dx - nx * dz, cz = nx * dy - ny * dx;
  const double si = p.inv_inertia[i] * ri, sj = p.inv_inertia[j] * rj;
  p.wx[i] -= si * cx;
  p.wy[i] -= si * cy;
  p.wz[i] -= si * cz;
  p.wx[j] -= sj * cx;
  p.wy[j] -= sj * cy;
  p.wz[j] -= sj * cz;
  s.change += std::abs(dx) + std::abs(dy) + std::abs(dz);
  s.total += std::abs(rx) + std::abs(ry) + std::abs(rz);
}

// One grain-wall contact; the wall is body i with velocity along its normal only.
inline void relax_wall(Particles& p, const std::vector<Wall>& walls, WallContactSet& c, std::size_t k,
                       double inv_dt, const double* wall_mu, const double* wall_inv_mass, double* wall_vn,
                       Sums& s) {
  const std::uint32_t w = c.wall[k], j = c.particle[k];
  const Wall& wall = walls[w];
  const double nx = wall.normal.x, ny = wall.normal.y, nz = wall.normal.z;
  const double rj = p.radius[j];
  // wall velocity: prescribed tangential part plus its (possibly free) normal part
  const double vt = dot(wall.velocity, wall.normal);
  const double vwx = wall.velocity.x + (wall_vn[w] - vt) * nx;
  const double vwy = wall.velocity.y + (wall_vn[w] - vt) * ny;
  const double vwz = wall.velocity.z + (wall_vn[w] - vt) * nz;
  const double ax = rj * p.wx[j], ay = rj * p.wy[j], az = rj * p.wz[j];
  const double ux = p.vx[j] - vwx - (ay * nz - az * ny);
  const double uy = p.vy[j] - vwy - (az * nx - ax * nz);
  const double uz = p.vz[j] - vwz - (ax * ny - ay * nx);
  const double un = ux * nx + uy * ny + uz * nz;
  const double r0x = c.rx[k], r0y = c.ry[k], r0z = c.rz[k];
  const double rn0 = r0x * nx + r0y * ny + r0z * nz;
  const double rn = std::max(0.0, rn0 - (un + c.gap[k] * inv_dt) * c.inv_an[k]);
  const double inv_at = c.inv_at[k];
  double tx = (r0x - rn0 * nx) - (ux - un * nx) * inv_at;
  double ty = (r0y - rn0 * ny) - (uy - un * ny) * inv_at;
  double tz = (r0z - rn0 * nz) - (uz - un * nz) * inv_at;
  const double t2 = tx * tx + ty * ty + tz * tz, bound = wall_mu[w] * rn;
  if (t2 > bound * bound) {
    const double scale = bound / std::sqrt(t2);
    tx *= scale;
    ty *= scale;
    tz *= scale;
  }
  const double rx = rn * nx + tx, ry = rn * ny + ty, rz = rn * nz + tz;
  const double dx = rx - r0x, dy = ry - r0y, dz = rz - r0z;
  c.rx[k] = rx;
  c.ry[k] = ry;
  c.rz[k] = rz;
  const double mj = p.inv_mass[j];
  p.vx[j] += mj * dx;
  p.vy[j] += mj * dy;
  p.vz[j] += mj * dz;
  const double cx = ny * dz - nz * dy, cy = nz * dx - nx * dz, cz = nx * dy - ny * dx;
  const double sj = p.inv_inertia[j] * rj;
  p.wx[j] -= sj * cx;
  p.wy[j] -= sj * cy;
  p.wz[j] -= sj * cz;
  wall_vn[w] -= wall_inv_mass[w] * (dx * nx + dy * ny + dz * nz);
  s.change += std::abs(dx) + std::abs(dy) + std::abs(dz);
  s.total += std::abs(rx) + std::abs(ry) + std::abs(rz);
}

}  // namespace

NlgsReport NlgsSolver::solve(Particles& p, std::vector<Wall>& walls, ContactSet& c, WallContactSet& w,
                             const NlgsParameters& prm, std::uint64_t step) {
  const double inv_dt = 1.0 / prm.dt;
  const std::size_t nw = walls.size();
  wall_vn_.resize(nw);
  wall_inv_mass_.resize(nw);
  wall_mu_.resize(nw);
  for (std::size_t k = 0; k < nw; ++k) {
    wall_vn_[k] = dot(walls[k].velocity, walls[k].normal);
    wall_inv_mass_[k] = walls[k].inv_mass();
    wall_mu_[k] = walls[k].friction;
  }

  // Warm start: the previous step's impulses act on the free velocities.
  for (std::size_t k = 0; k < c.size(); ++k) {
    const std::uint32_t i = c.i[k], j = c.j[k];
    const double dx = c.rx[k], dy = c.ry[k], dz = c.rz[k];
    if (dx == 0 && dy == 0 && dz == 0) continue;
    const double nx = c.nx[k], ny = c.ny[k], nz = c.nz[k];
    p.vx[i] -= p.inv_mass[i] * dx;
    p.vy[i] -= p.inv_mass[i] * dy;
    p.vz[i] -= p.inv_mass[i] * dz;
    p.vx[j] += p.inv_mass[j] * dx;
    p.vy[j] += p.inv_mass[j] * dy;
    p.vz[j] += p.inv_mass[j] * dz;
    const double cx = ny * dz - nz * dy, cy = nz * dx - nx * dz, cz = nx * dy - ny * dx;
    const double si = p.inv_inertia[i] * p.radius[i], sj = p.inv_inertia[j] * p.radius[j];
    p.wx[i] -= si * cx;
    p.wy[i] -= si * cy;
    p.wz[i] -= si * cz;
    p.wx[j] -= sj * cx;
    p.wy[j] -= sj * cy;
    p.wz[j] -= sj * cz;
  }
  for (std::size_t k = 0; k < w.size(); ++k) {
    const std::uint32_t j = w.particle[k];
    const Vec3 n = walls[w.wall[k]].normal;
    const double dx = w.rx[k], dy = w.ry[k], dz = w.rz[k];
    p.vx[j] += p.inv_mass[j] * dx;
    p.vy[j] += p.inv_mass[j] * dy;
    p.vz[j] += p.inv_mass[j] * dz;
    const double cx = n.y * dz - n.z * dy, cy = n.z * dx - n.x * dz, cz = n.x * dy - n.y * dx;
    const double sj = p.inv_inertia[j] * p.radius[j];
    p.wx[j] -= sj * cx;
    p.wy[j] -= sj * cy;
    p.wz[j] -= sj * cz;
    wall_vn_[w.wall[k]] -= wall_inv_mass_[w.wall[k]] * (dx * n.x + dy * n.y + dz * n.z);
  }

  NlgsReport report;
  const std::size_t m = c.size(), mw = w.size();
  if (m + mw == 0) {
    report.converged = true;
  } else {
    const std::size_t bs = prm.block_size;
    const std::size_t pair_blocks = (m + bs - 1) / bs, wall_blocks = (mw + bs - 1) / bs;
    blocks_.resize(pair_blocks + wall_blocks);
    for (std::uint32_t b = 0; b < blocks_.size(); ++b) blocks_[b] = b;
    for (std::uint64_t it = 1; it <= prm.max_iterations; ++it) {
      // A fresh seeded shuffle of the blocks for every sweep: a function of (seed, step,
      // sweep) only, so that a restart repeats it exactly.
      std::uint64_t state = prm.seed ^ (step * 0x9e3779b97f4a7c15ull) ^ (it * 0xc2b2ae3d27d4eb4full);
      for (std::size_t b = blocks_.size(); b > 1; --b) std::swap(blocks_[b - 1], blocks_[splitmix64(state) % b]);
      Sums sums;
      for (const std::uint32_t b : blocks_) {
        if (b < pair_blocks) {
          const std::size_t end = std::min(m, (b + 1) * bs);
          for (std::size_t k = b * bs; k < end; ++k) relax_pair(p, c, k, inv_dt, prm.friction, sums);
        } else {
          const std::size_t first = (b - pair_blocks) * bs, end = std::min(mw, first + bs);
          for (std::size_t k = first; k < end; ++k)
            relax_wall(p, walls, w, k, inv_dt, wall_mu_.data(), wall_inv_mass_.data(), wall_vn_.data(), sums);
        }
      }
      report.iterations = it;
      report.contact_updates += m + mw;
      report.residual = sums.total > 0 ? sums.change / sums.total : 0.0;
      if (!(report.residual == report.residual)) break;  // NaN: the caller reports the breakdown
      if (report.residual <= prm.tolerance) {
        report.converged = true;
        break;
      }
    }
  }
  for (std::size_t k = 0; k < nw; ++k) {
    Wall& wall = walls[k];
    if (wall.control == Wall::Control::Stress)
      wall.velocity = wall.velocity + (wall_vn_[k] - dot(wall.velocity, wall.normal)) * wall.normal;
    wall.force = {};
  }
  // Force the grains exert on each wall over the step.
  for (std::size_t k = 0; k < mw; ++k)
    walls[w.wall[k]].force = walls[w.wall[k]].force - (1.0 / prm.dt) * Vec3{w.rx[k], w.ry[k], w.rz[k]};
  return report;
}

}  // namespace wetcd
