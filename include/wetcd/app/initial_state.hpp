#pragma once
// The state a run starts from: the grains, walls and glued set of a new run, or those of a
// checkpoint, checked and then spread over the ranks. Every function here but distribute()
// works on the replicated set-up state (every rank holds every grain).
#include <cstdint>
#include <string>
#include <vector>

#include "wetcd/app/state.hpp"
#include "wetcd/io/state_record.hpp"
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
// after checking that it belongs to this scene.
void restore_dry_state(const scene::Scene& scene, const std::string& f, const io::StateRecord& r,
                       SimulationState& state);
// The glued set the checkpoint holds (or, for an older file, glue_to_walls()).
void restore_glue(const scene::Scene& scene, const std::string& f, const io::StateRecord& r, SimulationState& state,
                  bool print_warning);

// Stress-controlled walls without a mass get the total grain mass (resolved into the scene).
void resolve_wall_masses(scene::Scene& scene, SimulationState& state);

// Bad input in the set-up state: periodic extents below twice the interaction range (`reach`:
// the liquid model's), and, for explicit grains of a new run, overlaps.
void validate_initial_state(const scene::Scene& scene, const SimulationState& state, double reach, bool restarted);

// Keeps this rank's share of the (replicated) set-up particles and their pending records,
// partitioning first unless a checkpoint's partition was adopted.
void distribute(SimulationState& state, parallel::Context& ctx, bool partition);

}  // namespace wetcd
