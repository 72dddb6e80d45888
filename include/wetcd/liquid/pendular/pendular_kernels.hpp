#pragma once
// The physics of the pendular model as kernels on this rank's arrays: no MPI. Each grain's
// sums over its bridges are partial where bridges of the grain are held by other ranks; the
// stages (pendular_stages.hpp) complete them with a ghost-layer sum between kernel calls, in
// the order the comments of each group give.
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "wetcd/app/state.hpp"
#include "wetcd/liquid/bridge_law.hpp"
#include "wetcd/liquid/pendular/redistribution.hpp"
#include "wetcd/scene/scene.hpp"

namespace wetcd {

// Surface gap and unit normal i -> j of a pair at the current positions (minimum image).
double pair_gap(const Domain& d, const Particles& p, std::uint32_t i, std::uint32_t j, double n[3]);

// Initial liquid of a new run on the full (replicated) particle set: films from liquid.content
// or the gaussian profile, then a bridge on every pair closer than `touch_gap`, drawn from
// the films like any new bridge. Grains marked `dry` (glued to walls) get no liquid. Returns the
// bridges as records.
std::vector<parallel::BridgeRecord> initial_liquid(Particles& p, const Domain& domain, const std::vector<Wall>& walls,
                                                  const scene::LiquidSpec& spec, const liquid::BridgeLaw& law,
                                                  double touch_gap, const std::string& scene_file,
                                                  const std::vector<char>& dry);

namespace pendular {

using Pair = std::pair<std::uint32_t, std::uint32_t>;

// Share of the first grain in liquid leaving a bridge (rupture, overflow): in proportion to
// the grains' surfaces, the larger grain takes the larger part (chapter Sec. 3.2).
inline double share_of_first(double volume, double ri, double rj) { return volume * (ri * ri) / (ri * ri + rj * rj); }
void remove_marked(BridgeSet& b, const std::vector<char>& gone);

// --- capillary cohesion: each bridge's force at the step's start bounds its pair's normal
// impulse from below in the contact solve (ContactSet::cohesion = dt F). Local.
void capillary_cohesion(const Particles& p, const Domain& d, const liquid::BridgeLaw& law, double dt, BridgeSet& b,
                        ContactSet& c);

// --- the formation rule (chapter Sec. 3.2), shared with the funicular model on moving grains.
// Contact k of s.contacts touches (pressed against each other over this step, or overlapping now)
// and neither grain is glued to a (dry) wall.
bool contact_forms_bridge(const SimulationState& s, const Domain& d, std::size_t k);
// Liquid of a new bridge: fraction f of each grain's film, split equally over the `new_i`, `new_j`
// bridges each grain forms in the step.
inline double new_bridge_volume(double f, double film_i, double new_i, double film_j, double new_j) {
  return f * film_i / new_i + f * film_j / new_j;
}
// No bridge below this forms (liquid.min_bridge_volume, in units of the pair's R^3).
double formation_floor(double min_bridge_volume, double ri, double rj);
// What a grain's film gives to the `formed` of its `fresh` new bridges (the rest were refused).
inline double film_given(double f, double film, double fresh, double formed) {
  return formed == fresh ? f * film : f * film * (formed / fresh);
}

// --- formation (criterion i1): 1. new_bridge_pairs; [sum new_per_grain over copies];
// 2. drop_below_floor; [any rank refused one? then count_per_grain(kept) and sum it over
// copies]; 3. add_new_bridges.
// Contacts that touch (pressed over the step, or overlapping now) without a bridge, with liquid on
// either grain and neither glued; new_per_grain[g] counts them (size n).
void new_bridge_pairs(const SimulationState& s, const Domain& d, std::vector<Pair>& fresh,
                      std::vector<double>& new_per_grain);
// Removes the pairs whose bridge would hold less than the formation floor; true if any.
bool drop_below_floor(const Particles& p, const scene::LiquidSpec& spec, const std::vector<double>& new_per_grain,
                      std::vector<Pair>& fresh);
void count_per_grain(const std::vector<Pair>& pairs, std::size_t n, std::vector<double>& count);
// Merges the new bridges into b (kept ordered by (i, j)) with their liquid drawn from the
// films: fraction f of a grain's film, split over its new bridges. `formed`: the bridges each
// grain did form where some were refused (else null: all formed).
void add_new_bridges(Particles& p, BridgeSet& b, const std::vector<Pair>& fresh, const std::vector<double>& new_per_grain,
                     const std::vector<double>* formed, double f);

// --- rupture (criterion d3) and redistribution: 1. mark_ruptures; [any rank ruptured one?
// sum `released` over copies]; 2. redistribution_weights; [sum total_weight over copies];
// 3. hand_out_released.
constexpr std::size_t kReleasedWidth = 5;  // per grain: volume, volume-weighted direction (3), remaining bridges
struct RuptureScratch {
  std::vector<double> released;  // kReleasedWidth per grain
  std::vector<char> gone;        // per bridge
  std::vector<double> normals;   // 3 per bridge, i -> j
  std::vector<double> wi, wj;    // per bridge: its weight on grain i, on grain j
  std::vector<double> total_weight;  // per grain
};
// Updates b.gap; returns the number of ruptured bridges.
std::uint64_t mark_ruptures(const Particles& p, const Domain& d, const liquid::BridgeLaw& law, BridgeSet& b,
                            RuptureScratch& r);
void redistribution_weights(const Particles& p, const liquid::BridgeLaw& law, const RedistributionRule& rule,
                            double surface_tension, const BridgeSet& b, RuptureScratch& r);
// Gives each remaining bridge its shares (a grain without bridges keeps the liquid in its
// film) and removes the ruptured ones.
void hand_out_released(Particles& p, BridgeSet& b, const RuptureScratch& r);

// --- film flow at finite kappa (hk = dt kappa): 1. film_flow_weights; [sum `sums` over
// copies]; 2. film_flow_changes; [min `slowdown` over copies]; 3. apply_film_flow.
struct FilmFlowScratch {
  std::vector<double> w;         // per bridge: linearly implicit weight
  std::vector<double> sums;      // 2 per grain: sum w P, sum w
  std::vector<double> dvi, dvj;  // per bridge: change through grain i, grain j
  std::vector<double> slowdown;  // per grain
};
void film_flow_weights(const Particles& p, const liquid::BridgeLaw& law, double hk, BridgeSet& b, FilmFlowScratch& f);
void film_flow_changes(const BridgeSet& b, double hk, std::size_t n, FilmFlowScratch& f);
// Returns false when a bridge would be emptied.
bool apply_film_flow(BridgeSet& b, const FilmFlowScratch& f);

// --- kappa = infinity: every bridge of a connected set of grains at one Laplace pressure.
// The stage gathers every rank's bridges; each rank then solves all sets the same way.
struct GatheredBridge {
  std::uint64_t lo, hi;  // grain ids
  double volume, gap, radius;
};
// New volumes in `volume` (one per gathered bridge); drained[q] = 1 for a bridge whose pressure
// does not rise with its volume (stretched close to rupture): its liquid went to its set.
void equalise_pressure_sets(std::span<const GatheredBridge> bridges, const liquid::BridgeLaw& law,
                            std::vector<double>& volume, std::vector<char>& drained);

// --- the V_max cap: volume above it goes to the films (film_change, per grain). Local.
void cap_volumes(const Particles& p, const liquid::BridgeLaw& law, BridgeSet& b, std::vector<double>& film_change);

}  // namespace pendular
}  // namespace wetcd
