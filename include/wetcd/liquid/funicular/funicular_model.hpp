#pragma once
// The funicular liquid model (chapter Sec. 3.3, 4.2; docs/FUNICULAR.md): liquid bridges and
// clusters on the pore network of a packing (funicular::FunicularLiquid), driven by a source
// (condensation, injection) and the film flux of Eq. 8. The network and the liquid are the same
// on every rank (each rank computes them alike), so the liquid does not depend on the rank
// count. With moving grains the network follows them (rebuilt once no longer Delaunay, the
// liquid carried over) and the liquid's forces enter the next step's free velocities.
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "wetcd/io/xdmf.hpp"
#include "wetcd/liquid/funicular/funicular_liquid.hpp"
#include "wetcd/liquid/pressure/pressure_stages.hpp"
#include "wetcd/pores/triangulation.hpp"
#include "wetcd/liquid/liquid_model.hpp"
#include "wetcd/liquid/model_registry.hpp"
#include "wetcd/scene/scene.hpp"

namespace wetcd {

// Moving grains: the positions the network follows, the liquid's forces, the triangulation.
struct FunicularMotion : GrainLiquidForces {
  using GrainLiquidForces::GrainLiquidForces;
  Domain domain;
  double delaunay_tolerance = 1e-6;
  std::array<bool, 3> wall_axis{false, false, false};  // axes closed by walls
  std::vector<pores::WallPlane> planes;               // the walls where the network has them
  std::function<pores::PoreNetwork(std::span<const Vec3>, const std::vector<pores::WallPlane>&)> triangulate;
  double imbalance = 0;  // of the last forces (FunicularLiquid::grain_forces)
  std::vector<double> radius;  // by slot
  double void_volume = 0;      // of the sample at the positions followed (the liquid content's denominator)
  // Gathers the grains, moves the network with them or (once no longer Delaunay, or `rebuild`)
  // triangulates them anew and carries the liquid over.
  // A wall that moved takes its feet along.
  void follow(funicular::FunicularLiquid& liquid, const Particles& p, const std::vector<Wall>& walls,
              const parallel::Communicator& comm, bool rebuild);
  // The walls as planes of the triangulation, into `out` (reused: no allocation per step).
  static void wall_planes(const std::vector<Wall>& walls, std::vector<pores::WallPlane>& out);
  // New bridges where grains touch (after follow): the contacts of this rank that
  // pendular::contact_forms_bridge accepts, between grains without a living bridge and with film
  // liquid, gathered over the ranks (sorted, so that every rank forms the same bridges) and formed
  // by FunicularLiquid::form_bridges. Returns the number formed.
  std::uint64_t form_bridges(funicular::FunicularLiquid& liquid, const SimulationState& s,
                             const parallel::Communicator& comm, const scene::LiquidSpec& spec);
  std::vector<std::uint64_t> touching;                              // scratch: lo << 32 | hi (slots)
  std::vector<std::pair<std::uint32_t, std::uint32_t>> touching_pairs;  // scratch
  // The forces at the positions followed; `followed` becomes the gathered positions first.
  void settle(const funicular::FunicularLiquid& liquid);
};

// The void of the sample, the denominator of the liquid content: the box (periodic axes), the
// space between the two walls of an axis, or the grains' extent along an open axis, less the
// grains' volume.
double sample_void_volume(std::span<const Vec3> slot_position, std::span<const double> radius, const Domain& domain,
                          const std::vector<Wall>& walls);

class FunicularModel : public LiquidModel {
 public:
  explicit FunicularModel(const LiquidModelSetUp& setup);
  void start(SimulationState& s) override;
  void restore(SimulationState& s, const io::StateRecord& r) override;
  void add_stages(Pipeline& pipeline, SimulationState& s, std::shared_ptr<parallel::Context> ctx) override;
  std::vector<std::string> series_columns() const override;
  void append_series(const SimulationState& s, const parallel::Communicator& comm, std::vector<double>& row) override;
  void before_checkpoint(SimulationState& s, const parallel::Communicator& comm, bool at_failure) override;
  void record(const SimulationState& s, const FileRows& rows, std::span<const parallel::ParticleRecord> particles,
              io::StateRecord& r) const override;
  void snapshot_written(const std::string& file, double time) override;
  void snapshot_found(const std::string& file, double time, const io::StateRecord& r) override;
  void write_snapshot_index(const std::string& dir) const override;

  const funicular::FunicularLiquid& liquid() const { return *liquid_; }

 private:
  // The network of the grains (every rank holds every grain here) and an empty liquid on it.
  void build(const SimulationState& s);
  pores::PoreNetwork triangulate(std::span<const Vec3> slot_position, const std::vector<pores::WallPlane>& walls);
  void fill_cluster_record(io::StateRecord& r) const;  // rank 0's rows

  scene::Scene& scene_;
  parallel::Communicator comm_;
  std::string restart_file_;
  std::shared_ptr<const liquid::BridgeLaw> law_;
  std::shared_ptr<funicular::FunicularLiquid> liquid_;
  std::vector<std::uint64_t> slot_id_;  // grain id of each slot (ascending)
  double void_volume_ = 0;              // the denominator of the liquid content
  std::vector<io::PoreXdmfEntry> snapshots_;
  funicular::Report reported_;          // counters at the last series row
  pores::TriangulationInput tri_input_;
  std::vector<double> slot_radius_, slot_x_, slot_y_, slot_z_;
  std::shared_ptr<FunicularMotion> motion_;  // moving grains only
};

std::unique_ptr<LiquidModel> make_funicular_model(const LiquidModelSetUp& setup);

}  // namespace wetcd
