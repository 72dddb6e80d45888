#pragma once
// The stages of a dry Contact Dynamics step, in pipeline order:
// neighbour search (migration, curve order, ghosts, contacts) -> predict free velocities ->
// contact solve (NLGS across ranks) -> integrate.
#include <memory>

#include "wetcd/app/pipeline.hpp"
#include "wetcd/contact/contact_detection.hpp"
#include "wetcd/contact/nlgs_solver.hpp"
#include "wetcd/contact/space_filling_curve.hpp"
#include "wetcd/contact/verlet_list.hpp"
#include "wetcd/parallel/context.hpp"
#include "wetcd/scene/scene.hpp"

namespace wetcd {

// Moves grains to the owners of their bins (repartitioning when the load is uneven), orders
// the owned grains along the space-filling curve, builds the ghost layer, and finds this
// step's contacts by linked cells, warm-started from last step's impulses (matched by ids).
// Liquid bridges travel the same way, and every bridged pair enters the contact solve even
// when its gap exceeds the search margin (the bridge's attraction acts through it).
// With a Verlet skin > 0 (contact.verlet_skin, absolute here) the pairs come from a Verlet list,
// rebuilt when a grain may have moved too far since its build, when the owned or ghost grains
// changed, and at the first step after every checkpoint_every-th step (so that a restart from
// such a checkpoint, which starts without a list, rebuilds where the whole run does). Each full
// search counts in SimulationState::neighbour_rebuilds.
class NeighbourSearch : public Stage {
 public:
  NeighbourSearch(std::shared_ptr<parallel::Context> ctx, const Domain& domain, double curve_cell,
                  double search_margin, double reach_limit, double verlet_skin = 0,
                  std::uint64_t checkpoint_every = 0);
  std::string name() const override { return "neighbour_search"; }
  void run(SimulationState& s) override;

 private:
  std::shared_ptr<parallel::Context> ctx_;
  SpaceFillingCurveOrder curve_;
  ContactDetection detection_;
  double search_margin_, reach_limit_;
  std::unique_ptr<VerletList> verlet_;  // null: a full search every step
  std::uint64_t checkpoint_every_ = 0;
  ContactSet next_;
  WallContactSet next_walls_;
  std::vector<parallel::ContactRecord> records_;
  std::vector<parallel::WallContactRecord> wall_records_;
  std::vector<parallel::BridgeRecord> bridge_records_;
};

// v* = v + dt g for mobile grains (ghosts too: they are copies); the wall box measures the
// walls' present areas and distances (WallBox::measure), then each wall takes its control's step
// (Wall::advance: a stress wall gains dt * stress * area / mass along its normal, a strain-rate
// wall moves at strain_rate * distance).
class PredictFreeVelocities : public Stage {
 public:
  std::string name() const override { return "predict"; }
  void run(SimulationState& s) override;
};

// Block Gauss-Seidel: NLGS sweeps inside the rank, then ghost corrections summed into their
// owners and owners' velocities sent back, stress walls' velocity changes summed, and the
// residual reduced over all ranks — once per sweep. The stopping test is solver.criterion: the
// relative impulse change of a sweep, or the constraint violation (NlgsSolver::violation, one
// pass and one max-reduction of two numbers) every solver.check_every sweeps and at the last;
// under the first the violation is measured once, after the last sweep, on the steps that ask
// for it (SimulationState::measure_violation: series rows). A step that ends at
// solver.max_iterations without meeting its criterion counts in SimulationState::capped_steps.
class ContactSolve : public Stage {
 public:
  ContactSolve(std::shared_ptr<parallel::Context> ctx, const NlgsParameters& prm) : ctx_(std::move(ctx)), prm_(prm) {}
  std::string name() const override { return "contact_solve"; }
  void run(SimulationState& s) override;

 private:
  void reduce_walls(std::vector<double>& vn, double* sums, std::size_t count);
  // Grains glued to a stress-controlled wall move with it: the impulse changes of their
  // contacts go to the wall's normal velocity after each sweep (Jacobi between the wall and its
  // glued grains, like the ranks), and the grains take the wall's velocity.
  void find_glued(const SimulationState& s);
  void push_glued_walls(SimulationState& s, std::vector<double>& vn);
  void move_glued(SimulationState& s, const std::vector<double>& vn);
  struct GluedContact {
    std::uint32_t contact, wall;
    double sign;  // +1: the glued grain is j (gets +r), -1: it is i
    double rx, ry, rz;  // impulse already passed to the wall
  };
  std::vector<GluedContact> glued_contacts_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> glued_grains_;  // (local index, wall) of stress walls
  std::shared_ptr<parallel::Context> ctx_;
  NlgsParameters prm_;
  NlgsSolver solver_;
  std::vector<double> wall_vn_start_, wall_copies_, reduction_;
  // The walls whose normal velocity is an unknown of the solve (stress walls); only they take
  // part in the reductions across ranks. Empty without a stress wall.
  std::vector<std::uint32_t> free_walls_;
};

// Implicit Euler: x(t+dt) = x(t) + dt v(t+dt); walls move with their velocity. Measures the
// overlaps left at the new positions.
class IntegratePositions : public Stage {
 public:
  IntegratePositions(std::shared_ptr<parallel::Context> ctx, const Domain& domain)
      : ctx_(std::move(ctx)), detection_(domain) {}
  std::string name() const override { return "integrate"; }
  void run(SimulationState& s) override;

 private:
  std::shared_ptr<parallel::Context> ctx_;
  ContactDetection detection_;  // for its overlap measure
};

// Builds the pipeline a dry scene needs: nothing moves when all grains are fixed and no wall
// moves, so such a scene gets no contact solve.
void add_dry_stages(Pipeline& pipeline, const scene::Scene& scene, const SimulationState& state,
                    std::shared_ptr<parallel::Context> ctx, double rmax,
                    double reach_limit);

}  // namespace wetcd
