#include "wetcd/liquid/pressure/pressure_stages.hpp"

#include "wetcd/app/non_finite_guard.hpp"

#include <algorithm>

#include "wetcd/core/errors.hpp"

namespace wetcd {

std::int64_t GrainPositions::slot(std::uint64_t id) const {
  const auto it = std::lower_bound(ids_.begin(), ids_.end(), id);
  return it != ids_.end() && *it == id ? std::int64_t(it - ids_.begin()) : -1;
}

void GrainPositions::gather(const Particles& p, const parallel::Communicator& comm) {
  // (id, x, y, z) of the owned grains; ids are below 2^53, exact as doubles
  local_.resize(4 * p.owned);
  for (std::size_t k = 0; k < p.owned; ++k)
    local_[4 * k] = double(p.id[k]), local_[4 * k + 1] = p.x[k], local_[4 * k + 2] = p.y[k], local_[4 * k + 3] = p.z[k];
  counts_.resize(std::size_t(comm.size()));
  displs_.resize(counts_.size());
  comm.all_gather(int(local_.size()), counts_);
  int total = 0;
  for (std::size_t r = 0; r < counts_.size(); ++r) displs_[r] = total, total += counts_[r];
  all_.resize(std::size_t(total));
  comm.all_gather(local_, all_, counts_, displs_);
  if (std::size_t(total) != 4 * ids_.size())
    throw RuntimeFailure("pore network: " + std::to_string(total / 4) + " grains gathered, the network has " +
                         std::to_string(ids_.size()));
  for (std::size_t k = 0; k < all_.size(); k += 4) {
    const std::int64_t s = slot(std::uint64_t(all_[k]));
    if (s < 0) throw RuntimeFailure("pore network: grain id " + std::to_string(std::uint64_t(all_[k])) + " is not in it");
    xyz_[std::size_t(s)] = {all_[k + 1], all_[k + 2], all_[k + 3]};
  }
}

void GrainLiquidForces::displacements(const Domain& domain) {
  const std::span<const Vec3> x = positions.positions();
  displacement.resize(x.size());
  for (std::size_t k = 0; k < x.size(); ++k)
    for (int a = 0; a < 3; ++a) displacement[k][a] = domain.minimum_image(a, x[k][a] - followed[k][a]);
}

void PoreGrainCoupling::rebuild_now(pores::PressureImbibition& model, const Particles& p,
                                    const parallel::Communicator& comm) {
  positions.gather(p, comm);
  model.adopt_network(rebuild(positions.positions()), domain);
  followed.assign(positions.positions().begin(), positions.positions().end());
  model.grain_forces(force);
}

void PoreLiquidForces::run(SimulationState& s) {
  Particles& p = s.particles;
  const std::vector<double>& F = coupling_->force;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p.inv_mass[k] == 0) continue;
    const std::int64_t slot = coupling_->positions.slot(p.id[k]);
    if (slot < 0) continue;
    const double h = s.dt * p.inv_mass[k];
    p.vx[k] += h * F[3 * std::size_t(slot)];
    p.vy[k] += h * F[3 * std::size_t(slot) + 1];
    p.vz[k] += h * F[3 * std::size_t(slot) + 2];
  }
}

void PoreLiquidUpdate::run(SimulationState& s) {
  model_->save(saved_, coupling_ != nullptr);
  try {
    if (coupling_) {
      // The network follows the grains to their new positions; once it is no longer Delaunay it
      // is triangulated anew and the liquid carried over.
      PoreGrainCoupling& c = *coupling_;
      c.positions.gather(s.particles, comm_);
      const std::span<const Vec3> x = c.positions.positions();
      c.displacements(c.domain);
      const pores::DelaunayCheck check = model_->move_grains(c.displacement, c.wall_axis, c.delaunay_tolerance);
      if (!check.holds()) model_->adopt_network(c.rebuild(x), c.domain);
      model_->step(s.dt);
      model_->grain_forces(c.force);
      c.followed.assign(x.begin(), x.end());
    } else {
      model_->step(s.dt);
    }
    // Inside the try, so that the liquid goes back to the step's start with the rest of the state.
    const std::pair<const char*, const std::vector<double>*> fields[] = {
        {"liquid content", &model_->content()}, {"liquid pressure", &model_->pressure()}};
    for (const auto& [name, values] : fields) {
      const std::size_t c = first_non_finite(*values);
      if (c < values->size())
        throw RuntimeFailure(std::string("non-finite ") + name + " " + std::to_string((*values)[c]) + " of pore cell " +
                             std::to_string(c));
    }
    if (coupling_) {
      const std::size_t k = first_non_finite(coupling_->force);
      if (k < coupling_->force.size())
        throw RuntimeFailure("non-finite liquid force on grain " + std::to_string(coupling_->positions.ids()[k / 3]));
    }
  } catch (const RuntimeFailure&) {
    model_->restore(saved_);
    throw;
  }
}

}  // namespace wetcd
