#include "wetcd/app/dry_stages.hpp"

#include <algorithm>
#include <cmath>

#include "wetcd/core/errors.hpp"

namespace wetcd {

NeighbourSearch::NeighbourSearch(std::shared_ptr<parallel::Context> ctx, const Domain& domain, double curve_cell,
                                 double static_margin, double reach_limit, double verlet_skin,
                                 std::uint64_t checkpoint_every)
    : ctx_(std::move(ctx)),
      curve_(domain, curve_cell),
      detection_(domain),
      search_margin_(static_margin),
      reach_limit_(reach_limit),
      checkpoint_every_(checkpoint_every) {
  if (verlet_skin > 0) verlet_ = std::make_unique<VerletList>(domain, verlet_skin);
}

void NeighbourSearch::run(SimulationState& s) {
  Particles& p = s.particles;
  parallel::Context& ctx = *ctx_;
  // Per-pair state travels keyed by global ids, with the owner of the lower id.
  if (s.pending_records) {
    records_.swap(s.pending_contacts);
    wall_records_.swap(s.pending_wall_contacts);
    bridge_records_.swap(s.pending_bridges);
    s.pending_contacts.clear();
    s.pending_wall_contacts.clear();
    s.pending_bridges.clear();
    s.pending_bridge_values.clear();
    s.pending_records = false;
  } else {
    parallel::to_records(p, s.contacts, s.wall_contacts, records_, wall_records_);
    parallel::to_records(p, s.bridges, bridge_records_);
  }
  ctx.ghosts.migrate(p, ctx.decomposition, records_, wall_records_, bridge_records_);
  if (curve_.compute(p)) p.permute(curve_.order());
  ctx.ghosts.build(p, ctx.decomposition);
  parallel::from_records(p, records_, wall_records_, s.contacts, s.wall_contacts);
  const std::size_t lost = parallel::from_records(p, bridge_records_, s.bridges);
  if (ctx.comm.any(lost > 0))
    throw RuntimeFailure("a liquid bridge's partner grain left the ghost layer in step " + std::to_string(s.step + 1) +
                         " (its liquid would be lost); reduce time.dt or raise parallel.skin");

  // Reach: a fixed margin plus twice the distance the fastest body can travel in one step.
  double vmax2 = 0;
  for (std::size_t k = 0; k < p.size(); ++k)
    vmax2 = std::max(vmax2, p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k] + p.vz[k] * p.vz[k]);
  double wall_speed = 0;
  for (const Wall& w : s.walls) wall_speed = std::max(wall_speed, norm(w.velocity));
  double fastest = std::sqrt(vmax2), displacement = 0;
  if (verlet_) {
    // The largest displacement since the build travels in the speed's reduction (infinite where
    // a rank's grains changed), so every rank takes the same rebuild decision.
    const bool forced = checkpoint_every_ > 0 && s.step % checkpoint_every_ == 0;
    double m[2] = {fastest, !forced && verlet_->follow(p) ? verlet_->max_displacement(p) : INFINITY};
    ctx.comm.max(m);
    fastest = m[0], displacement = m[1];
  } else {
    fastest = ctx.comm.max(fastest);
  }
  const double speed = fastest + s.dt * norm(s.gravity) + wall_speed;
  const double margin = search_margin_ + 2 * s.dt * speed;
  if (margin > reach_limit_)
    throw RuntimeFailure("grains move up to " + std::to_string(s.dt * speed) + " in step " +
                         std::to_string(s.step + 1) + ", more than the ghost layer covers; reduce time.dt");
  if (!verlet_) {
    detection_.detect(p, s.walls, margin, s.contacts, s.wall_contacts, next_, next_walls_);
    ++s.neighbour_rebuilds;
  } else {
    if (!verlet_->covers(margin, displacement)) {
      verlet_->build(detection_, p, margin);
      ++s.neighbour_rebuilds;
    }
    verlet_->detect(detection_, p, s.walls, margin, s.contacts, s.wall_contacts, next_, next_walls_);
  }
  if (!s.glued.empty()) {  // a glued grain is part of its wall, not in contact with walls
    std::size_t kept = 0;
    for (std::size_t k = 0; k < next_walls_.size(); ++k) {
      if (s.glued_wall(p.id[next_walls_.particle[k]]) >= 0) continue;
      next_walls_.copy_within(k, kept++);
    }
    next_walls_.resize(kept);
  }
  if (s.bridges.size() > 0) detection_.include_pairs(p, s.bridges.i, s.bridges.j, s.contacts, next_);
  std::swap(s.contacts, next_);
  std::swap(s.wall_contacts, next_walls_);
  // Load check on this step's contacts; a new partition takes effect at the next step's
  // migration. (Deciding on freshly built data, not on last step's, lets a restart make the
  // same decision as the uninterrupted run.)
  if (ctx.comm.size() > 1 && (s.step + 1) % ctx.rebalance_every == 0) {
    ctx.last_imbalance = ctx.decomposition.imbalance(p, s.contacts);
    if (ctx.last_imbalance > ctx.imbalance_threshold) ctx.decomposition.partition(p, s.contacts, false);
  }
}

void PredictFreeVelocities::run(SimulationState& s) {
  Particles& p = s.particles;
  const double gx = s.dt * s.gravity.x, gy = s.dt * s.gravity.y, gz = s.dt * s.gravity.z;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p.inv_mass[k] == 0) continue;
    p.vx[k] += gx;
    p.vy[k] += gy;
    p.vz[k] += gz;
  }
  // The controls read the box as it stands at the step's start: a stress wall's load is its
  // stress times the present area, a strain-rate wall's speed its rate times the present distance.
  s.box.measure(s.walls);
  for (Wall& w : s.walls)
    if (w.advance) w.advance(w, s.dt);
}

void ContactSolve::reduce_walls(std::vector<double>& vn, double* sums, std::size_t count) {
  // A wall is one body shared by every rank: its changes are averaged like a grain's copies.
  // The residual sums (and an accelerated method's sums) travel in the same reduction.
  // Only the stress walls change during the sweeps (a prescribed wall's vn is fixed), so only
  // they travel.
  reduction_.assign(count, 0.0);
  if (sums) std::copy(sums, sums + count, reduction_.begin());
  for (const std::uint32_t k : free_walls_) reduction_.push_back(vn[k] - wall_vn_start_[k]);
  ctx_->comm.sum(reduction_);
  if (sums) std::copy(reduction_.begin(), reduction_.begin() + count, sums);
  for (std::size_t m = 0; m < free_walls_.size(); ++m) {
    const std::uint32_t k = free_walls_[m];
    vn[k] = wall_vn_start_[k] + reduction_[count + m] / wall_copies_[k];
  }
}

void ContactSolve::find_glued(const SimulationState& s) {
  glued_contacts_.clear();
  glued_grains_.clear();
  if (s.glued.empty()) return;
  const Particles& p = s.particles;
  std::vector<int> wall_of(p.size(), -1);
  for (std::size_t k = 0; k < p.size(); ++k) {
    const int w = s.glued_wall(p.id[k]);
    if (w >= 0 && s.walls[w].control == Wall::Control::Stress) {
      wall_of[k] = w;
      glued_grains_.emplace_back(std::uint32_t(k), std::uint32_t(w));
    }
  }
  const ContactSet& c = s.contacts;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const int wi = wall_of[c.i[k]], wj = wall_of[c.j[k]];
    if (wi >= 0) glued_contacts_.push_back({std::uint32_t(k), std::uint32_t(wi), -1.0, 0, 0, 0});
    else if (wj >= 0) glued_contacts_.push_back({std::uint32_t(k), std::uint32_t(wj), 1.0, 0, 0, 0});
  }
}

void ContactSolve::push_glued_walls(SimulationState& s, std::vector<double>& vn) {
  const ContactSet& c = s.contacts;
  for (GluedContact& g : glued_contacts_) {
    const Wall& w = s.walls[g.wall];
    const double dx = c.rx[g.contact] - g.rx, dy = c.ry[g.contact] - g.ry, dz = c.rz[g.contact] - g.rz;
    vn[g.wall] += g.sign * w.inv_mass() * (dx * w.normal.x + dy * w.normal.y + dz * w.normal.z);
    g.rx = c.rx[g.contact], g.ry = c.ry[g.contact], g.rz = c.rz[g.contact];
  }
}

void ContactSolve::move_glued(SimulationState& s, const std::vector<double>& vn) {
  Particles& p = s.particles;
  for (const auto& [k, w] : glued_grains_) {
    const Wall& wall = s.walls[w];
    const Vec3 v = wall.velocity + (vn[w] - dot(wall.velocity, wall.normal)) * wall.normal;
    p.vx[k] = v.x, p.vy[k] = v.y, p.vz[k] = v.z;
  }
}

void ContactSolve::run(SimulationState& s) {
  Particles& p = s.particles;
  parallel::Communicator& comm = ctx_->comm;
  parallel::GhostLayer& ghosts = ctx_->ghosts;
  const bool across_ranks = comm.size() > 1;
  NlgsReport report;
  std::vector<double> true_wall_mass;
  find_glued(s);
  free_walls_.clear();
  for (std::size_t k = 0; k < s.walls.size(); ++k)
    if (s.walls[k].control == Wall::Control::Stress) free_walls_.push_back(std::uint32_t(k));
  if (across_ranks) {
    // mass splitting of grains and walls whose contacts lie on several ranks
    ghosts.split_masses(p, s.contacts, s.wall_contacts);
    wall_copies_.assign(s.walls.size(), 0.0);
    for (std::size_t k = 0; k < s.wall_contacts.size(); ++k) wall_copies_[s.wall_contacts.wall[k]] = 1.0;
    for (const GluedContact& g : glued_contacts_) wall_copies_[g.wall] = 1.0;
    comm.sum(wall_copies_);
    for (std::size_t k = 0; k < s.walls.size(); ++k) {
      wall_copies_[k] = std::max(1.0, wall_copies_[k]);
      true_wall_mass.push_back(s.walls[k].mass);
      s.walls[k].mass /= wall_copies_[k];
    }
    compute_delassus(p, s.walls, s.contacts, s.wall_contacts);
    ghosts.remember_velocities(p);
    wall_vn_start_.clear();
    for (const Wall& w : s.walls) wall_vn_start_.push_back(dot(w.velocity, w.normal));
  }
  solver_.begin(p, s.walls, s.contacts, s.wall_contacts, prm_);
  // apgd's first step from the bound of all ranks (one reduction per step)
  if (across_ranks && prm_.method == SolverMethod::Apgd) solver_.set_initial_bound(comm.max(solver_.initial_bound()));
  push_glued_walls(s, solver_.wall_normal_velocity());  // the warm start's share
  if (across_ranks) {
    ghosts.reduce_and_refresh(p);
    reduce_walls(solver_.wall_normal_velocity(), nullptr, 2);
  }
  move_glued(s, solver_.wall_normal_velocity());
  const std::uint64_t local = s.contacts.size() + s.wall_contacts.size();
  if (comm.sum(local) == 0) report.converged = report.violation_measured = true;
  const bool by_violation = prm_.criterion == StopCriterion::Violation;
  for (std::uint64_t it = 1; it <= prm_.max_iterations && !report.converged; ++it) {
    if (across_ranks) {
      ghosts.remember_velocities(p);
      wall_vn_start_ = solver_.wall_normal_velocity();
    }
    const SweepSums local_sums = solver_.sweep(p, s.walls, s.contacts, s.wall_contacts, prm_, s.step, it);
    double sums[SweepSums::kCount];
    local_sums.to(sums);
    push_glued_walls(s, solver_.wall_normal_velocity());
    if (across_ranks) {
      ghosts.reduce_and_refresh(p);
      // plain NLGS reduces its two sums only (as before the accelerated methods)
      reduce_walls(solver_.wall_normal_velocity(), sums, prm_.method == SolverMethod::Nlgs ? 2 : SweepSums::kCount);
    }
    SweepSums global;
    global.from(sums);
    solver_.accelerate(global, prm_);
    move_glued(s, solver_.wall_normal_velocity());
    report.iterations = it;
    report.contact_updates += local;
    report.residual = sums[1] > 0 ? sums[0] / sums[1] : 0.0;
    if (!(report.residual == report.residual)) break;
    // Every rank takes the same decisions: the residual is reduced, the step and the flags agree.
    const bool last = it == prm_.max_iterations;
    if (!by_violation) report.converged = report.residual <= prm_.tolerance;
    if (by_violation ? it % prm_.check_every == 0 || last : s.measure_violation && (report.converged || last)) {
      // at the iterate every rank now holds (ghosts refreshed, walls reduced): one pass over the
      // local contacts, then one reduction (maximum of two numbers: exact in any order)
      const Violation v = solver_.violation(p, s.walls, s.contacts, s.wall_contacts, prm_);
      double m[2] = {v.normal, v.friction};
      if (across_ranks) comm.max(m);
      report.violation = {m[0], m[1]};
      report.violation_measured = true;
      ++report.checks;
      if (by_violation) report.converged = report.violation.largest() <= prm_.violation_tolerance;
    }
  }
  report.capped = !report.converged && report.iterations == prm_.max_iterations;
  if (report.capped) ++s.capped_steps;
  solver_.finish(s.walls, s.wall_contacts, prm_.dt);
  for (const GluedContact& g : glued_contacts_) {  // their push is part of the wall's load
    const double f = g.sign / prm_.dt;
    Wall& w = s.walls[g.wall];
    w.force = w.force + f * Vec3{s.contacts.rx[g.contact], s.contacts.ry[g.contact], s.contacts.rz[g.contact]};
  }
  if (across_ranks) {
    ghosts.restore_masses(p);
    for (std::size_t k = 0; k < s.walls.size(); ++k) s.walls[k].mass = true_wall_mass[k];
    std::vector<double> forces;
    for (const Wall& w : s.walls) forces.insert(forces.end(), {w.force.x, w.force.y, w.force.z});
    // (after the forces: an element-wise sum, so the forces' sums are those without them)
    for (const Wall& w : s.walls) forces.insert(forces.end(), {w.torque, w.normal_load});
    comm.sum(forces);
    const std::size_t nw = s.walls.size();
    for (std::size_t k = 0; k < nw; ++k) {
      s.walls[k].force = {forces[3 * k], forces[3 * k + 1], forces[3 * k + 2]};
      s.walls[k].torque = forces[3 * nw + 2 * k];
      s.walls[k].normal_load = forces[3 * nw + 2 * k + 1];
    }
  }
  s.last_solve = report;
  s.contact_updates += report.contact_updates;
  if (!std::isfinite(report.residual))
    throw RuntimeFailure("contact solve broke down at step " + std::to_string(s.step + 1) +
                         " (the impulse residual is not a number)");
}

void IntegratePositions::run(SimulationState& s) {
  Particles& p = s.particles;
  const double dt = s.dt;
  // Check before moving, so that a failure leaves the step's start intact for its checkpoint.
  double finite = 0;  // stays 0 unless a new coordinate is NaN or infinite
  for (std::size_t k = 0; k < p.owned; ++k)
    finite += 0.0 * ((p.x[k] + dt * p.vx[k]) + (p.y[k] + dt * p.vy[k]) + (p.z[k] + dt * p.vz[k]));
  if (ctx_->comm.any(!std::isfinite(finite)))
    throw RuntimeFailure("positions would not be finite after step " + std::to_string(s.step + 1));
  // Ghosts move too (the same arithmetic as on their owners), so that the overlap measure
  // below sees every pair at its new positions.
  for (std::size_t k = 0; k < p.size(); ++k) {
    p.x[k] = s.domain.wrap(0, p.x[k] + dt * p.vx[k]);
    p.y[k] = s.domain.wrap(1, p.y[k] + dt * p.vy[k]);
    p.z[k] = s.domain.wrap(2, p.z[k] + dt * p.vz[k]);
  }
  for (Wall& w : s.walls) w.point = w.point + dt * w.velocity;
  // How far the step moved a grain, in its radius (the dt bound, time.max_step_displacement):
  // the largest (|v| / R)^2 over the owned grains, one root and one maximum over the ranks.
  double moved2 = 0;
  for (std::size_t k = 0; k < p.owned; ++k) {
    const double v2 = p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k] + p.vz[k] * p.vz[k];
    moved2 = std::max(moved2, v2 / (p.radius[k] * p.radius[k]));
  }
  s.step_displacement = ctx_->comm.max(dt * std::sqrt(moved2));
  s.max_overlap = detection_.max_overlap(p, s.walls, s.contacts, s.wall_contacts);
}

void add_dry_stages(Pipeline& pipeline, const scene::Scene& scene, const SimulationState& state,
                    std::shared_ptr<parallel::Context> ctx, double rmax,
                    double reach_limit) {
  bool moves = !scene.fixed;
  for (const Wall& w : state.walls) moves = moves || w.control == Wall::Control::Stress || norm(w.velocity) > 0;
  if (!moves) return;
  double rmin = INFINITY;
  for (double r : state.particles.radius) rmin = std::min(rmin, r);
  rmin = -ctx->comm.max(-rmin);
  pipeline.add(std::make_unique<NeighbourSearch>(ctx, state.domain, 2 * rmax, scene.search_margin * rmin, reach_limit,
                                                 scene.verlet_skin * rmin, scene.output.checkpoint_every));
  pipeline.add(std::make_unique<PredictFreeVelocities>());
  NlgsParameters prm;
  prm.dt = scene.dt;
  prm.friction = scene.friction;
  prm.tolerance = scene.solver.tolerance;
  prm.max_iterations = scene.solver.max_iterations;
  prm.seed = scene.solver.seed;
  prm.block_size = scene.solver.block_size;
  prm.criterion = scene.solver.criterion == scene::SolverSpec::Criterion::Violation ? StopCriterion::Violation
                                                                                    : StopCriterion::ImpulseChange;
  prm.violation_tolerance = scene.solver.violation_tolerance;
  prm.check_every = scene.solver.check_every;
  prm.method = scene.solver.method == "nncg"   ? SolverMethod::Nncg
               : scene.solver.method == "apgd" ? SolverMethod::Apgd
                                               : SolverMethod::Nlgs;
  prm.relaxation = scene.solver.relaxation;
  prm.warm_start = scene.solver.warm_start;
  pipeline.add(std::make_unique<ContactSolve>(ctx, prm));
  pipeline.add(std::make_unique<IntegratePositions>(ctx, state.domain));
}

}  // namespace wetcd
