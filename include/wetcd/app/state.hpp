#pragma once
// Everything a step reads and writes: the locally relevant particles, walls, contacts of the
// current step, and what the last step reported.
#include <cstdint>
#include <vector>

#include "wetcd/contact/nlgs_solver.hpp"
#include "wetcd/core/contacts.hpp"
#include "wetcd/core/domain.hpp"
#include "wetcd/core/particles.hpp"
#include "wetcd/core/wall.hpp"
#include "wetcd/parallel/records.hpp"

namespace wetcd {

struct SimulationState {
  Domain domain;
  Vec3 gravity;
  Particles particles;
  std::vector<Wall> walls;
  ContactSet contacts;            // this step's after detection; the previous step's before
  WallContactSet wall_contacts;
  std::uint64_t step = 0;         // steps completed
  double dt = 0;
  double time() const { return double(step) * dt; }

  // Contacts read from a checkpoint, keyed by ids, until the first neighbour search turns
  // them into the warm start.
  bool pending_records = false;
  std::vector<parallel::ContactRecord> pending_contacts;
  std::vector<parallel::WallContactRecord> pending_wall_contacts;

  NlgsReport last_solve;          // of the last step
  double max_overlap = 0;         // at the end of the last step, length
  std::uint64_t contact_updates = 0;  // summed over all steps of this run
};

}  // namespace wetcd
