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

// The bounds of the local solve applied to a trial impulse z (the same cone as solve_local's):
// r_n = max(-cohesion, z_n), then the tangential part clamped to the disc mu (r_n + cohesion).
inline void project(const double z[3], const double n[3], double mu, double cohesion, double r[3]) {
  const double zn = z[0] * n[0] + z[1] * n[1] + z[2] * n[2];
  const double rn = std::max(-cohesion, zn);
  double t[3];
  for (int a = 0; a < 3; ++a) t[a] = z[a] - zn * n[a];
  const double t2 = t[0] * t[0] + t[1] * t[1] + t[2] * t[2], bound = mu * (rn + cohesion);
  const double scale = t2 > bound * bound ? bound / std::sqrt(t2) : 1.0;
  for (int a = 0; a < 3; ++a) r[a] = rn * n[a] + scale * t[a];
}

// Over-relaxation (solver.relaxation w != 1): the local solution's increment times w, projected
// back onto the bounds.
inline void over_relax(const double r0[3], const double n[3], double w, double mu, double cohesion, double r[3]) {
  const double z[3] = {r0[0] + w * (r[0] - r0[0]), r0[1] + w * (r[1] - r0[1]), r0[2] + w * (r[2] - r0[2])};
  project(z, n, mu, cohesion, r);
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
// its prescribed tangential velocity plus that (possibly free) normal part, plus vr, its velocity
// at the contact from its rotation (exact zeros for a wall that does not turn: x - 0 is x).
inline void wall_velocity(const Particles& p, const Wall& wall, double wall_vn, std::uint32_t j, const double n[3],
                          const double vr[2], double u[3]) {
  const double rj = p.radius[j];
  const double vn_extra = wall_vn - dot(wall.velocity, wall.normal);
  const double vw[3] = {wall.velocity.x + vn_extra * n[0], wall.velocity.y + vn_extra * n[1],
                        wall.velocity.z + vn_extra * n[2]};
  const double ax = rj * p.wx[j], ay = rj * p.wy[j], az = rj * p.wz[j];
  u[0] = p.vx[j] - vw[0] - vr[0] - (ay * n[2] - az * n[1]);
  u[1] = p.vy[j] - vw[1] - vr[1] - (az * n[0] - ax * n[2]);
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

// What a sweep does besides plain NLGS, fixed at compile time so that plain NLGS keeps its loop:
// kRelaxed over-relaxes (w), kSquares keeps the change d of each contact (3 doubles at d) and
// sums |d|^2 into s.a (nncg).
struct SweepExtras {
  double w = 1;
  double* d = nullptr;
};

template <bool kRelaxed, bool kSquares>
inline void finish_relax(const double r0[3], const double n[3], double mu, double cohesion, const SweepExtras& x,
                         std::size_t slot, double r[3], double dr[3], Sums& s) {
  if constexpr (kRelaxed) over_relax(r0, n, x.w, mu, cohesion, r);
  for (int a = 0; a < 3; ++a) dr[a] = r[a] - r0[a];
  if constexpr (kSquares) {
    for (int a = 0; a < 3; ++a) x.d[3 * slot + a] = dr[a];
    s.a += dr[0] * dr[0] + dr[1] * dr[1] + dr[2] * dr[2];
  }
}

// One grain-grain contact, Gauss-Seidel: read velocities, solve, apply to both grains at once.
template <bool kRelaxed = false, bool kSquares = false>
inline void relax_pair(Particles& p, ContactSet& c, std::size_t k, double inv_dt, double mu, Sums& s,
                       const SweepExtras& x = {}) {
  const std::uint32_t i = c.i[k], j = c.j[k];
  const double n[3] = {c.nx[k], c.ny[k], c.nz[k]};
  double u[3];
  pair_velocity(p, i, j, n, u);
  const double r0[3] = {c.rx[k], c.ry[k], c.rz[k]};
  double r[3];
  solve_local(u, n, r0, c.gap[k] * inv_dt, c.inv_an[k], c.inv_at[k], mu, c.cohesion[k], r);
  double dr[3];
  finish_relax<kRelaxed, kSquares>(r0, n, mu, c.cohesion[k], x, k, r, dr, s);
  c.rx[k] = r[0];
  c.ry[k] = r[1];
  c.rz[k] = r[2];
  push_grain(p, i, -1.0, n, dr);
  push_grain(p, j, 1.0, n, dr);
  accumulate(r, dr, s);
}

// One grain-wall contact; the wall is body i, moving along its normal only. Its slot in the
// work arrays is `slot` (after the pair contacts).
template <bool kRelaxed = false, bool kSquares = false>
inline void relax_wall(Particles& p, const std::vector<Wall>& walls, WallContactSet& c, std::size_t k,
                       double inv_dt, const double* wall_mu, const double* wall_inv_mass, double* wall_vn,
                       Sums& s, const SweepExtras& x = {}, std::size_t slot = 0) {
  const std::uint32_t w = c.wall[k], j = c.particle[k];
  const Wall& wall = walls[w];
  const double n[3] = {c.nx[k], c.ny[k], c.nz[k]};
  const double vr[2] = {c.vx[k], c.vy[k]};
  double u[3];
  wall_velocity(p, wall, wall_vn[w], j, n, vr, u);
  const double r0[3] = {c.rx[k], c.ry[k], c.rz[k]};
  double r[3];
  solve_local(u, n, r0, c.gap[k] * inv_dt, c.inv_an[k], c.inv_at[k], wall_mu[w], 0.0, r);
  double dr[3];
  finish_relax<kRelaxed, kSquares>(r0, n, wall_mu[w], 0.0, x, slot, r, dr, s);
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
    const double n[3] = {w.nx[k], w.ny[k], w.nz[k]};
    const double dr[3] = {w.rx[k], w.ry[k], w.rz[k]};
    push_grain(p, w.particle[k], 1.0, n, dr);
    wall_vn_[w.wall[k]] -= wall_inv_mass_[w.wall[k]] * (dr[0] * n[0] + dr[1] * n[1] + dr[2] * n[2]);
  }
}

void NlgsSolver::begin(Particles& p, const std::vector<Wall>& walls, ContactSet& c, WallContactSet& w,
                       const NlgsParameters& prm) {
  if (prm.warm_start) {
    begin(p, walls, static_cast<const ContactSet&>(c), static_cast<const WallContactSet&>(w));
  } else {
    // Cold start: zero impulses, so nothing acts on the free velocities.
    std::fill(c.rx.begin(), c.rx.end(), 0.0), std::fill(c.ry.begin(), c.ry.end(), 0.0);
    std::fill(c.rz.begin(), c.rz.end(), 0.0);
    std::fill(w.rx.begin(), w.rx.end(), 0.0), std::fill(w.ry.begin(), w.ry.end(), 0.0);
    std::fill(w.rz.begin(), w.rz.end(), 0.0);
    const ContactSet& none = ContactSet{};
    begin(p, walls, none, WallContactSet{});
  }
  method_ = prm.method;
  const std::size_t slots = 3 * (c.size() + w.size());
  beta_ = last_a_ = 0;
  theta_ = 1;
  restart_ = true;
  have_prev_ = false;
  step_ = 0;
  if (method_ == SolverMethod::Nlgs) return;
  // resize only grows the capacity: after the first steps no sweep or step allocates
  d_.assign(slots, 0.0);
  p_.assign(slots, 0.0);
  if (method_ != SolverMethod::Apgd) return;
  q_.assign(slots, 0.0);
  e_.assign(slots, 0.0);
  // r_prev starts at the warm start
  for (std::size_t k = 0; k < c.size(); ++k) d_[3 * k] = c.rx[k], d_[3 * k + 1] = c.ry[k], d_[3 * k + 2] = c.rz[k];
  for (std::size_t k = 0, o = 3 * c.size(); k < w.size(); ++k)
    d_[o + 3 * k] = w.rx[k], d_[o + 3 * k + 1] = w.ry[k], d_[o + 3 * k + 2] = w.rz[k];
  step_ = 1.0 / initial_bound(p, c, w);
}

double NlgsSolver::initial_bound(const Particles& p, const ContactSet& c, const WallContactSet& w) {
  // Gershgorin for D^-1/2 W D^-1/2: a contact couples to those sharing one of its mobile grains,
  // each coupling at most 1 in the scaled metric, so the largest eigenvalue is at most the
  // largest count of contacts on the two grains of a contact. Bounds the first step; the
  // secant estimate then lengthens it.
  counts_.assign(p.size(), 0);
  for (std::size_t k = 0; k < c.size(); ++k) ++counts_[c.i[k]], ++counts_[c.j[k]];
  for (std::size_t k = 0; k < w.size(); ++k) ++counts_[w.particle[k]];
  double bound = 1;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const double ni = p.inv_mass[c.i[k]] > 0 ? counts_[c.i[k]] : 0, nj = p.inv_mass[c.j[k]] > 0 ? counts_[c.j[k]] : 0;
    bound = std::max(bound, ni + nj);
  }
  for (std::size_t k = 0; k < w.size(); ++k) bound = std::max(bound, double(counts_[w.particle[k]]));
  return bound;
}

void NlgsSolver::set_initial_bound(double bound) {
  if (method_ == SolverMethod::Apgd) step_ = 1.0 / bound;
}

double NlgsSolver::initial_bound() const { return step_ > 0 ? 1.0 / step_ : 0.0; }

SweepSums NlgsSolver::sweep(Particles& p, const std::vector<Wall>& walls, ContactSet& c, WallContactSet& w,
                            const NlgsParameters& prm, std::uint64_t step, std::uint64_t it) {
  switch (prm.method) {
    case SolverMethod::Apgd: return apgd_sweep(p, walls, c, w, prm);
    case SolverMethod::Nncg:
      conjugate_step(p, walls, c, w);
      return prm.relaxation == 1 ? gauss_seidel<false, true>(p, walls, c, w, prm, step, it)
                                 : gauss_seidel<true, true>(p, walls, c, w, prm, step, it);
    case SolverMethod::Nlgs: break;
  }
  return prm.relaxation == 1 ? gauss_seidel<false, false>(p, walls, c, w, prm, step, it)
                             : gauss_seidel<true, false>(p, walls, c, w, prm, step, it);
}

template <bool kRelaxed, bool kSquares>
SweepSums NlgsSolver::gauss_seidel(Particles& p, const std::vector<Wall>& walls, ContactSet& c, WallContactSet& w,
                                   const NlgsParameters& prm, std::uint64_t step, std::uint64_t it) {
  const double inv_dt = 1.0 / prm.dt;
  const std::size_t m = c.size(), mw = w.size();
  const std::size_t bs = prm.block_size;
  const std::size_t pair_blocks = (m + bs - 1) / bs, wall_blocks = (mw + bs - 1) / bs;
  blocks_.resize(pair_blocks + wall_blocks);
  for (std::uint32_t b = 0; b < blocks_.size(); ++b) blocks_[b] = b;
  std::uint64_t state = prm.seed ^ (step * 0x9e3779b97f4a7c15ull) ^ (it * 0xc2b2ae3d27d4eb4full);
  for (std::size_t b = blocks_.size(); b > 1; --b) std::swap(blocks_[b - 1], blocks_[splitmix64(state) % b]);
  SweepExtras x;
  x.w = prm.relaxation;
  x.d = d_.data();
  Sums sums;
  for (const std::uint32_t b : blocks_) {
    if (b < pair_blocks) {
      const std::size_t end = std::min(m, (b + 1) * bs);
      for (std::size_t k = b * bs; k < end; ++k) relax_pair<kRelaxed, kSquares>(p, c, k, inv_dt, prm.friction, sums, x);
    } else {
      const std::size_t first = (b - pair_blocks) * bs, end = std::min(mw, first + bs);
      for (std::size_t k = first; k < end; ++k)
        relax_wall<kRelaxed, kSquares>(p, walls, w, k, inv_dt, wall_mu_.data(), wall_inv_mass_.data(), wall_vn_.data(),
                                       sums, x, m + k);
    }
  }
  return sums;
}

void NlgsSolver::conjugate_step(Particles& p, const std::vector<Wall>& walls, ContactSet& c, WallContactSet& w) {
  // x += beta p_old, p = beta p_old + d (d: the last sweep's change); beta = 0 restarts.
  const double beta = beta_;
  const std::size_t m = c.size();
  for (std::size_t k = 0; k < m; ++k) {
    double* pk = &p_[3 * k];
    const double* dk = &d_[3 * k];
    if (beta == 0) {
      pk[0] = dk[0], pk[1] = dk[1], pk[2] = dk[2];
      continue;
    }
    const double dr[3] = {beta * pk[0], beta * pk[1], beta * pk[2]};
    for (int a = 0; a < 3; ++a) pk[a] = dr[a] + dk[a];
    c.rx[k] += dr[0], c.ry[k] += dr[1], c.rz[k] += dr[2];
    const double n[3] = {c.nx[k], c.ny[k], c.nz[k]};
    push_grain(p, c.i[k], -1.0, n, dr);
    push_grain(p, c.j[k], 1.0, n, dr);
  }
  for (std::size_t k = 0; k < w.size(); ++k) {
    double* pk = &p_[3 * (m + k)];
    const double* dk = &d_[3 * (m + k)];
    if (beta == 0) {
      pk[0] = dk[0], pk[1] = dk[1], pk[2] = dk[2];
      continue;
    }
    const double dr[3] = {beta * pk[0], beta * pk[1], beta * pk[2]};
    for (int a = 0; a < 3; ++a) pk[a] = dr[a] + dk[a];
    w.rx[k] += dr[0], w.ry[k] += dr[1], w.rz[k] += dr[2];
    const double n[3] = {w.nx[k], w.ny[k], w.nz[k]};
    push_grain(p, w.particle[k], 1.0, n, dr);
    wall_vn_[w.wall[k]] -= wall_inv_mass_[w.wall[k]] * (dr[0] * n[0] + dr[1] * n[1] + dr[2] * n[2]);
  }
}

namespace {

// One contact of the APGD pass (Jacobi: reads velocities only). u: relative velocity at y;
// y: the present iterate; slot: its 3 doubles in the work arrays (rp = r_prev, gp = g(y_prev),
// yp = y_prev, out = the next y). Returns the new y in out and adds to the sweep's sums.
struct ApgdPass {
  double step, beta;
  bool secant;
  double *rp, *gp, *yp, *out;
  void contact(const double u[3], const double n[3], const double y[3], double gap_velocity, double inv_an,
               double inv_at, double mu, double cohesion, std::size_t slot, Sums& s) const {
    const double un = u[0] * n[0] + u[1] * n[1] + u[2] * n[2];
    double g[3], z[3];
    for (int a = 0; a < 3; ++a) g[a] = u[a] + gap_velocity * n[a];  // W y + b
    const double gn = un + gap_velocity;
    // z = y - t D^-1 g, D^-1 = inv_an along n, inv_at across
    for (int a = 0; a < 3; ++a)
      z[a] = y[a] - step * (gn * inv_an * n[a] + (g[a] - gn * n[a]) * inv_at);
    double r[3];
    project(z, n, mu, cohesion, r);
    double* rk = rp + 3 * slot;
    double* gk = gp + 3 * slot;
    double* yk = yp + 3 * slot;
    s.a += g[0] * (r[0] - rk[0]) + g[1] * (r[1] - rk[1]) + g[2] * (r[2] - rk[2]);
    if (secant) {
      double dg[3], dy[3];
      for (int a = 0; a < 3; ++a) dg[a] = g[a] - gk[a], dy[a] = y[a] - yk[a];
      const double dgn = dg[0] * n[0] + dg[1] * n[1] + dg[2] * n[2], dyn = dy[0] * n[0] + dy[1] * n[1] + dy[2] * n[2];
      const double dg2 = dg[0] * dg[0] + dg[1] * dg[1] + dg[2] * dg[2], dy2 = dy[0] * dy[0] + dy[1] * dy[1] + dy[2] * dy[2];
      s.b += dgn * dgn * inv_an + (dg2 - dgn * dgn) * inv_at;
      s.c += dyn * dyn / inv_an + (dy2 - dyn * dyn) / inv_at;
    }
    double yn_next[3];
    for (int a = 0; a < 3; ++a) {
      gk[a] = g[a], yk[a] = y[a];
      yn_next[a] = r[a] + beta * (r[a] - rk[a]);
      rk[a] = r[a];
    }
    project(yn_next, n, mu, cohesion, out + 3 * slot);
  }
};

}  // namespace

SweepSums NlgsSolver::apgd_sweep(Particles& p, const std::vector<Wall>& walls, ContactSet& c, WallContactSet& w,
                                 const NlgsParameters& prm) {
  const double inv_dt = 1.0 / prm.dt;
  const std::size_t m = c.size(), mw = w.size();
  Sums sums;
  // Nesterov's momentum coefficient of this sweep (theta_ is the present theta_k)
  double beta = 0;
  if (!restart_) {
    const double t = theta_, next = 0.5 * (-t * t + t * std::sqrt(t * t + 4));
    beta = t * (1 - t) / (t * t + next);
    theta_ = next;
  } else {
    theta_ = 1;
  }
  const ApgdPass pass{step_, beta, have_prev_, d_.data(), p_.data(), q_.data(), e_.data()};
  // pass 1: the gradient at y from the present velocities, for all contacts at once
  for (std::size_t k = 0; k < m; ++k) {
    const double n[3] = {c.nx[k], c.ny[k], c.nz[k]};
    double u[3];
    pair_velocity(p, c.i[k], c.j[k], n, u);
    const double y[3] = {c.rx[k], c.ry[k], c.rz[k]};
    pass.contact(u, n, y, c.gap[k] * inv_dt, c.inv_an[k], c.inv_at[k], prm.friction, c.cohesion[k], k, sums);
  }
  for (std::size_t k = 0; k < mw; ++k) {
    const std::uint32_t wi = w.wall[k];
    const Wall& wall = walls[wi];
    const double n[3] = {w.nx[k], w.ny[k], w.nz[k]};
    const double vr[2] = {w.vx[k], w.vy[k]};
    double u[3];
    wall_velocity(p, wall, wall_vn_[wi], w.particle[k], n, vr, u);
    const double y[3] = {w.rx[k], w.ry[k], w.rz[k]};
    pass.contact(u, n, y, w.gap[k] * inv_dt, w.inv_an[k], w.inv_at[k], wall_mu_[wi], 0.0, m + k, sums);
  }
  have_prev_ = true;
  // pass 2: move to the new y, its change on the bodies
  for (std::size_t k = 0; k < m; ++k) {
    const double* r = &e_[3 * k];
    const double dr[3] = {r[0] - c.rx[k], r[1] - c.ry[k], r[2] - c.rz[k]};
    c.rx[k] = r[0], c.ry[k] = r[1], c.rz[k] = r[2];
    const double n[3] = {c.nx[k], c.ny[k], c.nz[k]};
    push_grain(p, c.i[k], -1.0, n, dr);
    push_grain(p, c.j[k], 1.0, n, dr);
    accumulate(r, dr, sums);
  }
  for (std::size_t k = 0; k < mw; ++k) {
    const double* r = &e_[3 * (m + k)];
    const double dr[3] = {r[0] - w.rx[k], r[1] - w.ry[k], r[2] - w.rz[k]};
    w.rx[k] = r[0], w.ry[k] = r[1], w.rz[k] = r[2];
    const double n[3] = {w.nx[k], w.ny[k], w.nz[k]};
    push_grain(p, w.particle[k], 1.0, n, dr);
    wall_vn_[w.wall[k]] -= wall_inv_mass_[w.wall[k]] * (dr[0] * n[0] + dr[1] * n[1] + dr[2] * n[2]);
    accumulate(r, dr, sums);
  }
  return sums;
}

void NlgsSolver::accelerate(const SweepSums& global, const NlgsParameters& prm) {
  (void)prm;
  if (method_ == SolverMethod::Nncg) {
    // Fletcher-Reeves on the sweeps' changes; beta > 1 (the change grew) restarts
    const double beta = last_a_ > 0 ? global.a / last_a_ : 0.0;
    beta_ = beta > 1 || !(beta == beta) ? 0.0 : beta;
    last_a_ = global.a;
  } else if (method_ == SolverMethod::Apgd) {
    // secant estimate of the largest eigenvalue of D^-1 W along the last move; the step never
    // exceeds its inverse and otherwise lengthens by 1/0.9 per sweep (Chrono's L <- 0.9 L)
    double lipschitz = 0.9 / step_;
    if (global.c > 0) lipschitz = std::max(lipschitz, std::sqrt(global.b / global.c));
    step_ = std::min(1.0, 1.0 / lipschitz);
    // gradient restart: the gradient at y points along the last move of r
    restart_ = global.a > 0;
  }
}

void NlgsSolver::finish(std::vector<Wall>& walls, const WallContactSet& w, double dt) const {
  for (std::size_t k = 0; k < walls.size(); ++k) {
    Wall& wall = walls[k];
    if (wall.control == Wall::Control::Stress)
      wall.velocity = wall.velocity + (wall_vn_[k] - dot(wall.velocity, wall.normal)) * wall.normal;
    wall.force = {};
    wall.torque = wall.normal_load = 0;
  }
  for (std::size_t k = 0; k < w.size(); ++k) {
    Wall& wall = walls[w.wall[k]];
    wall.force = wall.force - (1.0 / dt) * Vec3{w.rx[k], w.ry[k], w.rz[k]};
    // the z torque about the wall's axis of the force -r/dt the grain exerts at lever (lx, ly),
    // and the normal force it pushes the wall with
    wall.torque += (w.ly[k] * w.rx[k] - w.lx[k] * w.ry[k]) / dt;
    wall.normal_load += (w.rx[k] * w.nx[k] + w.ry[k] * w.ny[k] + w.rz[k] * w.nz[k]) / dt;
  }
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
    const double n[3] = {w.nx[k], w.ny[k], w.nz[k]};
    const double vr[2] = {w.vx[k], w.vy[k]};
    double u[3];
    wall_velocity(p, wall, wall_vn_[wi], j, n, vr, u);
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
  begin(p, walls, c, w, prm);
  NlgsReport report;
  const bool by_violation = prm.criterion == StopCriterion::Violation;
  if (c.size() + w.size() == 0) report.converged = report.violation_measured = true;
  for (std::uint64_t it = 1; it <= prm.max_iterations && !report.converged; ++it) {
    const Sums sums = sweep(p, walls, c, w, prm, step, it);
    report.iterations = it;
    report.contact_updates += c.size() + w.size();
    report.residual = sums.total > 0 ? sums.change / sums.total : 0.0;
    if (!(report.residual == report.residual)) break;  // NaN: the caller reports the breakdown
    accelerate(sums, prm);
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
