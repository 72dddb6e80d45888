#pragma once
// The pressure-controlled liquid model (chapter Sec. 3.4, 4.3; DESIGN.md Sec. 8) on a fixed pore
// network. Every pore body (cell) is Empty, Filling, Saturated or a Reservoir (entry) cell.
//  - Liquid cells (Filling, Saturated, Reservoir) exchange Hagen-Poiseuille fluxes through their
//    shared throats, q_ab = g_ab (Phi_a - Phi_b) (Eq. 11-12) with the potential Phi = p - rho_l g.x
//    (hydrostatics).
//  - Saturated cells are the unknowns of the linear system: interior ones conserve volume (Eq. 9);
//    front cells (with a meniscus into an Empty neighbour) take the net flux Q_eff (Eq. 10) into
//    their menisci, linearised by the menisci's capacitance dV/dp, so a step is stable for any dt.
//    Reservoir cells are Dirichlet values. A Filling cell draws liquid at most at the lowest
//    pressure that gives its throats stable menisci and never gives any: a complementarity
//    condition (Dirichlet sink at that bound, or free with zero net inflow), solved by an active set.
//  - After each (sub)step a front cell's content fixes its menisci (1-D root solve for r_men,
//    P = -2 gamma / r_men). Where a meniscus becomes unstable (i3: two menisci in one pore touch;
//    i4: a meniscus touches the opposite grain) the Empty pore is filled: it becomes a Filling cell
//    holding the menisci's liquid until inflow has filled it. A front cell whose menisci would be
//    thinner than d1 allows goes back to Filling.
// Liquid is moved only between cell contents and the reservoir account, so the liquid volume of
// the sample changes by exactly the reservoir inflow (to round-off).
//
// Moving grains (docs/PORES.md, "Moving grains"): move_grains() carries the network along with
// the grains and recomputes its coefficients; once it is no longer Delaunay the caller rebuilds
// it and adopt_network() carries the liquid onto the new cells. grain_forces() gives the
// liquid's forces on the grains (liquid_forces.hpp) for Contact Dynamics.
//
// Ranks: the network is replicated on every rank (built from the whole packing); the linear system is a distributed PETSc matrix whose rows (the unknown pressures)
// are split into contiguous ranges, and the solved pressures are gathered back to every rank.
#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "wetcd/core/domain.hpp"
#include "wetcd/core/vec3.hpp"
#include "wetcd/parallel/communicator.hpp"
#include "wetcd/pores/network_motion.hpp"
#include "wetcd/pores/meniscus.hpp"
#include "wetcd/pores/pore_network.hpp"
#include "wetcd/pores/pressure_system.hpp"

namespace wetcd::pores {

enum class PoreState : std::uint8_t { Empty = 0, Filling = 1, Saturated = 2, Reservoir = 3 };

// A run takes these from the scene's liquid.* keys (their defaults are in the pressure model's
// block of the parameter table, liquid/pressure/pressure_keys.cpp).
struct ImbibitionParameters {
  double surface_tension = 0;
  double contact_angle = 0;  // radians
  double viscosity = 0;
  double liquid_density = 0;
  Vec3 gravity;
  double reservoir_pressure = 0;  // at the entry layer's outer edge
  bool entry_top = false;         // reservoir on the high-z side
  double entry_depth = 0;         // length
  double drainage_lambda = 0;
  double tolerance = 0;           // relative residual of the pressure solve
  double substep_fill = 0;        // largest content change of a cell in a substep, of its pore volume
};

struct ImbibitionReport {
  int substeps = 0;             // of the last step
  int pressure_iterations = 0;  // summed over the last step's solves
  int pressure_solves = 0;      // of the last step
  std::uint64_t solves = 0, preconditioner_setups = 0;  // this run
  std::uint64_t filled = 0, drained = 0;  // this run
  std::uint64_t rebuilds = 0;             // networks adopted after the grains moved, this run
};

// What a step may change, kept to put it back when the step fails.
struct PoreLiquidSnapshot {
  bool has_network = false;  // set when the grains move (the network then changes too)
  PoreNetwork network;
  std::vector<PoreState> state;
  std::vector<double> content, pressure;
  double inflow = 0;
};

class PressureImbibition {
 public:
  PressureImbibition(PoreNetwork network, const ImbibitionParameters& params, const parallel::Communicator& comm);
  ~PressureImbibition();

  // Advances the liquid by dt: instabilities, then one linearly implicit pressure solve.
  void step(double dt);

  const PoreNetwork& network() const { return net_; }
  const std::vector<PoreState>& state() const { return state_; }
  const std::vector<double>& pressure() const { return pressure_; }  // liquid cells; 0 in Empty ones
  const std::vector<double>& content() const { return content_; }    // liquid volume held by a cell
  const std::vector<double>& conductance() const { return g_; }      // per face
  // Meniscus radius of each face between a liquid cell and an Empty one (0 elsewhere).
  std::vector<double> meniscus_radius() const;
  double liquid_volume() const;  // in non-reservoir cells
  double reservoir_inflow() const { return inflow_; }
  std::uint64_t saturated_pores() const;  // Saturated + Filling (non-reservoir)
  double front_height() const;            // mean z of the front cells' centres
  const ImbibitionReport& report() const { return report_; }
  // The pressure solves' preconditioner policy (PressureSystem::set_preconditioner_reuse; from
  // -pressure_reuse_iterations by default). With N > 0 the system's rows are the liquid cells and
  // two layers of empty ones, the cells that are no unknown of a pass held as decoupled rows, so
  // that the pattern, and with it the AMG hierarchy, survives the active set's passes, substeps
  // and steps; the pressures agree with the N = 0 path within the solver tolerance.
  void set_preconditioner_reuse(int rebuild_iterations) { system_->set_preconditioner_reuse(rebuild_iterations); }
  // Throats whose cell centres (nearly) coincide, given the centroid path length instead.
  std::uint64_t short_throats() const { return short_throats_; }
  // Throats closed by overlapping grains (no flow through them).
  std::uint64_t closed_throats() const { return closed_throats_; }
  std::size_t grains() const { return grains_; }  // grain slots the network's vertices refer to

  // ---- moving grains
  // The grains moved by `displacement` (per grain slot, the minimum periodic image): the
  // network's vertices follow, its geometry and coefficients are recomputed, the reservoir
  // cells take their new hydrostatic pressure. Returns the Delaunay test of the moved network;
  // where it fails the coefficients are left to adopt_network(), which must follow before step().
  DelaunayCheck move_grains(std::span<const Vec3> displacement, std::array<bool, 3> wall_axis, double tolerance);
  // Replaces the network by `rebuilt` (the same grains' new triangulation) and carries the
  // liquid over: each old cell's liquid goes, in five equal parts, to the new cells holding its
  // centroid and the midpoints between centroid and vertices (periodic images wrapped by
  // `domain`); the new cells' states follow from what they received (docs/PORES.md).
  void adopt_network(PoreNetwork rebuilt, const Domain& domain);
  // The same transfer from another network's liquid onto this one (a restart whose checkpoint
  // network differs from the one the grains give now). `old` needs its vertex positions,
  // cell_vertex and pore_volume only. The reservoir account is kept as it is.
  void carry_liquid(const PoreNetwork& old, const std::vector<PoreState>& state, const std::vector<double>& content,
                    const std::vector<double>& pressure, const Domain& domain);
  // Forces of the liquid on the grains (pore bodies and menisci), 3 per grain slot.
  void grain_forces(std::vector<double>& force) const;
  void save(PoreLiquidSnapshot& s, bool with_network) const;
  void restore(const PoreLiquidSnapshot& s);

  // Initial state: Reservoir cells at the entry, everything else Empty.
  void reset();
  // Restores a saved state (restart); sizes must match the network.
  void restore(const std::vector<PoreState>& state, const std::vector<double>& content,
               const std::vector<double>& pressure, double inflow);

 private:
  // The face of cell c opposite its vertex k, in c's frame, with the gas in c or across the face.
  Throat cell_throat(std::size_t c, int k, bool gas_in_c) const;
  void prepare_network();
  bool entry_cell(std::size_t c) const;  // within entry_depth of the entry edge
  double d1_radius(const Throat& t) const;       // smallest r_men that d1 does not drain
  double sphere_radius(std::uint32_t v) const;   // vertex radius as the menisci see it
  double flow_length(std::size_t f);  // l_ij with the degenerate-centre fallback
  std::int64_t neighbour(std::size_t c, int k) const;  // cell across c's face k, or kNoCell
  double potential_offset(std::size_t c) const;  // rho_l g . x_c
  double menisci_volume(std::size_t c, double r) const;  // sum over c's faces to Empty cells
  double lowest_stable_radius(std::size_t c) const;      // the d1 bound of c's menisci
  bool is_liquid(std::size_t c) const { return state_[c] != PoreState::Empty; }
  // takes part in this step's flow (a group of unknowns with no anchor does not)
  bool flows(std::size_t c) const { return state_[c] != PoreState::Empty && !sits_out_[c]; }
  bool has_meniscus_face(std::size_t c) const;
  double capacitance(std::size_t c) const;  // dV/dp of a front cell's menisci
  void solve_pressures(double dt);
  void select_unknowns();
  void select_rows();  // the reuse path's rows: liquid cells and kRowMargin layers of empty ones
  void solve_unknowns(double dt);   // one pass's system on the unknowns alone
  void solve_all_rows(double dt);   // ... on the rows of select_rows()
  void count_solve(const PressureSolveResult& res);
  // Gathers the solved rows onto every rank and sets the pressure of their unknown cells.
  void spread_solution(const std::vector<std::uint32_t>& cell_of_row);
  double compute_fluxes(double dt);  // into delta_; largest relative content change
  void move_fluxes();                // commits delta_
  void update_fronts();
  void fire_instabilities();
  double front_radius(std::size_t c) const;  // r_men of a front / reservoir cell
  // Empty cell c's meniscus in throat k from its liquid neighbour `front`, where that one holds one.
  bool held_meniscus(std::size_t c, int k, std::size_t& front, Throat& t, Meniscus& m) const;
  double filling_pressure(std::size_t c) const;  // bound of a Filling cell's pressure

  PoreNetwork net_;
  ImbibitionParameters par_;
  parallel::Communicator comm_;
  std::vector<double> g_, stable_radius_;  // per face: conductance, d1 radius
  std::vector<PoreState> state_;
  std::vector<double> pressure_, content_;
  double inflow_ = 0, phi_reservoir_ = 0, z_edge_ = 0, point_radius_ = 0;
  ImbibitionReport report_;
  std::uint64_t short_throats_ = 0, closed_throats_ = 0;
  std::size_t grains_ = 0;
  std::unique_ptr<PressureSystem> system_;
  // scratch of the linear system, reused
  std::vector<std::int64_t> unknown_index_, row_index_;
  std::vector<std::uint32_t> row_cell_;
  std::vector<std::uint32_t> unknown_cell_, to_fill_;
  std::vector<Coupling> couplings_;
  std::vector<double> phi_owned_, phi_all_, capacity_, sources_;
  std::vector<char> sits_out_, filling_bound_;
  std::vector<double> bound_pressure_, pressure_start_;
  std::vector<double> delta_;
  double delta_inflow_ = 0;
  std::vector<std::int64_t> component_;
  std::vector<std::uint32_t> queue_;
  std::vector<int> counts_, displs_;
};

}  // namespace wetcd::pores
