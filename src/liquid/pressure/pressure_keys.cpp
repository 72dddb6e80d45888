#include "wetcd/liquid/pressure/pressure_keys.hpp"

namespace wetcd {

using scene::Bound;
using scene::ValueType;
using B = Bound;
using VT = ValueType;

std::vector<scene::Parameter> pressure_parameters() {
  return {
      {"liquid.viscosity", VT::Real, "1", "force*time/length^2", B::Positive, false,
       "Dynamic viscosity eta of the liquid (pressure model): throat conductance g = pi r_eff^4 / (8 eta l), Eq. 12."},
      {"liquid.density", VT::Real, "0", "mass/length^3", B::NonNegative, false,
       "Density of the liquid (pressure model): the hydrostatic pressure rho_l g . x enters the fluxes and the "
       "reservoir; 0 ignores gravity in the liquid."},
      {"liquid.reservoir_pressure", VT::Real, std::nullopt, "force/length^2", B::None, false,
       "Liquid pressure P of the reservoir at the entry layer's outer edge (pressure model; required there), "
       "relative to the gas. The chapter's front uses P R / gamma = -3."},
      {"liquid.entry_side", VT::Choice, "top", "-", B::None, false,
       "Side of the packing along z where the reservoir is connected (pressure model).", {"top", "bottom"}},
      {"liquid.entry_depth", VT::Real, std::nullopt, "length", B::Positive, false,
       "Pore cells with a grain centre within this distance of the outermost grain centre on the entry side are "
       "entry cells, saturated at the reservoir pressure (pressure model). Default: the largest grain radius."},
      {"liquid.drainage_lambda", VT::Real, "0.15", "-", B::Positive, false,
       "Drainage parameter lambda of criterion d1: a meniscus drains when its height falls below lambda R "
       "(pressure model; chapter Sec. 3.3.2, best agreement with experiments at 0.15)."},
      {"liquid.pressure_tolerance", VT::Real, "1e-12", "-", B::Positive, false,
       "Relative residual at which the pressure solve (KSP, options prefix -pressure_) stops (pressure model)."},
      {"liquid.substep_fill", VT::Real, "0.25", "-", B::Positive, false,
       "Largest change of a front or filling pore cell's content in one substep of the pressure model, as a fraction "
       "of its pore volume (at most 1): a substep that would change a cell by more is shortened. Fewer, longer "
       "substeps at a larger value (fewer pressure solves a step); the menisci's capacitance is linearised over "
       "a substep and fills and drains are checked only between substeps."},
      {"liquid.delaunay_tolerance", VT::Real, "1e-6", "-", B::Positive, false,
       "Moving grains (pressure and funicular models): the pore network is rebuilt once a vertex lies inside a neighbouring "
       "cell's circumsphere by more than this fraction of its squared radius, or a cell turns over."},
  };
}

void read_pressure_keys(const scene::LiquidKeys& keys, scene::LiquidSpec& L) {
  const YAML::Node lq = keys.liquid;
  L.viscosity = lq["viscosity"].as<double>();
  L.liquid_density = lq["density"].as<double>();
  L.entry_top = lq["entry_side"].as<std::string>() == "top";
  L.drainage_lambda = lq["drainage_lambda"].as<double>();
  L.pressure_tolerance = lq["pressure_tolerance"].as<double>();
  if (!(L.pressure_tolerance < 1)) keys.fail("liquid.pressure_tolerance", "expected a value in (0, 1)");
  L.substep_fill = lq["substep_fill"].as<double>();
  if (!(L.substep_fill <= 1))
    keys.fail("liquid.substep_fill", "expected a fraction of a pore volume in (0, 1], got " + std::to_string(L.substep_fill));
  L.delaunay_tolerance = lq["delaunay_tolerance"].as<double>();
  if (!(L.delaunay_tolerance < 1)) keys.fail("liquid.delaunay_tolerance", "expected a value in (0, 1)");
  if (keys.active) {
    if (!lq["reservoir_pressure"]) keys.fail("liquid.reservoir_pressure", "required by liquid.model: pressure");
    L.reservoir_pressure = lq["reservoir_pressure"].as<double>();
    if (!(L.reservoir_pressure < 0))
      keys.fail("liquid.reservoir_pressure", "expected a negative pressure (a wetting liquid under suction, "
                                             "concave menisci), got " + std::to_string(L.reservoir_pressure));
    if (lq["entry_depth"]) L.entry_depth = lq["entry_depth"].as<double>();  // else: the largest radius, at set-up
  }
}

std::string pressure_reference() {
  return "| column | unit | meaning |\n|---|---|---|\n"
        "| `liquid_volume` | length^3 | liquid held by the sample's pores (entry cells excluded); equals "
        "`reservoir_inflow` to round-off |\n"
        "| `reservoir_inflow` | length^3 | cumulative volume that entered from the reservoir (negative: left) |\n"
        "| `saturated_pores` | - | pore cells full or being filled (entry cells excluded) |\n"
        "| `front_height` | length | mean z of the centres of the liquid cells that border an empty one |\n"
        "| `pressure_iterations` | - | KSP iterations of the last step's pressure solves |\n"
        "| `pores_filled`, `pores_drained` | - | pores imbibed (i3, i4), and full pores whose menisci drained "
        "(d1) so that they are filling again, since the previous row |\n"
        "| `liquid_substeps` | - | substeps of the last step (a substep in which a front or filling cell would "
        "change its content by more than `liquid.substep_fill` of its pore volume is shortened) |\n"
        "| `network_rebuilds` | - | moving grains: pore networks triangulated anew since the previous row (no "
        "longer Delaunay, `liquid.delaunay_tolerance`, or a checkpoint written) |\n"
        "| `liquid_force` | force | moving grains: sum over the grains of the magnitude of the pore liquid's force "
        "(pore bodies and menisci, docs/PORES.md); 0 with fixed grains |\n"
        "\nSnapshots and checkpoints of pressure scenes hold `/pores` (the network is the same on every rank): "
        "`vertex_position` (V x 3, periodic images and wall feet included), `vertex_grain` (grain id), "
        "`cell_vertex` (C x 4), `cell_volume` (free pore volume), `cell_state` (0 empty, 1 filling, 2 saturated, "
        "3 entry), `cell_saturation` (content / pore volume), `cell_content`, `cell_pressure`, `cell_centre` "
        "(C x 3), `face_cells` (F x 2, -1 outside), `face_area` (free throat area), `face_r_eff`, "
        "`face_conductance`, `face_meniscus_radius` (0 where no meniscus) and `reservoir_inflow`. "
        "`pores.xdmf` beside the snapshots shows the cells in ParaView (threshold `state` >= 1 for the liquid "
        "body, colour by `pressure`).\n";
}

}  // namespace wetcd
