#include "wetcd/scene/parameter_table.hpp"

#include <algorithm>
#include <sstream>

namespace wetcd::scene {

namespace {
using VT = ValueType;
using B = Bound;

std::vector<Parameter> build_table() {
  return {
      {"name", VT::Text, std::nullopt, "-", B::None, true, "Name of the scene; default output directory is out/NAME."},
      {"domain.min", VT::Vector3, std::nullopt, "length", B::None, true, "Lower corner of the simulation box."},
      {"domain.max", VT::Vector3, std::nullopt, "length", B::None, true, "Upper corner of the simulation box."},
      {"domain.periodic", VT::AxisList, "[]", "-", B::None, false,
       "Periodic axes (minimum image). Each periodic extent must be at least twice the interaction range."},
      {"gravity", VT::Vector3, "[0, 0, 0]", "length/time^2", B::None, false, "Gravitational acceleration."},
      {"particles.density", VT::Real, std::nullopt, "mass/length^3", B::Positive, true, "Grain density."},
      {"particles.list", VT::Rows, std::nullopt, "length, length/time", B::None, false,
       "Explicit grains, rows [x, y, z, r] or [x, y, z, r, vx, vy, vz]. One of list, file, generate."},
      {"particles.file", VT::Path, std::nullopt, "-", B::None, false,
       "Text file with one grain a line (x y z r [vx vy vz]); '#' starts a comment. Relative to the scene file."},
      {"particles.fixed", VT::Boolean, "false", "-", B::None, false,
       "Immobilise all grains (no contact solve is run)."},
      {"particles.generate.count", VT::Integer, std::nullopt, "-", B::AtLeastOne, true, "Number of grains."},
      {"particles.generate.radius", VT::Real, std::nullopt, "length", B::Positive, true,
       "Radius at random sequential addition (smallest radius if radius_max is set)."},
      {"particles.generate.radius_max", VT::Real, std::nullopt, "length", B::Positive, false,
       "Largest radius of a polydisperse packing: radii uniform in [radius, radius_max]. Default: radius."},
      {"particles.generate.solid_fraction", VT::Real, std::nullopt, "-", B::UnitInterval, false,
       "If set, all radii grow by one factor (frictionless Contact Dynamics rearranges the grains) until the "
       "grains fill this fraction of the region."},
      {"particles.generate.seed", VT::Integer, "1", "-", B::None, false, "Seed of the random placement."},
      {"particles.generate.region_min", VT::Vector3, std::nullopt, "length", B::None, false,
       "Lower corner of the region filled. Default: domain.min."},
      {"particles.generate.region_max", VT::Vector3, std::nullopt, "length", B::None, false,
       "Upper corner of the region filled. Default: domain.max."},
      {"particles.generate.growth_rate", VT::Real, "0.002", "-", B::Positive, false,
       "Largest relative radius increase per growth step."},
      {"particles.generate.overlap_tolerance", VT::Real, "1e-5", "-", B::Positive, false,
       "Growth ends when no overlap exceeds this fraction of the smallest radius."},
      {"walls[].name", VT::Text, std::nullopt, "-", B::None, true, "Name of the wall (series columns wall.NAME.*)."},
      {"walls[].point", VT::Vector3, std::nullopt, "length", B::None, true, "A point of the plane."},
      {"walls[].normal", VT::Vector3, std::nullopt, "-", B::None, true,
       "Normal pointing towards the grains (normalised on reading). Must be perpendicular to periodic axes."},
      {"walls[].velocity", VT::Vector3, "[0, 0, 0]", "length/time", B::None, false,
       "Prescribed velocity (kinematic wall); for a stress wall only its tangential part is prescribed."},
      {"walls[].stress", VT::Real, std::nullopt, "force/length^2", B::NonNegative, false,
       "Normal stress held by the wall; makes the wall stress controlled. Its normal must be along an axis."},
      {"walls[].mass", VT::Real, std::nullopt, "mass", B::Positive, false,
       "Mass of a stress-controlled wall. Default: the total mass of the grains."},
      {"walls[].friction", VT::Real, std::nullopt, "-", B::NonNegative, false,
       "Coulomb friction grain-wall. Default: contact.friction."},
      {"walls[].glue_depth", VT::Real, "0", "length", B::NonNegative, false,
       "Grains whose surface lies closer than this to the wall at the start are glued to it (a rough wall): "
       "they move rigidly with the wall (a stress-controlled wall carries their contacts' impulses), stay dry, "
       "and take part in no contact among themselves."},
      {"contact.friction", VT::Real, "0.3", "-", B::NonNegative, false, "Coulomb friction coefficient grain-grain."},
      {"contact.search_margin", VT::Real, "0.05", "-", B::Positive, false,
       "Pairs closer than this fraction of the smallest radius (plus twice the distance the fastest grain "
       "moves in a step) enter the contact solve."},
      {"solver.tolerance", VT::Real, "1e-5", "-", B::Positive, false,
       "NLGS stops when the relative impulse change of a sweep (sum of the increments over sum of the impulses, L1) falls below this."},
      {"solver.max_iterations", VT::Integer, "1000", "-", B::AtLeastOne, false, "Hard cap on NLGS sweeps per step."},
      {"solver.seed", VT::Integer, "12345", "-", B::None, false, "Seed of the block-random sweep order."},
      {"solver.block_size", VT::Integer, "128", "-", B::AtLeastOne, false,
       "Contacts per block of the randomised sweep order (blocks are shuffled, contacts within a block keep "
       "their locality order)."},
      {"time.dt", VT::Real, std::nullopt, "time", B::Positive, true, "Time step."},
      {"time.steps", VT::Integer, std::nullopt, "-", B::AtLeastOne, false,
       "Number of steps from step 0 (one of steps, end)."},
      {"time.end", VT::Real, std::nullopt, "time", B::Positive, false, "End time; steps = round(end / dt)."},
      {"output.every", VT::Integer, "100", "-", B::AtLeastOne, false, "Steps between series rows and progress lines."},
      {"output.snapshot_every", VT::Integer, "0", "-", B::None, false,
       "Steps between snapshots (0: only the final one)."},
      {"output.checkpoint_every", VT::Integer, "0", "-", B::None, false,
       "Steps between checkpoints (0: only the final one and on signals)."},
      {"parallel.imbalance_threshold", VT::Real, "1.2", "-", B::Positive, false,
       "Repartition (METIS) when the largest rank load (grains + contacts) exceeds this multiple of the mean."},
      {"parallel.rebalance_every", VT::Integer, "50", "-", B::AtLeastOne, false,
       "Steps between checks of the load imbalance."},
      {"parallel.skin", VT::Real, "1.0", "-", B::Positive, false,
       "Extra depth of the bins (and so of the ghost layer) beyond the interaction range, in units of "
       "the largest radius: the most a grain may move relative to a neighbour in one step."},
      {"liquid.model", VT::Choice, "none", "-", B::None, false,
       "Liquid model: none (dry), pendular (liquid bridges and films) or pressure (pressure-driven imbibition of the "
       "pore network from a reservoir, chapter Sec. 3.4). funicular is not available yet.",
       {"none", "pendular", "funicular", "pressure"}},
      {"liquid.surface_tension", VT::Real, "1", "force/length", B::Positive, false, "Surface tension gamma of the liquid."},
      {"liquid.contact_angle", VT::Real, "0", "degree", B::NonNegative, false,
       "Contact angle theta of the liquid on the grains, in [0, 90)."},
      {"liquid.content", VT::Real, "0", "-", B::NonNegative, false,
       "Liquid content Wc = V_liquid / V_void of the uniform profile, put into the grains' films in proportion to "
       "their surface. V_void: the volume the grains span (their extent along bounded axes, the domain's along "
       "periodic ones) minus the grain volume."},
      {"liquid.profile", VT::Choice, "uniform", "-", B::None, false,
       "Initial liquid: uniform (liquid.content) or gaussian in height (the film of a grain at height z is "
       "A exp(-(z - z0)^2 / sigma0^2), chapter Sec. 4.1).", {"uniform", "gaussian"}},
      {"liquid.gaussian_amplitude", VT::Real, "0", "length^3", B::NonNegative, false,
       "A: film volume of a grain at the centre of the gaussian profile."},
      {"liquid.gaussian_center", VT::Real, std::nullopt, "length", B::None, false,
       "z0 of the gaussian profile. Default: the middle of the domain in z."},
      {"liquid.gaussian_width", VT::Real, "1", "length", B::Positive, false, "sigma0 of the gaussian profile."},
      {"liquid.bridge_force", VT::Choice, "closed_form", "-", B::None, false,
       "Capillary force and rupture distance: closed_form (Willett et al. 2000: F = 2 pi R gamma cos(theta) / "
       "(1 + 1.05 S + 2.5 S^2), S = s sqrt(R/V); s_c = (1 + theta/2) (V^(1/3) + 0.1 V^(2/3)) in units of R) or table "
       "(interpolated Young-Laplace solutions, liquid.bridge_table). R is the harmonic mean 2 R1 R2 / (R1 + R2). "
       "Laplace pressures always come from the table.", {"closed_form", "table"}},
      {"liquid.bridge_table", VT::Path, std::nullopt, "-", B::None, false,
       "Young-Laplace bridge table written by `wetcd bridge-table`. Default: data/bridge_table.h5 of the wetcd "
       "source tree. Relative to the scene file."},
      {"liquid.max_bridge_volume", VT::Real, "0.057", "R^3", B::Positive, false,
       "V_max: a bridge holds at most this volume (units of R^3, R its harmonic mean radius); the excess goes "
       "to the films of its two grains."},
      {"liquid.threshold_volume", VT::Real, "0", "R^3", B::NonNegative, false,
       "V_c: a bridge exerts its capillary force only from this volume on (units of R^3)."},
      {"liquid.min_bridge_volume", VT::Real, "1e-150", "R^3", B::Positive, false,
       "A new bridge forms only where it would hold at least this volume (units of R^3, R the pair's harmonic "
       "mean radius); below it the liquid stays in the two films. A numerical floor: parcels of liquid that "
       "rupture and redistribution keep splitting reach the smallest doubles (a film of 3e-316 in "
       "input/shear_cell.yaml at step 19479), where the Laplace pressure's small-bridge similarity "
       "sqrt(V_table_min / V) and its slope (V^-3/2) overflow. The default lies far below any physical bridge and "
       "far above that range. (A bridge at contact pulls with 2 pi R gamma cos(theta) whatever its volume; to "
       "give small bridges no force, set liquid.threshold_volume.)"},
      {"liquid.formation_fraction", VT::Real, "1", "-", B::Positive, false,
       "Fraction of each grain's film that goes into the bridges the grain forms in a step (split equally "
       "among them), in (0, 1]."},
      {"liquid.redistribution", VT::Choice, "combined", "-", B::None, false,
       "Where the liquid of a ruptured bridge goes on each of its grains (chapter Sec. 3.2): equal shares to "
       "the grain's remaining bridges; pressure: in proportion to P_f - P_i with P_f = gamma / R; distance: "
       "inversely to the distance L_i from the rupture point; combined: A (P_f - P_i) / L_i (Mani et al.). "
       "A grain without bridges keeps it in its film.", {"equal", "pressure", "distance", "combined"}},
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
      {"liquid.delaunay_tolerance", VT::Real, "1e-6", "-", B::Positive, false,
       "Moving grains (pressure model): the pore network is rebuilt once a vertex lies inside a neighbouring "
       "cell's circumsphere by more than this fraction of its squared radius, or a cell turns over."},
      {"liquid.kappa", VT::Real, "0", "length^5/(force time)", B::NonNegativeOrInfinite, false,
       "Inverse flow resistance of the film between the bridges of a grain: 0 no flow; finite: dV_i/dt = kappa "
       "(mean P - P_i) over each grain's bridges (stepped linearly implicit); .inf: all bridges of a connected "
       "set of grains at one Laplace pressure after every step."},
  };
}
}  // namespace

const std::vector<Parameter>& parameter_table() {
  static const std::vector<Parameter> table = build_table();
  return table;
}

const Parameter* find_parameter(const std::string& path) {
  for (const auto& p : parameter_table())
    if (p.path == path) return &p;
  return nullptr;
}

bool is_section(const std::string& path) {
  const std::string prefix = path + ".";
  for (const auto& p : parameter_table())
    if (p.path.compare(0, prefix.size(), prefix) == 0) return true;
  return false;
}

std::string describe(ValueType t) {
  switch (t) {
    case VT::Real: return "number";
    case VT::Integer: return "integer";
    case VT::Boolean: return "true or false";
    case VT::Text: return "string";
    case VT::Choice: return "one of";
    case VT::Vector3: return "[x, y, z]";
    case VT::AxisList: return "list of x, y, z";
    case VT::Rows: return "list of rows of 4 or 7 numbers";
    case VT::Path: return "file path";
  }
  return "?";
}

std::string describe(Bound b) {
  switch (b) {
    case B::None: return "";
    case B::Positive: return "> 0";
    case B::NonNegative: return ">= 0";
    case B::NonNegativeOrInfinite: return ">= 0 or .inf";
    case B::UnitInterval: return "in (0, 1)";
    case B::AtLeastOne: return ">= 1";
  }
  return "";
}

std::string scene_keys_markdown() {
  std::ostringstream md;
  md << "# Scene keys\n\n"
        "Generated by `wetcd docs` from the parameter table that also validates every scene "
        "(src/scene/parameter_table.cpp); do not edit by hand.\n\n"
        "A scene is a YAML file. Unknown keys, wrong types, missing required keys and values outside "
        "their range are errors (exit code 1). `--set KEY=VALUE` overrides any key by its dotted path "
        "(`walls.0.stress` for a list item). `walls[]` keys belong to each item of the `walls` list.\n\n"
        "| key | type | default | unit | range | meaning |\n|---|---|---|---|---|---|\n";
  for (const auto& p : parameter_table()) {
    std::string type = describe(p.type);
    if (p.type == VT::Choice) {
      type += " ";
      for (std::size_t k = 0; k < p.choices.size(); ++k) type += (k ? ", " : "") + p.choices[k];
    }
    const std::string fallback = p.fallback ? "`" + *p.fallback + "`" : (p.required ? "required" : "-");
    std::string doc = p.doc;  // a pipe would end the table cell
    for (std::size_t at = doc.find('|'); at != std::string::npos; at = doc.find('|', at + 2)) doc.replace(at, 1, "\\|");
    md << "| `" << p.path << "` | " << type << " | " << fallback << " | " << p.unit << " | "
       << describe(p.bound) << " | " << doc << " |\n";
  }
  md << "\n## Series columns (series.csv)\n\n"
        "| column | unit | meaning |\n|---|---|---|\n"
        "| `step`, `time`, `dt` | -, time, time | steps completed, step * dt, the step |\n"
        "| `iterations`, `residual` | -, - | NLGS sweeps of the last step and its relative impulse change |\n"
        "| `contacts`, `wall_contacts` | - | grain-grain and grain-wall pairs in the contact solve (gap below the "
        "search margin), loaded or not |\n"
        "| `kinetic_energy`, `rotational_energy` | energy | translational plus rotational energy of the grains; "
        "its rotational part |\n"
        "| `max_overlap` | length | largest overlap of a solved pair at the end of the step |\n"
        "| `imbalance` | - | largest rank load (grains + contacts) over the mean; 1 on one rank |\n"
        "| `migrated` | - | grains moved to another rank since the start of this run (all ranks) |\n"
        "| `wall_seconds` | s | wall-clock time since the start of this run (process) |\n"
        "| `wall.NAME.position` | length | the wall's point projected on its normal (p . n) |\n"
        "| `wall.NAME.force` | force | normal load the grains put on the wall over the step (> 0 pushing) |\n"
        "| `stress_xx`, `stress_yy`, `stress_zz` | force/length^2 | Love-Weber stress of the contact network "
        "(sum of f (x) branch over grain-grain and grain-wall contacts) over the domain volume, compression > 0 |\n"
        "\nPendular scenes (`liquid.model: pendular`) add:\n\n"
        "| column | unit | meaning |\n|---|---|---|\n"
        "| `liquid_volume` | length^3 | all liquid: films plus bridges (conserved to round-off) |\n"
        "| `film_volume`, `bridge_volume` | length^3 | its two parts |\n"
        "| `bridges` | - | liquid bridges now |\n"
        "| `ruptures`, `bridges_formed` | - | bridges ruptured (criterion d3, or drained at kappa = .inf) and formed "
        "since the previous row |\n"
        "| `capillary_force` | force | sum of the bridges' capillary forces at the last step's start |\n"
        "| `film_flow_slowed` | - | grain-steps since the previous row whose film flow was slowed so that no bridge "
        "gave more than a quarter of its volume (finite kappa) |\n"
        "\nEvery snapshot and checkpoint holds `/particles/glued_wall` (N, int32): the index into `/walls` of the "
        "wall a grain is glued to (`walls[].glue_depth`), -1 for a free grain. The set is chosen once, at the start "
        "of a run; a restart takes it from the checkpoint (an older checkpoint without it: found again from the "
        "positions, with a warning).\n"
        "\nSnapshots and checkpoints of pendular scenes hold `/particles/film_volume` and `/bridges/ids` (B x 2, "
        "lower id first), `/bridges/volume`, `/bridges/pressure` (Laplace pressure at the written positions) and "
        "`/bridges/force` (capillary force at the step's start gap).\n"
        "\nPressure scenes (`liquid.model: pressure`, docs/PORES.md) add:\n\n"
        "| column | unit | meaning |\n|---|---|---|\n"
        "| `liquid_volume` | length^3 | liquid held by the sample's pores (entry cells excluded); equals "
        "`reservoir_inflow` to round-off |\n"
        "| `reservoir_inflow` | length^3 | cumulative volume that entered from the reservoir (negative: left) |\n"
        "| `saturated_pores` | - | pore cells full or being filled (entry cells excluded) |\n"
        "| `front_height` | length | mean z of the centres of the liquid cells that border an empty one |\n"
        "| `pressure_iterations` | - | KSP iterations of the last step's pressure solves |\n"
        "| `pores_filled`, `pores_drained` | - | pores imbibed (i3, i4), and full pores whose menisci drained "
        "(d1) so that they are filling again, since the previous row |\n"
        "| `liquid_substeps` | - | substeps of the last step (a substep in which a front or filling cell would "
        "change its content by more than a quarter of its pore volume is shortened) |\n"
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
  return md.str();
}

}  // namespace wetcd::scene
