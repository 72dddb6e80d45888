#pragma once
// The contact solve of Contact Dynamics: non-linear Gauss-Seidel (Moreau; chapter Sec. 3.1, DESIGN.md Sec. 4).
// Unknowns are the contact impulses over the step. Each contact's local problem is solved
// exactly: Signorini with the gap term (u_n >= -gap/dt at the end of the step, complementary
// to r_n >= 0), then Coulomb (|r_t| <= mu r_n; for spheres the tangential Delassus block is
// isotropic, so the projection of the sticking trial onto the disc is exact). A liquid
// bridge shifts both bounds by its cohesive impulse dt F_cap (ContactSet::cohesion).
// The kernel sees only the arrays it works on and never calls MPI; a caller that spreads
// contacts over ranks exchanges velocity corrections between sweeps, and reduces the
// constraint violation (a maximum, exact in any order) where it checks it.
//
// solver.method picks the iteration (all three share the local solve's cone and bounds, so
// they have the same fixed points):
//  nlgs  projected Gauss-Seidel, optionally over-relaxed (solver.relaxation w: the local
//        solution's increment times w, projected back onto the bounds; w = 1 is plain NLGS);
//  nncg  nonsmooth nonlinear conjugate gradient (Silcowitz, Niebe, Erleben 2010): each NLGS
//        sweep's impulse change d is the steepest descent of the merit; before the next sweep
//        the iterate moves by beta p, p <- beta p + d, beta = |d|^2 / |d_prev|^2
//        (Fletcher-Reeves), restarted (beta = 0) where beta > 1;
//  apgd  Nesterov-accelerated projected gradient (after Mazhar, Heyn, Negrut, Tasora 2015):
//        a Jacobi step r <- Proj(y - t D^-1 (W y + b)) on all contacts at once (D the contacts'
//        diagonal Delassus entries), then y <- r + beta (r - r_prev) projected; the step t
//        follows a secant estimate of the largest eigenvalue of D^-1 W, the momentum restarts
//        where the gradient points along the last move (O'Donoghue-Candes).
// What the accelerated methods need globally is a few sums of one sweep (SweepSums), summed
// over ranks with the residual in the one reduction per sweep, then handed to accelerate().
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

enum class SolverMethod { Nlgs, Nncg, Apgd };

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
  SolverMethod method = SolverMethod::Nlgs;
  double relaxation = 1;   // nlgs: over-relaxation factor w (1: plain NLGS)
  bool warm_start = true;  // false: every step starts from zero impulses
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
  // The accelerated methods' global quantities of the sweep (0 for nlgs), summed over ranks:
  //  nncg: a = |d|^2 of the sweep's Gauss-Seidel change d;
  //  apgd: a = g(y).(r - r_prev) (restart test), b = |D^-1/2 (g(y) - g(y_prev))|^2,
  //        c = |D^1/2 (y - y_prev)|^2 (secant estimate of the step).
  double a = 0, b = 0, c = 0;
  static constexpr std::size_t kCount = 5;
  void to(double* x) const { x[0] = change, x[1] = total, x[2] = a, x[3] = b, x[4] = c; }
  void from(const double* x) { change = x[0], total = x[1], a = x[2], b = x[3], c = x[4]; }
};

class NlgsSolver {
 public:
  // Applies the warm start (last step's impulses) to the free velocities, or zeroes the
  // impulses (warm_start false), and takes the walls' normal velocities as bodies of the sweep;
  // sizes the accelerated methods' work arrays (no allocation in the sweeps that follow).
  // The NlgsParameters overload is the one that reads method and warm_start.
  void begin(Particles& p, const std::vector<Wall>& walls, ContactSet& c, WallContactSet& w,
             const NlgsParameters& prm);
  void begin(Particles& p, const std::vector<Wall>& walls, const ContactSet& c, const WallContactSet& w);
  // One Gauss-Seidel sweep over the contacts in blocks, the block order shuffled by a
  // generator seeded with (seed, step, sweep) only, so that a restart repeats it exactly.
  // nncg: first the pending conjugate step, then the sweep; apgd: a Jacobi gradient step on
  // every contact, then the momentum, both in the one pass of velocity updates.
  SweepSums sweep(Particles& p, const std::vector<Wall>& walls, ContactSet& c, WallContactSet& w,
                  const NlgsParameters& prm, std::uint64_t step, std::uint64_t sweep);
  // After the sweep's sums are reduced over ranks (same numbers on every rank): the next
  // sweep's conjugate coefficient (nncg) or step and momentum (apgd). Nothing for nlgs.
  void accelerate(const SweepSums& global, const NlgsParameters& prm);
  // apgd: the bound on the largest eigenvalue of D^-1 W behind the first step, after begin();
  // a caller across ranks takes the maximum over ranks and sets it (one reduction per step).
  double initial_bound() const;
  void set_initial_bound(double bound);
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
  template <bool kRelaxed, bool kSquares>
  SweepSums gauss_seidel(Particles& p, const std::vector<Wall>& walls, ContactSet& c, WallContactSet& w,
                         const NlgsParameters& prm, std::uint64_t step, std::uint64_t it);
  double initial_bound(const Particles& p, const ContactSet& c, const WallContactSet& w);
  void conjugate_step(Particles& p, const std::vector<Wall>& walls, ContactSet& c, WallContactSet& w);
  SweepSums apgd_sweep(Particles& p, const std::vector<Wall>& walls, ContactSet& c, WallContactSet& w,
                       const NlgsParameters& prm);

  std::vector<std::uint32_t> blocks_;
  std::vector<double> wall_vn_, wall_inv_mass_, wall_mu_;
  // Work arrays of the accelerated methods, pair contacts then wall contacts, 3 per contact:
  //  nncg: d (this sweep's change), p (conjugate direction);
  //  apgd: d (r_prev, the last projected gradient iterate), p (g(y_prev)), q (y_prev), e (r).
  std::vector<double> d_, p_, q_, e_;
  double beta_ = 0, last_a_ = 0;     // nncg: pending coefficient, |d|^2 of the last sweep
  double step_ = 0, theta_ = 1;      // apgd: step t (in units of D^-1), Nesterov's theta
  bool restart_ = true;              // apgd: no momentum in the next sweep
  bool have_prev_ = false;           // apgd: y_prev and g(y_prev) exist (secant)
  std::vector<std::uint32_t> counts_;  // apgd: contacts per grain (initial bound)
  SolverMethod method_ = SolverMethod::Nlgs;
};

}  // namespace wetcd
