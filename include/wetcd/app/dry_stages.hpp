#pragma once
// The stages of a dry Contact Dynamics step, in pipeline order:
// predict free velocities -> neighbour search -> contact solve -> integrate.
#include <memory>

#include "wetcd/app/pipeline.hpp"
#include "wetcd/contact/contact_detection.hpp"
#include "wetcd/contact/nlgs_solver.hpp"
#include "wetcd/contact/space_filling_curve.hpp"
#include "wetcd/scene/scene.hpp"

namespace wetcd {

// What the step started from, kept so that a failing step can still be checkpointed.
struct StepStart {
  std::vector<double> vx, vy, vz, wx, wy, wz;
  std::vector<Wall> walls;
  std::vector<double> rx, ry, rz;  // warm-start impulses of this step's contacts
  std::vector<double> wrx, wry, wrz;
  bool velocities_saved = false;  // set by predict
  bool impulses_saved = false;    // set by the neighbour search
};

// v* = v + dt g for mobile grains; stress walls gain dt * stress * area / mass along their
// normal; kinematic walls take their prescribed velocity.
class PredictFreeVelocities : public Stage {
 public:
  explicit PredictFreeVelocities(std::shared_ptr<StepStart> start) : start_(std::move(start)) {}
  std::string name() const override { return "predict"; }
  void run(SimulationState& s) override;

 private:
  std::shared_ptr<StepStart> start_;
};

// Sorts the particles along the space-filling curve (re-indexing last step's contacts), then
// finds this step's contacts by linked cells and warm-starts them.
class NeighbourSearch : public Stage {
 public:
  NeighbourSearch(const Domain& domain, double curve_cell, double search_margin, std::shared_ptr<StepStart> start);
  std::string name() const override { return "neighbour_search"; }
  void run(SimulationState& s) override;

 private:
  SpaceFillingCurveOrder curve_;
  ContactDetection detection_;
  double search_margin_;
  ContactSet next_;
  WallContactSet next_walls_;
  std::shared_ptr<StepStart> start_;
  std::vector<double> scratch_;
};

class ContactSolve : public Stage {
 public:
  explicit ContactSolve(const NlgsParameters& prm) : prm_(prm) {}
  std::string name() const override { return "contact_solve"; }
  void run(SimulationState& s) override;

 private:
  NlgsParameters prm_;
  NlgsSolver solver_;
};

// Implicit Euler: x(t+dt) = x(t) + dt v(t+dt); walls move with their velocity. Measures the
// overlaps left at the new positions.
class IntegratePositions : public Stage {
 public:
  explicit IntegratePositions(const Domain& domain) : detection_(domain) {}
  std::string name() const override { return "integrate"; }
  void run(SimulationState& s) override;

 private:
  ContactDetection detection_;  // for its overlap measure
};

// Builds the pipeline a dry scene needs: nothing moves when all grains are fixed and no wall
// is stress controlled, so such a scene gets no contact solve.
void add_dry_stages(Pipeline& pipeline, const scene::Scene& scene, const SimulationState& state,
                    std::shared_ptr<StepStart> start);

}  // namespace wetcd
