#pragma once
// Non-linear Gauss-Seidel for Contact Dynamics (Moreau; chapter Sec. 3.1, DESIGN.md Sec. 4).
// Unknowns are the contact impulses over the step. Each contact's local problem is solved
// exactly: Signorini with the gap term (u_n >= -gap/dt at the end of the step, complementary
// to r_n >= 0), then Coulomb (|r_t| <= mu r_n; for spheres the tangential Delassus block is
// isotropic, so the projection of the sticking trial onto the disc is exact). A liquid
// bridge shifts both bounds by its cohesive impulse dt F_cap (ContactSet::cohesion).
// The kernel sees only the arrays it works on and never calls MPI; a caller that spreads
// contacts over ranks exchanges velocity corrections between sweeps, and reduces the
// constraint violation (a maximum, exact in any order) where it checks it.
#include <cstdint>
#include <vector>

#include "wetcd/core/contacts.hpp"
#include "wetcd/core/particles.hpp"
#include "wetcd/core/wall.hpp"

namespace wetcd {

// What ends the sweeps of a step (solver.criterion).
enum class StopCriterion {
  ImpulseChange,  // the relative impulse change (L1) of one sweep <= tolerance
  Violation,      // the constraint violation (NlgsSolver::violation) <= violation_tolerance
};

// A run takes these from the scene's solver.* keys (their defaults are in the parameter table).
struct NlgsParameters {
  double dt = 0;
  double friction = 0;  // grain-grain; grain-wall friction is per wall
  double tolerance = 0;
  std::uint64_t max_iterations = 0;
  std::uint64_t seed = 0;
  std::uint64_t block_size = 0;
  StopCriterion criterion = StopCriterion::ImpulseChange;
  double violation_tolerance = 0;  // criterion Violation: the largest violation accepted
  std::uint64_t check_every = 1;   // criterion Violation: sweeps between checks (and the last sweep)
  // solve() under ImpulseChange: also measure the violation after the last sweep (the stages
  // ask for it per step through SimulationState::measure_violation).
  bool measure_violation = false;
};

// The constraint violation of an iterate: per contact the exact local solve at the present
// velocities (the other contacts' impulses held) gives r'; W (r' - r) is how much that would
// still change the contact's relative velocity (W the contact's diagonal Delassus entries),
// converted to a length per step over the smaller radius: dt |W (r' - r)| / R_min.
//  normal:   the end-of-step normal velocity's shortfall below -gap/dt (interpenetration: the
//            overlap the step leaves beyond the gap's closing, over R), or for a contact that
//            separates while it still carries a force, the smaller of its opening over the step
//            and dt W_nn (r_n + cohesion); 0 for a contact that satisfies Signorini;
//  friction: the slip over the step that Coulomb forbids: a sticking contact's slip, or for a
//            sliding one the difference to the slip opposite its force on the cone (cohesion
//            widens the disc to mu (r_n + cohesion)).
// (|r_t| - mu r_n is never positive after a sweep, since the local solve projects onto the
// disc, so it measures nothing.) 0 on a converged iterate.
struct Violation {
  double normal = 0, friction = 0;
  double largest() const { return normal > friction ? normal : friction; }
};

struct NlgsReport {
  std::uint64_t iterations = 0;
  double residual = 0;  // sum |delta r| / sum |r| of the last sweep (L1 over components)
  bool converged = false;  // the criterion was met
  // reached max_iterations without meeting the criterion (counted in the series' capped_steps)
  bool capped = false;
  std::uint64_t contact_updates = 0;
  // after the last sweep, over all ranks; measured (true) under criterion Violation, else only
  // when asked for (NlgsParameters / SimulationState::measure_violation)
  Violation violation;
  bool violation_measured = false;
  std::uint64_t checks = 0;  // violation checks of the step
};

struct SweepSums {
  double change = 0, total = 0;  // sum |delta r| and sum |r| (L1 over components)
};

class NlgsSolver {
 public:
  // Applies the warm start (last step's impulses) to the free velocities and takes the walls'
  // normal velocities as bodies of the sweep.
  void begin(Particles& p, const std::vector<Wall>& walls, const ContactSet& c, const WallContactSet& w);
  // One Gauss-Seidel sweep over the contacts in blocks, the block order shuffled by a
  // generator seeded with (seed, step, sweep) only, so that a restart repeats it exactly.
  SweepSums sweep(Particles& p, const std::vector<Wall>& walls, ContactSet& c, WallContactSet& w,
                  const NlgsParameters& prm, std::uint64_t step, std::uint64_t sweep);
  // Normal velocities of the walls as the sweeps change them (stress walls move; a caller
  // spreading contacts over ranks sums their changes between sweeps).
  std::vector<double>& wall_normal_velocity() { return wall_vn_; }
  // Stores the stress walls' velocities and the force this set of wall contacts puts on each
  // wall over the step.
  void finish(std::vector<Wall>& walls, const WallContactSet& w, double dt) const;

  // The constraint violation (struct Violation) of the present impulses and velocities over
  // this set of contacts, after begin() (it reads the walls' normal velocities of the sweeps):
  // one pass, nothing written, no allocation, no MPI (a caller across ranks takes the maximum).
  Violation violation(const Particles& p, const std::vector<Wall>& walls, const ContactSet& c,
                      const WallContactSet& w, const NlgsParameters& prm) const;

  // begin, sweeps until the criterion is met or the cap, finish: the whole solve on one rank.
  NlgsReport solve(Particles& p, std::vector<Wall>& walls, ContactSet& c, WallContactSet& w,
                   const NlgsParameters& prm, std::uint64_t step);

 private:
  std::vector<std::uint32_t> blocks_;
  std::vector<double> wall_vn_, wall_inv_mass_, wall_mu_;
};

}  // namespace wetcd
