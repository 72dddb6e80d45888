#pragma once
// Everything a step reads and writes: the locally relevant particles, walls, contacts of the
// current step, and what the last step reported.
#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "wetcd/contact/nlgs_solver.hpp"
#include "wetcd/core/bridges.hpp"
#include "wetcd/core/contacts.hpp"
#include "wetcd/core/domain.hpp"
#include "wetcd/core/particles.hpp"
#include "wetcd/core/wall.hpp"
#include "wetcd/core/wall_box.hpp"
#include "wetcd/parallel/records.hpp"

namespace wetcd {

struct SimulationState {
  Domain domain;
  Vec3 gravity;
  Particles particles;
  std::vector<Wall> walls;
  WallBox box;                    // which walls bound the grains along each axis (fixed for a run)
  ContactSet contacts;            // this step's after detection; the previous step's before
  WallContactSet wall_contacts;
  BridgeSet bridges;              // liquid bridges held by this rank (pendular scenes)
  // Grains glued to a wall (rough walls): (global id, wall index), sorted by id. They move
  // with their wall; contacts with them push a stress-controlled wall.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> glued;
  // The wall a local grain is glued to, or -1 (sorted lookup in `glued`).
  int glued_wall(std::uint64_t id) const {
    const auto it = std::lower_bound(glued.begin(), glued.end(), std::make_pair(id, std::uint32_t(0)));
    return it != glued.end() && it->first == id ? int(it->second) : -1;
  }
  std::uint64_t step = 0;         // steps completed
  double dt = 0;
  // Where the present time step began (a restart or a protocol phase may change dt): the time
  // is time_origin + (step - step_origin) dt, which is step * dt while dt never changed.
  double time_origin = 0;
  std::uint64_t step_origin = 0;
  double time() const { return time_origin + double(step - step_origin) * dt; }

  // Contacts read from a checkpoint, keyed by ids, until the first neighbour search turns
  // them into the warm start.
  bool pending_records = false;
  std::vector<parallel::ContactRecord> pending_contacts;
  std::vector<parallel::WallContactRecord> pending_wall_contacts;
  std::vector<parallel::BridgeRecord> pending_bridges;
  // (Laplace pressure, capillary force) of each pending bridge, for the files written before
  // the first neighbour search (or in a scene where nothing moves, so that none runs).
  std::vector<std::pair<double, double>> pending_bridge_values;

  NlgsReport last_solve;          // of the last step
  // The contact solve measures the constraint violation after its last sweep under criterion
  // impulse_change only when this is set (by the Simulation, for the steps that end in a series
  // row); criterion violation measures it anyway.
  bool measure_violation = false;
  // Steps since the last series row whose contact solve reached solver.max_iterations without
  // meeting its criterion (the series' capped_steps; reset by each row; checkpoints carry it).
  std::uint64_t capped_steps = 0;
  // The largest |v| dt / R over the grains in the last step (how far a grain moved in units of
  // its radius), and the steps since the last series row where it exceeded
  // time.max_step_displacement (the series' step_displacement and displacement_exceeded; reset
  // by each row; checkpoints carry the count).
  double step_displacement = 0;
  std::uint64_t displacement_exceeded = 0;
  // Full neighbour searches since the last series row (every step, or a Verlet list's rebuilds;
  // the series' neighbour_rebuilds; reset by each row; checkpoints carry it). The same on every rank.
  std::uint64_t neighbour_rebuilds = 0;
  double max_overlap = 0;         // at the end of the last step, length
  std::uint64_t contact_updates = 0;  // summed over all steps of this run
  std::uint64_t ruptures = 0, formations = 0;  // bridges this rank ruptured / formed, this run
  std::uint64_t film_flow_limited = 0;  // grain-steps whose film flow was slowed (owned grains, this run)
};

}  // namespace wetcd
