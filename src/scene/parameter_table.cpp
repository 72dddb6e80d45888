#include "wetcd/scene/parameter_table.hpp"

#include <algorithm>
#include <sstream>

#include "wetcd/app/wall_controls.hpp"
#include "wetcd/contact/wall_shapes.hpp"
#include "wetcd/liquid/model_registry.hpp"
#include "wetcd/liquid/pendular/redistribution.hpp"
#include "wetcd/scene/protocol.hpp"

namespace wetcd::scene {

namespace {
using VT = ValueType;
using B = Bound;

// The registered wall shapes.
std::vector<std::string> wall_shape_names() {
  std::vector<std::string> names;
  for (const auto& w : wall_shapes()) names.push_back(w.name);
  return names;
}

// The registered liquid models.
std::vector<std::string> model_names() {
  std::vector<std::string> names;
  for (const auto& m : liquid_models()) names.push_back(m.name);
  return names;
}

std::vector<Parameter> build_table() {
  return {
      {"name", VT::Text, std::nullopt, "-", B::None, true, "Name of the scene; default output directory is out/NAME."},
      {"accuracy", VT::Choice, "balanced", "-", B::None, false,
       "Accuracy preset: the values of the keys it governs that the scene does not set (section Accuracy "
       "presets below): fast (loose solver, closed-form bridges), balanced (every key's default) or reference "
       "(tight, stall-proof solver, tabulated bridges). A key the scene sets always wins. `wetcd check` and "
       "scene.resolved.yaml say what each governed key resolved to and why.",
       accuracy_names()},
      {"domain.min", VT::Vector3, std::nullopt, "length", B::None, true, "Lower corner of the simulation box."},
      {"domain.max", VT::Vector3, std::nullopt, "length", B::None, true, "Upper corner of the simulation box."},
      {"domain.periodic", VT::AxisList, "[]", "-", B::None, false,
       "Periodic axes (minimum image). Each periodic extent must be at least twice the interaction range."},
      {"gravity", VT::Vector3, "[0, 0, 0]", "length/time^2", B::None, false, "Gravitational acceleration."},
      {"particles.density", VT::Real, std::nullopt, "mass/length^3", B::Positive, true, "Grain density."},
      {"particles.list", VT::Rows, std::nullopt, "length, length/time", B::None, false,
       "Explicit grains, rows [x, y, z, r] or [x, y, z, r, vx, vy, vz]. One of list, file, generate. Overlaps as for "
       "particles.file."},
      {"particles.file", VT::Path, std::nullopt, "-", B::None, false,
       "Text file with one grain a line (x y z r [vx vy vz]); '#' starts a comment. Relative to the scene file. "
       "Grains may overlap each other or a wall by at most 1e-5 of the smallest radius (what the packing generator "
       "leaves), so a generated packing written out reads back."},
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
      {"walls[].shape", VT::Choice, "plane", "-", B::None, false,
       "Shape of the wall (section Wall shapes below): plane, or cylinder (coaxial with z through walls[].point).",
       wall_shape_names()},
      {"walls[].point", VT::Vector3, std::nullopt, "length", B::None, true,
       "A point of the plane; of a cylinder's axis; the axis of an annulus and of a turning plane passes through it "
       "along z."},
      {"walls[].normal", VT::Vector3, std::nullopt, "-", B::None, false,
       "Normal pointing towards the grains (normalised on reading). Must be perpendicular to periodic axes. "
       "Required for a plane; a cylinder has none."},
      {"walls[].radius", VT::Real, std::nullopt, "length", B::Positive, false,
       "Radius of a cylinder (required for shape cylinder)."},
      {"walls[].side", VT::Choice, std::nullopt, "-", B::None, false,
       "Where a cylinder's grains lie: inside (distance from the axis below the radius; gap R - rho - r, normal "
       "towards the axis) or outside (gap rho - R - r, normal away from it). Required for shape cylinder.",
       {"inside", "outside"}},
      {"walls[].r_min", VT::Real, std::nullopt, "length", B::NonNegative, false,
       "A plane cut to an annulus (a part of a split floor): grains whose centre lies closer than r_min to the z "
       "axis through walls[].point have no contact with it. Needs a normal along z. Default: 0."},
      {"walls[].r_max", VT::Real, std::nullopt, "length", B::Positive, false,
       "Outer edge of the annulus: grains whose centre lies at r_max or farther from the axis have no contact "
       "with it; must exceed r_min. Needs a normal along z. Default: none (the whole plane beyond r_min)."},
      {"walls[].angular_velocity", VT::Real, "0", "1/time", B::None, false,
       "Angular velocity [rad/time] of a cylinder or a plane (normal along z) about the z axis through "
       "walls[].point (positive: counter-clockwise seen from +z). Its material velocity omega e_z x l at a "
       "contact (l: the contact's lever from the axis) enters the contact's relative velocity, so friction drags "
       "the grains along; the wall's shape does not change as it turns. A wall with an axis (a cylinder, an "
       "annulus or a turning plane) adds the series column wall.NAME.torque."},
      {"walls[].velocity", VT::Vector3, "[0, 0, 0]", "length/time", B::None, false,
       "Prescribed velocity (kinematic wall); for a stress wall only its tangential part is prescribed."},
      {"walls[].stress", VT::Real, std::nullopt, "force/length^2", B::NonNegative, false,
       "Normal stress held by the wall; makes the wall stress controlled. Its normal must be along an axis. The "
       "load is stress times the wall's present area: the product of the box's extents along the two other axes, "
       "each the distance between the two walls that bound it there (exactly one facing each way), else the "
       "domain's length (periodic axis, one wall or none)."},
      {"walls[].strain_rate", VT::Real, std::nullopt, "1/time", B::None, false,
       "Strain rate R held by the wall: every step its normal velocity is set to R L towards the opposite wall "
       "(L their distance at the step's start), so v / L = R (R > 0 compresses, R < 0 extends; against a fixed "
       "wall L_n = L_0 (1 - R dt)^n). Needs exactly one opposite "
       "wall (the opposite normal on the same axis); the normal must be along an axis. A kinematic wall to the "
       "contact solve; the tangential part of walls[].velocity is kept."},
      {"walls[].mass", VT::Real, std::nullopt, "mass", B::Positive, false,
       "Mass of a stress-controlled wall. Default: the total mass of the grains."},
      {"walls[].friction", VT::Real, std::nullopt, "-", B::NonNegative, false,
       "Coulomb friction grain-wall. Default: contact.friction. 0: a frictionless wall (the confining walls "
       "of a triaxial test), whose contacts carry normal impulses only."},
      {"walls[].glue_depth", VT::Real, "0", "length", B::NonNegative, false,
       "Grains whose surface lies closer than this to the wall at the start are glued to it (a rough wall): "
       "they move rigidly with the wall (a stress-controlled wall carries their contacts' impulses), stay dry, "
       "and take part in no contact among themselves."},
      {"contact.friction", VT::Real, "0.3", "-", B::NonNegative, false, "Coulomb friction coefficient grain-grain."},
      {"contact.search_margin", VT::Real, "0.05", "-", B::Positive, false,
       "Pairs closer than this fraction of the smallest radius (plus twice the distance the fastest grain "
       "moves in a step) enter the contact solve."},
      {"contact.verlet_skin", VT::Real, "0", "-", B::NonNegative, false,
       "Skin of a Verlet list, in units of the smallest radius. 0: the pairs are searched by linked cells every "
       "step. > 0: the search finds the pairs within the margin plus this skin, and the following steps take "
       "their contacts from that list, until a grain may have moved too far (the margin plus twice the largest "
       "displacement since the search exceeds the search's margin plus the skin: with a constant margin, a grain "
       "moved more than half the skin), a grain changed rank or ghost layer, or a checkpoint step passed. The "
       "contacts, and so the run, are the same bit for bit as with 0 (series column neighbour_rebuilds counts "
       "the searches), so the key is left out of the physics fingerprint: a restart may change it. The periodic "
       "extents must hold twice the range 2 r_max + margin + skin."},
      {"solver.tolerance", VT::Real, "1e-5", "-", B::Positive, false,
       "Criterion impulse_change: NLGS stops when the relative impulse change of a sweep (sum of the increments over "
       "sum of the impulses, L1) falls below this."},
      {"solver.criterion", VT::Choice, "impulse_change", "-", B::None, false,
       "Stopping test of the NLGS sweeps: impulse_change (solver.tolerance on the relative impulse change of one "
       "sweep; cheap, but a slowly converging solve, e.g. load creeping up a tall column, changes little per "
       "sweep and passes it early) or violation (solver.violation_tolerance on the constraint violation, series "
       "column constraint_violation, checked every solver.check_every sweeps and after the last)."
       , {"impulse_change", "violation"}},
      {"solver.violation_tolerance", VT::Real, "1e-6", "-", B::Positive, false,
       "Criterion violation: NLGS stops when the constraint violation (series column constraint_violation: the "
       "largest interpenetration or Coulomb-forbidden slip over the step that the contacts' exact local solves "
       "would still remove, over the smaller grain radius) is at most this. A length per step over R: 1e-6 lets a "
       "step leave at most 1e-6 R of overlap beyond the gap it closes (compare max_overlap)."},
      {"solver.check_every", VT::Integer, "10", "-", B::AtLeastOne, false,
       "Criterion violation: sweeps between checks of the constraint violation (each costs about as much as a sweep "
       "and, on several ranks, one reduction); the last sweep is always checked."},
      {"solver.max_iterations", VT::Integer, "1000", "-", B::AtLeastOne, false, "Hard cap on NLGS sweeps per step."},
      {"solver.method", VT::Choice, "nlgs", "-", B::None, false,
       "Iteration of the contact solve (the same local solve, cone and bounds in all; docs/PERFORMANCE.md, "
       "Solver methods): nlgs (non-linear Gauss-Seidel, block-random order), nncg (nonsmooth nonlinear conjugate "
       "gradient: NLGS sweeps with a Fletcher-Reeves step on the impulse change, restarted where beta > 1) or apgd "
       "(Nesterov-accelerated projected Jacobi gradient with a secant step and gradient restart)."
       , {"nlgs", "nncg", "apgd"}},
      {"solver.relaxation", VT::Real, "1", "-", B::OpenZeroTwo, false,
       "Over-relaxation of the NLGS and NNCG sweeps: each contact's local-solve increment times this, projected "
       "back onto its bounds (1: plain NLGS)."},
      {"solver.warm_start", VT::Boolean, "true", "-", B::None, false,
       "Start each step's solve from the last step's impulses of the contacts that persist (false: from zero)."},
      {"solver.seed", VT::Integer, "12345", "-", B::None, false, "Seed of the block-random sweep order."},
      {"solver.block_size", VT::Integer, "128", "-", B::AtLeastOne, false,
       "Contacts per block of the randomised sweep order (blocks are shuffled, contacts within a block keep "
       "their locality order)."},
      {"time.dt", VT::Real, std::nullopt, "time", B::Positive, true, "Time step."},
      {"time.steps", VT::Integer, std::nullopt, "-", B::AtLeastOne, false,
       "Number of steps from step 0 (one of steps, end)."},
      {"time.end", VT::Real, std::nullopt, "time", B::Positive, false, "End time; steps = round(end / dt)."},
      {"time.max_step_displacement", VT::Real, "0.25", "R", B::Positive, false,
       "Largest distance a grain may move in one step, in units of its radius (|v| dt / R), before the step is "
       "reported: series columns step_displacement and displacement_exceeded and a warning on the progress line. "
       "Nothing is clamped; the hard limit is parallel.skin (a step beyond the ghost layer stops the run)."},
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
      {"parallel.exchange", VT::Choice, "neighbour", "-", B::None, false,
       "Routing of the ghost exchanges: neighbour (to the ranks owning bins next to the rank's bins only, MPI "
       "neighbourhood collectives on a graph rebuilt at each repartition; a migration goes over all ranks after a "
       "repartition or when a grain left for another rank) or all_to_all (every exchange over all ranks, the "
       "reference: bitwise the same results on a given rank count)."
       , {"neighbour", "all_to_all"}},
      {"liquid.model", VT::Choice, "none", "-", B::None, false,
       "Liquid model, by name (section Liquid models below): none (dry), pendular (liquid bridges and films) or "
       "pressure (pressure-driven imbibition of the pore network from a reservoir, chapter Sec. 3.4) or funicular "
       "(liquid clusters on the pore network of fixed grains, chapter Sec. 3.3, 4.2).",
       model_names()},
      {"liquid.surface_tension", VT::Real, "1", "force/length", B::Positive, false, "Surface tension gamma of the liquid."},
      {"liquid.contact_angle", VT::Real, "0", "degree", B::NonNegative, false,
       "Contact angle theta of the liquid on the grains, in [0, 90)."},
  };
}
}  // namespace

const std::vector<std::string>& accuracy_names() {
  static const std::vector<std::string> names = {"fast", "balanced", "reference"};
  return names;
}

// What fast and reference change, each against the default (= balanced). The figures behind the
// choices are in docs/PERFORMANCE.md (the tolerance and dt sweeps of the deposition).
const std::vector<PresetValues>& accuracy_presets() {
  static const std::vector<PresetValues> presets = {
      {"solver.tolerance", "1e-3", "1e-6",
       "fast: on the 2000-grain deposition 1e-3 needs 66 sweeps a step against 689 at 1e-5, keeps overlaps below "
       "7e-4 R and the floor force (mean of the last 10 % of the steps) within 6e-4 of the weight; reference: a "
       "decade below the default (what impulse_change stops on, where the scene chooses that criterion)"},
      {"solver.max_iterations", "200", "5000",
       "fast: above the 174 sweeps the deposition's worst step took at 1e-3, so the cap bounds only pathological "
       "steps; reference: room for the violation criterion on slowly converging columns"},
      {"solver.criterion", "impulse_change", "violation",
       "reference: the constraint violation cannot pass a stalled solve (a tall column), the impulse change can"},
      {"liquid.bridge_force", "closed_form", "table",
       "reference: the Young-Laplace table, of which Willett's closed form is a fit (a few per cent off in force "
       "and rupture distance, docs/YOUNG_LAPLACE.md)"},
      {"liquid.pressure_tolerance", "1e-8", "1e-12",
       "fast: pressures to about cond(A) 1e-8 (fluxes move liquid between cells conservatively whatever the "
       "residual); reference: the default already lies near the residual's round-off floor on ill-conditioned "
       "networks (docs/PRESSURE_SOLVER.md), tighter could fail to converge"},
      {"liquid.substep_fill", "1", "0.0625",
       "pressure model. On the imbibition front (300 steps) the liquid volume at a fill of 0.125, 0.25 and 1 a "
       "substep is 1.2, 4.5 and 4.9 % below that at 0.0625, which 0.03125 changes by 0.03 %: reference is the "
       "converged one; fast takes whole pore volumes a substep: at 600 steps 0.18 of reference's wall time, its liquid "
       "volume 4.6 % short (docs/PERFORMANCE.md)"},
      {"liquid.delaunay_tolerance", "1e-4", "1e-8",
       "the network rebuild policy: fast rebuilds the pore network less often (a cell may be 1e-4 of its squared "
       "circumradius non-Delaunay), reference as soon as it is 1e-8 off"},
      {"time.max_step_displacement", "0.4", "0.05",
       "the dt bound. balanced 0.25: a grain of the default deposition falling from z = 36 reaches at most "
       "sqrt(2 g 36) dt / R = 0.18 (0.127 measured in its first 400 steps). fast reports steps that move a grain "
       "over 0.4 R, just below the hard limit (the search reaches twice the step's displacement within the ghost "
       "skin of one radius: about 0.5 R a step); reference over 0.05 R (a contact normal then turns by at most "
       "about 3 degrees a step)"},
  };
  return presets;
}

std::string preset_value(const PresetValues& v, const std::string& name) {
  if (name == "fast") return v.fast;
  if (name == "reference") return v.reference;
  const Parameter* p = find_parameter(v.path);
  return p && p->fallback ? *p->fallback : "";
}

const std::vector<Parameter>& parameter_table() {
  // The core keys, then each liquid model's block (a key two models share is declared by the
  // first; the registry's order decides).
  static const std::vector<Parameter> table = [] {
    std::vector<Parameter> t = build_table();
    for (const auto& m : liquid_models()) {
      if (!m.parameters) continue;
      for (auto& p : m.parameters())
        if (std::none_of(t.begin(), t.end(), [&](const Parameter& q) { return q.path == p.path; })) t.push_back(p);
    }
    return t;
  }();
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
    case B::OpenZeroTwo: return "in (0, 2)";
    case B::AtLeastOne: return ">= 1";
  }
  return "";
}

std::string scene_keys_markdown() {
  std::ostringstream md;
  md << "# Scene keys\n\n"
        "Generated by `wetcd docs` from the parameter table that also validates every scene "
        "(src/scene/parameter_table.cpp, with each liquid model's block from src/liquid/NAME/NAME_keys.cpp); do not edit by hand.\n\n"
        "A scene is a YAML file. Unknown keys, wrong types, missing required keys and values outside "
        "their range are errors (exit code 1). `--set KEY=VALUE` overrides any key by its dotted path "
        "(`walls.0.stress` or `walls.top.stress` for a list item, by its index or its name); `--set KEY=null` "
        "removes a key (it returns to its default). `walls[]` keys belong to each item of the `walls` list. "
        "Keys marked *phase* in the table may change on restart and may be set by a protocol phase (section "
        "Protocols below); every other key belongs to the physics of the scene, and a checkpoint continues only "
        "a scene whose physics keys are the same.\n\n"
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
    const bool phase = is_phase_key(p.path);
    md << "| `" << p.path << "` | " << type << " | " << fallback << " | " << p.unit << " | "
       << describe(p.bound) << " | " << (phase ? "*phase* " : "") << doc << " |\n";
  }
  md << "\n## Accuracy presets (`accuracy`)\n\n"
        "`accuracy: fast | balanced | reference` (default balanced) gives the keys below the value of its column "
        "where the scene (or `--set`) does not set them; a key the scene sets always wins, and `--set KEY=null` hands "
        "it back to the preset. balanced is every key's default, so a scene without `accuracy` runs exactly as "
        "before the presets. `wetcd check` ends with one comment line per key (`# KEY = VALUE (explicit | preset "
        "NAME | default)`), and so does `scene.resolved.yaml`. The liquid keys take effect in the models that read "
        "them. The preset itself is left out of the physics fingerprint (the values it resolves to are in it), so a "
        "restart may change it where only phase keys change. Costs and errors: docs/PERFORMANCE.md.\n\n"
        "| key | fast | balanced (default) | reference | why |\n|---|---|---|---|---|\n";
  for (const auto& v : accuracy_presets())
    md << "| `" << v.path << "` | `" << v.fast << "` | `" << preset_value(v, "balanced") << "` | `" << v.reference
       << "` | " << v.why << " |\n";
  md << "\n## Series columns (series.csv)\n\n"
        "| column | unit | meaning |\n|---|---|---|\n"
        "| `step`, `time`, `dt` | -, time, time | steps completed, the time (step * dt while dt never changed: Protocols), the step |\n"
        "| `iterations`, `residual` | -, - | NLGS sweeps of the last step and its relative impulse change |\n"
        "| `constraint_violation` | - | the row's step's constraint violation after its last sweep: the largest, over "
        "grain-grain and grain-wall contacts, of the interpenetration or the Coulomb-forbidden slip over the step "
        "that the contacts' exact local solves would still remove, over the smaller grain radius (dt \\|W (r' - r)\\| "
        "/ R_min; docs/ARCHITECTURE.md, Contact Dynamics); what solver.criterion violation stops on. 0 where no "
        "contact solve ran |\n"
        "| `capped_steps` | - | steps since the previous row (a checkpoint carries the count, root attribute "
        "`capped_steps`, so a restart between rows continues it) whose solve reached solver.max_iterations without meeting solver.criterion; the progress line "
        "warns when they are at least 10 % of those steps |\n"
        "| `step_displacement` | R | the row's step's largest distance a grain moved, over its radius (\\|v\\| dt / R); "
        "0 where no grain moves |\n"
        "| `displacement_exceeded` | - | steps since the previous row (a checkpoint carries the count, root attribute "
        "`displacement_exceeded`) whose step_displacement exceeded time.max_step_displacement; the progress line "
        "warns when there are any |\n"
        "| `contacts`, `wall_contacts` | - | grain-grain and grain-wall pairs in the contact solve (gap below the "
        "search margin), loaded or not |\n"
        "| `kinetic_energy`, `rotational_energy` | energy | translational plus rotational energy of the grains; "
        "its rotational part |\n"
        "| `max_overlap` | length | largest overlap of a solved pair at the end of the step |\n"
        "| `imbalance` | - | largest rank load (grains + contacts) over the mean; 1 on one rank |\n"
        "| `migrated` | - | grains moved to another rank since the start of this run (all ranks) |\n"
        "| `neighbour_rebuilds` | - | full neighbour searches (linked cells) since the previous row: every step at "
        "contact.verlet_skin 0, the Verlet list's builds otherwise (a checkpoint carries the count, root attribute "
        "`neighbour_rebuilds`) |\n"
        "| `wall_seconds` | s | wall-clock time since the start of this run (process) |\n"
        "| `wall.NAME.position` | length | the wall's point projected on its normal (p . n); a cylinder's radius |\n"
        "| `wall.NAME.force` | force | normal load the grains put on the wall over the step (> 0 pushing); a "
        "cylinder's: the sum of its contacts' normal forces |\n"
        "| `wall.NAME.torque` | force*length | only for a wall with an axis (a cylinder, an annulus or a turning "
        "plane): z torque the grains' contact forces exert on the wall about the z axis through its point, over "
        "the step (> 0 counter-clockwise seen from +z) |\n"
        "| `stress_xx`, `stress_yy`, `stress_zz` | force/length^2 | Love-Weber stress of the contact network "
        "(sum of f (x) branch over grain-grain and grain-wall contacts) over the domain volume (a closed wall box: "
        "its present volume), compression > 0 |\n"
        "\n**Walled samples.** Walls close a box where each of the three axes has exactly one wall facing +e_a "
        "and one facing -e_a (the triaxial cell of the chapter's Sec. 4.4, `tests/scenes/triaxial_small.yaml`). "
        "Along every axis so bounded the box's extent is the present distance between its two walls, else the "
        "domain's length; a stress wall's load is its stress times the box's present cross-section (also where "
        "only some axes are bounded), updated every step before the wall moves. The domain only frames the "
        "cells and bins of the neighbour search and the ranks: walls and grains may leave it along a "
        "non-periodic axis (its outermost cells and bins reach to infinity, so nothing is missed; they only "
        "get more crowded, so leave the walls some room). A scene with a closed box adds these columns, from "
        "the walls' present and initial points (`/walls/initial_position` (W,3), in the snapshots and checkpoints "
        "of a closed box only: a restart counts the strains from it) and the loads on them; the axial wall is the box's strain-rate wall (the first one), else its upper wall on z, and the "
        "lateral walls are those of the two other axes:\n\n"
        "| column | unit | meaning |\n|---|---|---|\n"
        "| `sigma_1` | force/length^2 | the axial wall's normal load over its present area (compression > 0) |\n"
        "| `sigma_3` | force/length^2 | the mean of the four lateral walls' loads over their present areas |\n"
        "| `q`, `p` | force/length^2 | sigma_1 - sigma_3 and (sigma_1 + 2 sigma_3) / 3 |\n"
        "| `axial_strain` | - | (L0 - L) / L0 along the axial axis: compression > 0 |\n"
        "| `volumetric_strain` | - | (V - V0) / V0 of the box, the chapter's Delta V / V0: dilation > 0 |\n"
        "| `solid_fraction` | - | volume of the grains over the box's present volume |\n"
        "| `phase` | - | the protocol phase (0, 1, ...; 0 without a protocol). Scenes with a protocol have it too |\n"
        "\nThe `scene.resolved.yaml` of a closed box ends with comment lines (so that it stays a scene): the "
        "grains' mean radius r and volume and, where the axial wall is a strain-rate wall and the four lateral "
        "walls hold stresses, the inertial number I = R r sqrt(rho / sigma_3) (R the strain rate, sigma_3 the mean "
        "of the lateral walls' `stress`), which the progress line shows too (`I=`).\n"
        "\nEvery snapshot and checkpoint holds `/particles/glued_wall` (N, int32): the index into `/walls` of the "
        "wall a grain is glued to (`walls[].glue_depth`), -1 for a free grain. The set is chosen once, at the start "
        "of a run; a restart takes it from the checkpoint (an older checkpoint without it: found again from the "
        "positions, with a warning).\n"
        ;
  std::string phase_keys;
  for (const auto& k : phase_key_list()) phase_keys += (phase_keys.empty() ? "`" : ", `") + k + "`";
  md << "\n## Protocols (`protocol`)\n\n"
        "A scene may list phases that run one after the other in one run, e.g. the triaxial test's preparation "
        "(`input/triaxial.yaml`: compact frictionless under six stress walls, set the friction, compress at a strain "
        "rate):\n\n"
        "```yaml\nprotocol:\n  - name: compact\n    set: {contact.friction: 0}\n    until: {solid_fraction: 0.6}\n"
        "  - name: compress\n    set: {contact.friction: 0.3, walls.top.stress: null, walls.top.strain_rate: 1e-3}\n"
        "    zero_strain: true\n    until: {axial_strain: 0.2}\n```\n\n"
        "Each phase has `until` (one end condition), optionally `set` (dotted keys to values, as `--set` takes "
        "them; `null` removes a key), `name` (for messages) and `zero_strain` (true: the walled sample's strains "
        "count from the phase's start). A phase runs on the scene with the sets of every phase up to it applied "
        "(a key keeps the last value set). Only phase keys may be set: " + phase_keys + ". Every phase's scene is "
        "checked when the scene is read. End conditions, checked after each step (a phase runs at least one "
        "step):\n\n"
        "| until | the phase ends on the first step where |\n|---|---|\n"
        "| `{steps: N}` | N steps have passed since the phase began |\n"
        "| `{time: T}` | round(T / dt) steps (at least one) have passed |\n"
        "| `{solid_fraction: X}` | the closed box's `solid_fraction` >= X |\n"
        "| `{kinetic_energy: X}` | the grains' `kinetic_energy` (translation and rotation) <= X |\n"
        "| `{axial_strain: X}` | the closed box's `axial_strain` >= X (X > 0) |\n"
        "| `{wall: NAME, position: X}` | the wall's `wall.NAME.position` (p . n) has reached X from the side it began on |\n"
        "\nThe end of each phase is checkpointed (`checkpoint_STEP.h5`, whatever `output.checkpoint_every` says) "
        "and has a series row; the next phase starts from that checkpoint as a restart would, so a protocol is "
        "the same as its phases run by hand: the scene without its protocol (`--set protocol=null`), each phase "
        "to the step it ended at with its sets given by `--set` and a restart from the previous phase's end "
        "(`tests/scenes/test_protocol.py` shows it bitwise). The end of the last phase ends the run (final "
        "snapshot and checkpoint). `time.steps` caps the whole run: reached inside a phase, the run stops with a "
        "message and a checkpoint, and a restart with a larger `time.steps` continues the phase. A checkpoint "
        "holds the root attributes `protocol_phase` (the phase the run is in at that step; after a phase's end, "
        "the next one), `phase_start_step` and `phase_start_time`, so a restart anywhere continues the protocol "
        "where it was. Every checkpoint also holds `time_origin` and `step_origin`, where the present time step "
        "began: `time = time_origin + (step - step_origin) dt`, so that the time goes on when a phase or a "
        "restart changes `time.dt`.\n"
        "\nIn a protocol the progress line adds, after the run's `ETA` (to `time.steps`), the time left to the "
        "protocol's end: `ETA protocol ~12 min (phase 3/4 by axial_strain)` (phase 3 of 4, 1-based; `phase=` "
        "shows its 0-based index). The steps left are those of the present phase plus those of every later "
        "phase, at this run's (this phase's) wall time per step. A phase that ends on steps or time has its "
        "steps left known; one that ends on a condition is extrapolated from the rate of its quantity "
        "(`solid_fraction`, `axial_strain`, `wall.NAME.position`; the logarithm of `kinetic_energy`, which "
        "decays about exponentially) by least squares over the phase's last five rows (at most) in this run. "
        "Where a later phase ends on a condition the protocol's end cannot be estimated and the line gives the "
        "present phase's end instead (`ETA phase ~3 min (phase 1/3 by solid_fraction, later phases on "
        "conditions)`); where the present phase has no estimate (fewer than two rows in this run, or its "
        "quantity standing still or moving away from its target) it gives none.\n";
  // Each liquid model's columns and file groups, in registry order.
  for (const auto& m : liquid_models()) {
    if (!m.reference) continue;
    md << "\n" << m.title << " scenes (`liquid.model: " << m.name << "`) add:\n\n" << m.reference();
  }
  md << "\n## Liquid models (`liquid.model`)\n\n| name | model |\n|---|---|\n";
  for (const auto& m : liquid_models()) md << "| `" << m.name << "` | " << m.summary << " |\n";
  md << "\n## Redistribution rules (`liquid.redistribution`)\n\n| name | where a ruptured bridge's liquid goes |\n|---|---|\n";
  for (const auto& r : pendular::redistribution_rules()) md << "| `" << r.name << "` | " << r.summary << " |\n";
  md << "\n## Wall controls (`walls[]`)\n\n| name | the wall |\n|---|---|\n";
  for (const auto& c : wall_controls()) md << "| `" << c.name << "` | " << c.summary << " |\n";
  md << "\n## Wall shapes (`walls[].shape`)\n\n| name | the wall |\n|---|---|\n";
  for (const auto& w : wall_shapes()) md << "| `" << w.name << "` | " << w.summary << " |\n";
  return md.str();
}

}  // namespace wetcd::scene
