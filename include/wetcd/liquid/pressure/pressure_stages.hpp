#pragma once
// The stages of the pressure-controlled liquid model (chapter Sec. 3.4). After the dry step the
// pore network's liquid advances by one time step (PressureImbibition). With moving grains the
// network first follows the grains (rebuilt once it is no longer Delaunay), and the liquid's
// forces on the grains, computed at the end of the stage, enter the next step's free velocities
// (PoreLiquidForces, after "predict"). On a runtime failure the liquid state (and network) of the
// step's start is put back, so the checkpoint written then is consistent.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "wetcd/app/pipeline.hpp"
#include "wetcd/core/domain.hpp"
#include "wetcd/parallel/communicator.hpp"
#include "wetcd/pores/imbibition.hpp"

namespace wetcd {

// The grains' centres in grain-slot order (slot = rank of the global id), gathered from their
// owners onto every rank: the pore network is replicated. Buffers are reused.
class GrainPositions {
 public:
  explicit GrainPositions(std::vector<std::uint64_t> sorted_ids) : ids_(std::move(sorted_ids)), xyz_(ids_.size()) {}
  void gather(const Particles& p, const parallel::Communicator& comm);  // owned grains of every rank
  std::span<const Vec3> positions() const { return xyz_; }
  std::size_t slots() const { return ids_.size(); }
  std::int64_t slot(std::uint64_t id) const;  // -1 for an id not in the network
  const std::vector<std::uint64_t>& ids() const { return ids_; }

 private:
  std::vector<std::uint64_t> ids_;
  std::vector<Vec3> xyz_;
  std::vector<double> local_, all_;
  std::vector<int> counts_, displs_;
};

// The grains' positions (slot order) and a replicated liquid model's force on each slot, which
// PoreLiquidForces applies; the pressure and the funicular models of moving grains fill it.
struct GrainLiquidForces {
  explicit GrainLiquidForces(std::vector<std::uint64_t> sorted_ids) : positions(std::move(sorted_ids)) {}
  GrainPositions positions;
  std::vector<Vec3> followed;      // positions the network's vertices stand at (slot order)
  std::vector<Vec3> displacement;  // scratch
  std::vector<double> force;       // the liquid's force on each slot, 3 per slot
  // displacement = minimum image of (gathered positions - followed), slot by slot.
  void displacements(const Domain& domain);
};

// What the pore stages of moving grains share.
struct PoreGrainCoupling : GrainLiquidForces {
  explicit PoreGrainCoupling(std::vector<std::uint64_t> sorted_ids) : GrainLiquidForces(std::move(sorted_ids)) {}
  // Triangulates the grains at the given positions (slot order), as at the start.
  std::function<pores::PoreNetwork(std::span<const Vec3>)> rebuild;
  Domain domain;
  std::array<bool, 3> wall_axis{false, false, false};
  double delaunay_tolerance = 1e-6;
  // Gathers the positions, rebuilds the network there and carries the liquid over (a restart
  // rebuilds the same network from the same positions), then recomputes the forces.
  void rebuild_now(pores::PressureImbibition& model, const Particles& p, const parallel::Communicator& comm);
};

// v* += dt F / m for every mobile grain (owned and ghosts: ghosts are copies), F the pore
// liquid's force from the end of the last step.
class PoreLiquidForces : public Stage {
 public:
  explicit PoreLiquidForces(std::shared_ptr<const GrainLiquidForces> coupling) : coupling_(std::move(coupling)) {}
  std::string name() const override { return "pore_forces"; }
  void run(SimulationState& s) override;

 private:
  std::shared_ptr<const GrainLiquidForces> coupling_;
};

class PoreLiquidUpdate : public Stage {
 public:
  // `coupling` null: fixed grains (the network never changes).
  PoreLiquidUpdate(std::shared_ptr<pores::PressureImbibition> model, std::shared_ptr<PoreGrainCoupling> coupling,
                   const parallel::Communicator& comm)
      : model_(std::move(model)), coupling_(std::move(coupling)), comm_(comm) {}
  std::string name() const override { return "pore_liquid"; }
  void run(SimulationState& s) override;

 private:
  std::shared_ptr<pores::PressureImbibition> model_;
  std::shared_ptr<PoreGrainCoupling> coupling_;
  parallel::Communicator comm_;
  pores::PoreLiquidSnapshot saved_;  // the step's start, reused every step
};

}  // namespace wetcd
