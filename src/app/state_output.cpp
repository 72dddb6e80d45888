#include "wetcd/app/state_output.hpp"

#include <algorithm>
#include <cmath>

#include "wetcd/contact/wall_shapes.hpp"

namespace wetcd {

io::StateRecord record_state(const SimulationState& s, const scene::Scene& scene, const parallel::Context& ctx,
                             const LiquidModel& liquid, std::span<const std::int32_t> bin_owner) {
  const Particles& p = s.particles;
  const parallel::Communicator& comm = ctx.comm;
  const int P = comm.size();
  const std::size_t n = p.owned;
  const std::uint64_t total = comm.sum(std::uint64_t(n));
  // The rows of a file are in global id order; rank r writes ids [r N / P, (r+1) N / P).
  auto target = [&](std::uint64_t id) {
    return total == 0 ? 0 : int(std::min<std::uint64_t>(P - 1, (unsigned __int128)id * P / total));
  };
  std::vector<std::vector<parallel::ParticleRecord>> out(P);
  for (std::size_t k = 0; k < n; ++k) {
    const parallel::ParticleRecord r = parallel::pack(p, k);
    out[target(r.id)].push_back(r);
  }
  std::vector<std::vector<parallel::ContactRecord>> out_contacts(P);
  const ContactSet& c = s.contacts;
  // Before the first neighbour search (or where nothing moves) the per-pair state is still
  // held as the records of the set-up or the checkpoint.
  const bool pending = s.pending_records;
  for (std::size_t k = 0; pending && k < s.pending_contacts.size(); ++k)
    out_contacts[target(s.pending_contacts[k].lo)].push_back(s.pending_contacts[k]);
  for (std::size_t k = 0; !pending && k < c.size(); ++k) {
    const std::uint64_t a = p.id[c.i[k]], bb = p.id[c.j[k]];
    const double sign = a < bb ? 1.0 : -1.0;
    const parallel::ContactRecord rec{std::min(a, bb), std::max(a, bb), sign * c.rx[k], sign * c.ry[k], sign * c.rz[k]};
    out_contacts[target(rec.lo)].push_back(rec);
  }
  std::vector<std::vector<parallel::WallContactRecord>> out_walls(P);
  const WallContactSet& w = s.wall_contacts;
  for (std::size_t k = 0; pending && k < s.pending_wall_contacts.size(); ++k)
    out_walls[target(s.pending_wall_contacts[k].particle)].push_back(s.pending_wall_contacts[k]);
  for (std::size_t k = 0; !pending && k < w.size(); ++k) {
    const parallel::WallContactRecord rec{p.id[w.particle[k]], w.wall[k], w.rx[k], w.ry[k], w.rz[k]};
    out_walls[target(rec.particle)].push_back(rec);
  }
  std::vector<parallel::ParticleRecord> particles;
  for (const auto& part : comm.exchange(out)) particles.insert(particles.end(), part.begin(), part.end());
  std::vector<parallel::ContactRecord> contacts;
  for (const auto& part : comm.exchange(out_contacts)) contacts.insert(contacts.end(), part.begin(), part.end());
  std::vector<parallel::WallContactRecord> wall_contacts;
  for (const auto& part : comm.exchange(out_walls)) wall_contacts.insert(wall_contacts.end(), part.begin(), part.end());
  std::sort(particles.begin(), particles.end(), [](const auto& x, const auto& y) { return x.id < y.id; });
  std::sort(contacts.begin(), contacts.end(),
            [](const auto& x, const auto& y) { return x.lo != y.lo ? x.lo < y.lo : x.hi < y.hi; });
  std::sort(wall_contacts.begin(), wall_contacts.end(), [](const auto& x, const auto& y) {
    return x.particle != y.particle ? x.particle < y.particle : x.wall < y.wall;
  });

  io::StateRecord r;
  r.step = s.step;
  r.time = s.time();
  r.dt = s.dt;
  r.time_origin = s.time_origin;
  r.step_origin = s.step_origin;
  r.capped_steps = s.capped_steps;
  r.displacement_exceeded = s.displacement_exceeded;
  r.neighbour_rebuilds = s.neighbour_rebuilds;
  r.ranks = P;
  r.scene_hash = scene.physics_hash;
  r.scene_name = scene.name;
  for (const auto& q : particles) {
    r.id.push_back(q.id);
    r.radius.push_back(q.radius);
    r.position.insert(r.position.end(), {q.x, q.y, q.z});
    r.velocity.insert(r.velocity.end(), {q.vx, q.vy, q.vz});
    r.angular_velocity.insert(r.angular_velocity.end(), {q.wx, q.wy, q.wz});
    r.glued_wall.push_back(s.glued_wall(q.id));
  }
  for (const auto& q : contacts) {
    r.contact_ids.insert(r.contact_ids.end(), {q.lo, q.hi});
    r.contact_impulse.insert(r.contact_impulse.end(), {q.rx, q.ry, q.rz});
  }
  for (const auto& q : wall_contacts) {
    r.wall_contact_particle.push_back(q.particle);
    r.wall_contact_wall.push_back(q.wall);
    r.wall_contact_impulse.insert(r.wall_contact_impulse.end(), {q.rx, q.ry, q.rz});
  }
  liquid.record(s, FileRows{comm, target}, particles, r);
  if (comm.rank() == 0) {  // the walls and the partition are the same on every rank; rank 0 writes them
    r.bin_owner.assign(bin_owner.begin(), bin_owner.end());
    for (const Wall& wall : s.walls) {
      r.wall_name.push_back(wall.name);
      for (int a = 0; a < 3; ++a) {
        r.wall_position.push_back(wall.point[a]);
        r.wall_velocity.push_back(wall.velocity[a]);
        r.wall_force.push_back(wall.force[a]);
        if (s.box.closed()) r.wall_initial_position.push_back(wall.initial_point[a]);
      }
    }
  }
  return r;
}

double rotational_energy(const SimulationState& s, const parallel::Communicator& comm) {
  const Particles& p = s.particles;
  double e = 0;
  for (std::size_t k = 0; k < p.owned; ++k)
    if (p.inv_inertia[k] != 0) e += 0.5 * (p.wx[k] * p.wx[k] + p.wy[k] * p.wy[k] + p.wz[k] * p.wz[k]) / p.inv_inertia[k];
  return comm.sum(e);
}

double kinetic_energy(const SimulationState& s, const parallel::Communicator& comm) {
  const Particles& p = s.particles;
  double e = 0;
  for (std::size_t k = 0; k < p.owned; ++k)
    if (p.inv_mass[k] != 0) e += 0.5 * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k] + p.vz[k] * p.vz[k]) / p.inv_mass[k];
  return comm.sum(e) + rotational_energy(s, comm);
}

Vec3 stress_diagonal(const SimulationState& s, const parallel::Communicator& comm) {
  const Particles& p = s.particles;
  const ContactSet& c = s.contacts;
  double sum[3] = {0, 0, 0};
  for (std::size_t k = 0; k < c.size(); ++k) {
    const double l = p.radius[c.i[k]] + p.radius[c.j[k]] + c.gap[k];  // branch length centre to centre
    sum[0] += c.rx[k] * c.nx[k] * l;
    sum[1] += c.ry[k] * c.ny[k] * l;
    sum[2] += c.rz[k] * c.nz[k] * l;
  }
  const WallContactSet& w = s.wall_contacts;
  for (std::size_t k = 0; k < w.size(); ++k) {
    const Vec3 n{w.nx[k], w.ny[k], w.nz[k]};
    const double l = p.radius[w.particle[k]];  // contact point to centre
    sum[0] += w.rx[k] * n.x * l;
    sum[1] += w.ry[k] * n.y * l;
    sum[2] += w.rz[k] * n.z * l;
  }
  comm.sum(sum);
  // A closed wall box holds the grains in its own, present volume.
  const double scale = 1.0 / (s.dt * (s.box.closed() ? s.box.volume(s.walls) : s.domain.volume()));
  return {scale * sum[0], scale * sum[1], scale * sum[2]};
}

std::vector<std::string> dry_series_columns(const std::vector<Wall>& walls) {
  std::vector<std::string> c = {"step", "time", "dt", "iterations", "residual", "constraint_violation",
                                "capped_steps", "contacts", "wall_contacts",
                                "kinetic_energy", "rotational_energy", "max_overlap", "imbalance", "migrated", "neighbour_rebuilds", "wall_seconds",
                                "step_displacement", "displacement_exceeded"};
  for (const Wall& w : walls) {
    c.push_back("wall." + w.name + ".position");
    c.push_back("wall." + w.name + ".force");
    if (w.has_axis) c.push_back("wall." + w.name + ".torque");
  }
  for (const char* s : {"stress_xx", "stress_yy", "stress_zz"}) c.push_back(s);
  return c;
}

void append_dry_series(const SimulationState& s, const parallel::Context& ctx, double wall_seconds,
                       std::vector<double>& v) {
  const parallel::Communicator& comm = ctx.comm;
  v.insert(v.end(), {double(s.step), s.time(), s.dt, double(s.last_solve.iterations), s.last_solve.residual,
                     s.last_solve.violation.largest(), double(s.capped_steps), double(comm.sum(std::uint64_t(s.contacts.size()))),
                     double(comm.sum(std::uint64_t(s.wall_contacts.size()))), kinetic_energy(s, comm),
                     rotational_energy(s, comm), comm.max(s.max_overlap),
                     ctx.decomposition.imbalance(s.particles, s.contacts), double(comm.sum(ctx.ghosts.migrated())),
                     double(s.neighbour_rebuilds), wall_seconds, s.step_displacement, double(s.displacement_exceeded)});
  const std::vector<WallShapeEntry>& shapes = wall_shapes();
  for (const Wall& w : s.walls) {
    v.push_back(shapes[w.shape].series_position(w));
    v.push_back(shapes[w.shape].series_load(w));
    if (w.has_axis) v.push_back(w.torque);
  }
  const Vec3 sigma = stress_diagonal(s, comm);
  v.push_back(sigma.x);
  v.push_back(sigma.y);
  v.push_back(sigma.z);
}

}  // namespace wetcd
