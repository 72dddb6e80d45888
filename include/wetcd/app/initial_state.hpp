#pragma once
// The state a run starts from: the grains, walls and glued set of a new run, or those of a
// checkpoint, checked and then spread over the ranks. Every function here but distribute()
// and distribute_spread() works on the set-up state: replicated (every rank holds every grain),
// or, for a checkpoint read in blocks (io::StateRows::Blocks), each rank's block of the
// checkpoint's rows, where the functions that need all grains take the communicator `spread`.
#include <cstdint>
#include <string>
#include <vector>

#include "wetcd/app/state.hpp"
#include "wetcd/io/state_record.hpp"
#include "wetcd/parallel/communicator.hpp"
#include "wetcd/parallel/context.hpp"
#include "wetcd/scene/scene.hpp"

namespace wetcd {

Domain make_domain(const scene::Scene& s);
// The walls of the scene, each made by its control (wall_controls.hpp).
std::vector<Wall> make_walls(const scene::Scene& s);

// A new run: the listed, read or generated grains at rest, on every rank (rank 0 generates a
// packing and sends it; progress of the generator to `progress` if not null). Collective.
void build_particles(const scene::Scene& scene, SimulationState& state, const parallel::Communicator& comm,
                     std::ostream* progress);
// Grains within a wall's glue_depth are glued to it (rough walls) and made dry.
void glue_to_walls(const scene::Scene& scene, SimulationState& state);

// A restart: the grains, contacts (as pending records) and walls of checkpoint `r` (file `f`),
// after checking that it belongs to this scene. Not collective: where `r` was read in blocks
// (r.spread) it takes this rank's rows and leaves the check that the contacts' ids exist to
// distribute_spread(); the caller makes a failure every rank's.
void restore_dry_state(const scene::Scene& scene, const std::string& f, const io::StateRecord& r,
                       SimulationState& state);
// The glued set the checkpoint holds (or, for an older file, glue_to_walls()).
void restore_glue(const scene::Scene& scene, const std::string& f, const io::StateRecord& r, SimulationState& state,
                  bool print_warning);

// A checkpoint read in blocks: each rank found the glued grains of its block (restore_glue);
// every rank gets the whole glued set (it is a layer at the walls, and ghosts look it up).
// Collective.
void share_glue(SimulationState& state, const parallel::Communicator& comm);

// Stress-controlled walls without a mass get the total grain mass (resolved into the scene),
// summed in id order; `spread`: the grains are spread over its ranks in id order (collective).
void resolve_wall_masses(scene::Scene& scene, SimulationState& state, const parallel::Communicator* spread = nullptr);

// Bad input in the set-up state: periodic extents below twice the interaction range (`reach`:
// the liquid model's), and, for explicit grains of a new run, overlaps beyond
// scene::kExplicitOverlapTolerance. `spread`: the grains of a
// restart are spread over its ranks (the radii's range is then reduced over them; collective).
void validate_initial_state(const scene::Scene& scene, const SimulationState& state, double reach, bool restarted,
                            const parallel::Communicator* spread = nullptr);

// Keeps this rank's share of the (replicated) set-up particles and their pending records,
// partitioning first unless a checkpoint's partition was adopted.
void distribute(SimulationState& state, parallel::Context& ctx, bool partition);
// The same for a checkpoint (file `f`) read in blocks: each rank holds its block of the grains
// and pending records (in file order); the partition is the one distribute() would compute from
// all grains, and the rows are routed to their owners with Communicator::exchange (the per-pair
// records through the rank that read their lower id's row). Every rank then holds what
// distribute() would leave it, in the same order. Throws InputError on every rank where a
// record names an id the checkpoint lacks, or the ids are not ascending. Collective.
void distribute_spread(SimulationState& state, parallel::Context& ctx, bool partition, const std::string& f);

}  // namespace wetcd
