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

using Sums = SweepSums;

// The exact local solution of one contact, given the relative velocity u of the contact
// points (with the current impulse r0 applied): the normal impulse that makes u_n = -gap/dt,
// projected onto r_n >= -cohesion (Signorini with the gap term, shifted by a liquid bridge's
// cohesive impulse: a separated bridged pair that does not close its gap gets exactly the
// attraction -cohesion), then the sticking tangential trial, projected onto the Coulomb disc
// |r_t| <= mu (r_n + cohesion). Returns the new impulse in r.
inline void solve_local(const double u[3], const double n[3], const double r0[3], double gap_velocity,
                        double inv_an, double inv_at, double mu, double cohesion, double r[3]) {
  const double un = u[0] * n[0] + u[1] * n[1] + u[2] * n[2];
  const double rn0 = r0[0] * n[0] + r0[1] * n[1] + r0[2] * n[2];
  const double rn = std::max(-cohesion, rn0 - (un + gap_velocity) * inv_an);
  double t[3];
  for (int a = 0; a < 3; ++a) t[a] = (r0[a] - rn0 * n[a]) - (u[a] - un * n[a]) * inv_at;
  const double t2 = t[0] * t[0] + t[1] * t[1] + t[2] * t[2], bound = mu * (rn + cohesion);
  const double scale = t2 > bound * bound ? bound / std::sqrt(t2) : 1.0;
  for (int a = 0; a < 3; ++a) r[a] = rn * n[a] + scale * t[a];
}

// The relative velocity of the contact points of pair (i, j) with normal n from i to j:
// u = v_j - v_i - (R_j w_j + R_i w_i) x n.
inline void pair_velocity(const Particles& p, std::uint32_t i, std::uint32_t j, const double n[3], double u[3]) {
  const double ri = p.radius[i], rj = p.radius[j];
  const double ax = rj * p.wx[j] + ri * p.wx[i], ay = rj * p.wy[j] + ri * p.wy[i], az = rj * p.wz[j] + ri * p.wz[i];
  u[0] = p.vx[j] - p.vx[i] - (ay * n[2] - az * n[1]);
  u[1] = p.vy[j] - p.vy[i] - (az * n[0] - ax * n[2]);
  u[2] = p.vz[j] - p.vz[i] - (ax * n[1] - ay * n[0]);
}

// The same for grain j on a wall (body i) whose normal velocity is wall_vn: the wall moves with
// its prescribed tangential velocity plus that (possibly free) normal part.
inline void wall_velocity(const Particles& p, const Wall& wall, double wall_vn, std::uint32_t j, const double n[3],
                          double u[3]) {
  const double rj = p.radius[j];
  const double vn_extra = wall_vn - dot(wall.velocity, wall.normal);
  const double vw[3] = {wall.velocity.x + vn_extra * n[0], wall.velocity.y + vn_extra * n[1],
                        wall.velocity.z + vn_extra * n[2]};
  const double ax = rj * p.wx[j], ay = rj * p.wy[j], az = rj * p.wz[j];
  u[0] = p.vx[j] - vw[0] - (ay * n[2] - az * n[1]);
  u[1] = p.vy[j] - vw[1] - (az * n[0] - ax * n[2]);
  u[2] = p.vz[j] - vw[2] - (ax * n[1] - ay * n[0]);
}

// The velocity errors of one contact (struct Violation, before the scaling by dt / R_min):
// normal, from Signorini with the gap term directly (exact, no Delassus entry where the contact
// interpenetrates); friction, W_tt |r'_t - r_t| with r' the exact local solution.
inline void local_error(const double u[3], const double n[3], const double r0[3], double gap_velocity,
                        double inv_an, double inv_at, double mu, double cohesion, double& normal, double& friction) {
  const double un = u[0] * n[0] + u[1] * n[1] + u[2] * n[2];
  const double rn0 = r0[0] * n[0] + r0[1] * n[1] + r0[2] * n[2];
  const double opening = un + gap_velocity;  // >= 0 required; > 0 only without force
  normal = opening < 0 ? -opening : std::max(0.0, std::min(opening, (rn0 + cohesion) / inv_an));
  double r[3];
  solve_local(u, n, r0, gap_velocity, inv_an, inv_at, mu, cohesion, r);
  const double drn = (r[0] * n[0] + r[1] * n[1] + r[2] * n[2]) - rn0;
  double d2 = 0;
  for (int a = 0; a < 3; ++a) {
    const double d = (r[a] - r0[a]) - drn * n[a];
    d2 += d * d;
  }
  friction = std::sqrt(d2) / inv_at;
}

// Applies the impulse increment dr at the contact point -R n of grain j (and, for a pair,
// -dr at +R n of grain i: both turn by -I^-1 R (n x dr)).
inline void push_grain(Particles& p, std::uint32_t j, double sign, const double n[3], const double dr[3]) {
  const double m = p.inv_mass[j], s = p.inv_inertia[j] * p.radius[j];
  p.vx[j] += sign * m * dr[0];
  p.vy[j] += sign * m * dr[1];
  p.vz[j] += sign * m * dr[2];
  p.wx[j] -= s * (n[1] * dr[2] - n[2] * dr[1]);
  p.wy[j] -= s * (n[2] * dr[0] - n[0] * dr[2]);
  p.wz[j] -= s * (n[0] * dr[1] - n[1] * dr[0]);
}

inline void accumulate(const double r[3], const double dr[3], Sums& s) {
  s.change += std::abs(dr[0]) + std::abs(dr[1]) + std::abs(dr[2]);
  s.total += std::abs(r[0]) + std::abs(r[1]) + std::abs(r[2]);
}

// One grain-grain contact, Gauss-Seidel: read velocities, solve, apply to both grains at once.
inline void relax_pair(Particles& p, ContactSet& c, std::size_t k, double inv_dt, double mu, Sums& s) {
  const std::uint32_t i = c.i[k], j = c.j[k];
  const double n[3] = {c.nx[k], c.ny[k], c.nz[k]};
  double u[3];
  pair_velocity(p, i, j, n, u);
  const double r0[3] = {c.rx[k], c.ry[k], c.rz[k]};
  double r[3];
  solve_local(u, n, r0, c.gap[k] * inv_dt, c.inv_an[k], c.inv_at[k], mu, c.cohesion[k], r);
  const double dr[3] = {r[0] - r0[0], r[1] - r0[1], r[2] - r0[2]};
  c.rx[k] = r[0];
  c.ry[k] = r[1];
  c.rz[k] = r[2];
  push_grain(p, i, -1.0, n, dr);
  push_grain(p, j, 1.0, n, dr);
  accumulate(r, dr, s);
}

// One grain-wall contact; the wall is body i, moving along its normal only.
inline void relax_wall(Particles& p, const std::vector<Wall>& walls, WallContactSet& c, std::size_t k,
                       double inv_dt, const double* wall_mu, const double* wall_inv_mass, double* wall_vn,
                       Sums& s) {
  const std::uint32_t w = c.wall[k], j = c.particle[k];
  const Wall& wall = walls[w];
  const double n[3] = {wall.normal.x, wall.normal.y, wall.normal.z};
  double u[3];
  wall_velocity(p, wall, wall_vn[w], j, n, u);
  const double r0[3] = {c.rx[k], c.ry[k], c.rz[k]};
  double r[3];
  solve_local(u, n, r0, c.gap[k] * inv_dt, c.inv_an[k], c.inv_at[k], wall_mu[w], 0.0, r);
  const double dr[3] = {r[0] - r0[0], r[1] - r0[1], r[2] - r0[2]};
  c.rx[k] = r[0];
  c.ry[k] = r[1];
  c.rz[k] = r[2];
  push_grain(p, j, 1.0, n, dr);
  wall_vn[w] -= wall_inv_mass[w] * (dr[0] * n[0] + dr[1] * n[1] + dr[2] * n[2]);
  accumulate(r, dr, s);
}

}  // namespace

void NlgsSolver::begin(Particles& p, const std::vector<Wall>& walls, const ContactSet& c, const WallContactSet& w) {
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
    const double dr[3] = {c.rx[k], c.ry[k], c.rz[k]};
    if (dr[0] == 0 && dr[1] == 0 && dr[2] == 0) continue;
    const double n[3] = {c.nx[k], c.ny[k], c.nz[k]};
    push_grain(p, c.i[k], -1.0, n, dr);
    push_grain(p, c.j[k], 1.0, n, dr);
  }
  for (std::size_t k = 0; k < w.size(); ++k) {
    const Vec3 wn = walls[w.wall[k]].normal;
    const double n[3] = {wn.x, wn.y, wn.z};
    const double dr[3] = {w.rx[k], w.ry[k], w.rz[k]};
    push_grain(p, w.particle[k], 1.0, n, dr);
    wall_vn_[w.wall[k]] -= wall_inv_mass_[w.wall[k]] * (dr[0] * n[0] + dr[1] * n[1] + dr[2] * n[2]);
  }
}

SweepSums NlgsSolver::sweep(Particles& p, const std::vector<Wall>& walls, ContactSet& c, WallContactSet& w,
                            const NlgsParameters& prm, std::uint64_t step, std::uint64_t it) {
  const double inv_dt = 1.0 / prm.dt;
  const std::size_t m = c.size(), mw = w.size();
  const std::size_t bs = prm.block_size;
  const std::size_t pair_blocks = (m + bs - 1) / bs, wall_blocks = (mw + bs - 1) / bs;
  blocks_.resize(pair_blocks + wall_blocks);
  for (std::uint32_t b = 0; b < blocks_.size(); ++b) blocks_[b] = b;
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
  return sums;
}

void NlgsSolver::finish(std::vector<Wall>& walls, const WallContactSet& w, double dt) const {
  for (std::size_t k = 0; k < walls.size(); ++k) {
    Wall& wall = walls[k];
    if (wall.control == Wall::Control::Stress)
      wall.velocity = wall.velocity + (wall_vn_[k] - dot(wall.velocity, wall.normal)) * wall.normal;
    wall.force = {};
  }
  for (std::size_t k = 0; k < w.size(); ++k)
    walls[w.wall[k]].force = walls[w.wall[k]].force - (1.0 / dt) * Vec3{w.rx[k], w.ry[k], w.rz[k]};
}

Violation NlgsSolver::violation(const Particles& p, const std::vector<Wall>& walls, const ContactSet& c,
                                const WallContactSet& w, const NlgsParameters& prm) const {
  const double inv_dt = 1.0 / prm.dt;
  // maxima of the velocity errors over R_min; the factor dt is applied once at the end (a
  // positive factor keeps the maximum: rounding is monotone)
  double normal = 0, friction = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const std::uint32_t i = c.i[k], j = c.j[k];
    const double n[3] = {c.nx[k], c.ny[k], c.nz[k]};
    double u[3];
    pair_velocity(p, i, j, n, u);
    const double r0[3] = {c.rx[k], c.ry[k], c.rz[k]};
    double en, et;
    local_error(u, n, r0, c.gap[k] * inv_dt, c.inv_an[k], c.inv_at[k], prm.friction, c.cohesion[k], en, et);
    const double inv_r = 1.0 / std::min(p.radius[i], p.radius[j]);
    normal = std::max(normal, en * inv_r);
    friction = std::max(friction, et * inv_r);
  }
  for (std::size_t k = 0; k < w.size(); ++k) {
    const std::uint32_t wi = w.wall[k], j = w.particle[k];
    const Wall& wall = walls[wi];
    const double n[3] = {wall.normal.x, wall.normal.y, wall.normal.z};
    double u[3];
    wall_velocity(p, wall, wall_vn_[wi], j, n, u);
    const double r0[3] = {w.rx[k], w.ry[k], w.rz[k]};
    double en, et;
    local_error(u, n, r0, w.gap[k] * inv_dt, w.inv_an[k], w.inv_at[k], wall_mu_[wi], 0.0, en, et);
    const double inv_r = 1.0 / p.radius[j];
    normal = std::max(normal, en * inv_r);
    friction = std::max(friction, et * inv_r);
  }
  return {prm.dt * normal, prm.dt * friction};
}

NlgsReport NlgsSolver::solve(Particles& p, std::vector<Wall>& walls, ContactSet& c, WallContactSet& w,
                             const NlgsParameters& prm, std::uint64_t step) {
  begin(p, walls, c, w);
  NlgsReport report;
  const bool by_violation = prm.criterion == StopCriterion::Violation;
  if (c.size() + w.size() == 0) report.converged = report.violation_measured = true;
  for (std::uint64_t it = 1; it <= prm.max_iterations && !report.converged; ++it) {
    const Sums sums = sweep(p, walls, c, w, prm, step, it);
    report.iterations = it;
    report.contact_updates += c.size() + w.size();
    report.residual = sums.total > 0 ? sums.change / sums.total : 0.0;
    if (!(report.residual == report.residual)) break;  // NaN: the caller reports the breakdown
    const bool last = it == prm.max_iterations;
    if (!by_violation) report.converged = report.residual <= prm.tolerance;
    if (by_violation ? it % prm.check_every == 0 || last : prm.measure_violation && (report.converged || last)) {
      report.violation = violation(p, walls, c, w, prm);
      report.violation_measured = true;
      ++report.checks;
      if (by_violation) report.converged = report.violation.largest() <= prm.violation_tolerance;
    }
  }
  report.capped = !report.converged && report.iterations == prm.max_iterations;
  finish(walls, w, prm.dt);
  return report;
}

}  // namespace wetcd
