#include "wetcd/app/dry_stages.hpp"

#include <algorithm>
#include <cmath>

#include "wetcd/core/errors.hpp"

namespace wetcd {

void PredictFreeVelocities::run(SimulationState& s) {
  Particles& p = s.particles;
  StepStart& b = *start_;
  b.vx = p.vx, b.vy = p.vy, b.vz = p.vz, b.wx = p.wx, b.wy = p.wy, b.wz = p.wz;
  b.walls = s.walls;
  b.velocities_saved = true;
  b.impulses_saved = false;
  const double gx = s.dt * s.gravity.x, gy = s.dt * s.gravity.y, gz = s.dt * s.gravity.z;
  for (std::size_t k = 0; k < p.owned; ++k) {
    if (p.inv_mass[k] == 0) continue;
    p.vx[k] += gx;
    p.vy[k] += gy;
    p.vz[k] += gz;
  }
  for (Wall& w : s.walls)
    if (w.control == Wall::Control::Stress) w.velocity = w.velocity + (s.dt * w.stress * w.area / w.mass) * w.normal;
}

NeighbourSearch::NeighbourSearch(const Domain& domain, double curve_cell, double search_margin,
                                 std::shared_ptr<StepStart> start)
    : curve_(domain, curve_cell), detection_(domain), search_margin_(search_margin), start_(std::move(start)) {}

void NeighbourSearch::run(SimulationState& s) {
  Particles& p = s.particles;
  if (curve_.compute(p)) {
    p.permute(curve_.order());
    detection_.reindex(curve_.new_index(), s.contacts, s.wall_contacts);
    // the step-start copy follows the particles
    StepStart& b = *start_;
    for (auto* v : {&b.vx, &b.vy, &b.vz, &b.wx, &b.wy, &b.wz}) {
      scratch_.resize(v->size());
      for (std::size_t k = 0; k < scratch_.size(); ++k) scratch_[k] = (*v)[curve_.order()[k]];
      v->swap(scratch_);
    }
  }
  // Reach: a fixed fraction of the smallest radius plus twice the distance the fastest body
  // can travel in one step at its free velocity.
  double rmin = INFINITY, vmax2 = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    rmin = std::min(rmin, p.radius[k]);
    vmax2 = std::max(vmax2, p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k] + p.vz[k] * p.vz[k]);
  }
  double wall_speed = 0;
  for (const Wall& w : s.walls) wall_speed = std::max(wall_speed, norm(w.velocity));
  const double margin = search_margin_ * rmin + 2 * s.dt * (std::sqrt(vmax2) + wall_speed);
  detection_.detect(p, s.walls, margin, s.contacts, s.wall_contacts, next_, next_walls_);
  std::swap(s.contacts, next_);
  std::swap(s.wall_contacts, next_walls_);
  StepStart& b = *start_;
  b.rx = s.contacts.rx, b.ry = s.contacts.ry, b.rz = s.contacts.rz;
  b.wrx = s.wall_contacts.rx, b.wry = s.wall_contacts.ry, b.wrz = s.wall_contacts.rz;
  b.impulses_saved = true;
}

void ContactSolve::run(SimulationState& s) {
  s.last_solve = solver_.solve(s.particles, s.walls, s.contacts, s.wall_contacts, prm_, s.step);
  s.contact_updates += s.last_solve.contact_updates;
  if (!std::isfinite(s.last_solve.residual))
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
  if (!std::isfinite(finite))
    throw RuntimeFailure("positions would not be finite after step " + std::to_string(s.step + 1));
  for (std::size_t k = 0; k < p.owned; ++k) {
    p.x[k] = s.domain.wrap(0, p.x[k] + dt * p.vx[k]);
    p.y[k] = s.domain.wrap(1, p.y[k] + dt * p.vy[k]);
    p.z[k] = s.domain.wrap(2, p.z[k] + dt * p.vz[k]);
  }
  for (Wall& w : s.walls) w.point = w.point + dt * w.velocity;
  s.max_overlap = detection_.max_overlap(p, s.walls, s.contacts, s.wall_contacts);
  if (!std::isfinite(s.max_overlap))
    throw RuntimeFailure("positions are not finite after step " + std::to_string(s.step + 1));
}

void add_dry_stages(Pipeline& pipeline, const scene::Scene& scene, const SimulationState& state,
                    std::shared_ptr<StepStart> start) {
  bool moves = !scene.fixed;
  for (const Wall& w : state.walls) moves = moves || w.control == Wall::Control::Stress || norm(w.velocity) > 0;
  if (!moves) return;
  double rmax = 0;
  for (double r : state.particles.radius) rmax = std::max(rmax, r);
  pipeline.add(std::make_unique<PredictFreeVelocities>(start));
  pipeline.add(std::make_unique<NeighbourSearch>(state.domain, 2 * rmax, scene.search_margin, start));
  NlgsParameters prm;
  prm.dt = scene.dt;
  prm.friction = scene.friction;
  prm.tolerance = scene.solver.tolerance;
  prm.max_iterations = scene.solver.max_iterations;
  prm.seed = scene.solver.seed;
  prm.block_size = scene.solver.block_size;
  pipeline.add(std::make_unique<ContactSolve>(prm));
  pipeline.add(std::make_unique<IntegratePositions>(state.domain));
}

}  // namespace wetcd
