#include "wetcd/liquid/pendular/pendular_keys.hpp"

#include <filesystem>
#include <numbers>

#include "wetcd/core/errors.hpp"
#include "wetcd/liquid/bridge_table.hpp"
#include "wetcd/parallel/communicator.hpp"

#include "wetcd/liquid/pendular/redistribution.hpp"

namespace wetcd {

using scene::Bound;
using scene::ValueType;
using B = Bound;
using VT = ValueType;

namespace {

std::vector<std::string> rule_names() {
  std::vector<std::string> names;
  for (const auto& r : pendular::redistribution_rules()) names.push_back(r.name);
  return names;
}

}  // namespace

std::vector<scene::Parameter> pendular_parameters() {
  return {
      {"liquid.content", VT::Real, "0", "-", B::NonNegative, false,
       "Liquid content Wc = V_liquid / V_void of the uniform profile, put into the grains' films in proportion to "
       "their surface. V_void: the volume the grains span (their extent along bounded axes, the domain's along "
       "periodic ones) minus the grain volume. At most 1 (saturation)."},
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
       "A grain without bridges keeps it in its film.", rule_names()},
      {"liquid.kappa", VT::Real, "0", "length^5/(force time)", B::NonNegativeOrInfinite, false,
       "Inverse flow resistance of the film between the bridges of a grain: 0 no flow; finite: dV_i/dt = kappa "
       "(mean P - P_i) over each grain's bridges (stepped linearly implicit); .inf: all bridges of a connected "
       "set of grains at one Laplace pressure after every step."},
  };
}

void read_pendular_keys(const scene::LiquidKeys& keys, scene::LiquidSpec& L) {
  YAML::Node lq = keys.liquid;
  using P = scene::LiquidSpec::Profile;
  L.content = lq["content"].as<double>();
  // Wc is liquid over void: beyond 1 the liquid would not fit in the pores (the funicular model
  // would hold it in saturated pores that no interface bounds, at pressure 0, without a word).
  if (L.content > 1)
    keys.fail("liquid.content", "expected at most 1 (Wc = V_liquid / V_void; 1 is saturation, more liquid than "
                                "void has no meaning), got " + std::to_string(L.content));
  L.profile = lq["profile"].as<std::string>() == "gaussian" ? P::Gaussian : P::Uniform;
  L.gaussian_amplitude = lq["gaussian_amplitude"].as<double>();
  if (!lq["gaussian_center"]) lq["gaussian_center"] = keys.domain_mid_z;
  L.gaussian_center = lq["gaussian_center"].as<double>();
  L.gaussian_width = lq["gaussian_width"].as<double>();
  L.table_force = lq["bridge_force"].as<std::string>() == "table";
  if (lq["bridge_table"]) {
    std::filesystem::path f = lq["bridge_table"].as<std::string>();
    if (f.is_relative()) f = std::filesystem::path(keys.scene_dir) / f;
    L.bridge_table = f.string();
  } else {
    L.bridge_table = (std::filesystem::path(WETCD_SOURCE_DIR) / "data" / "bridge_table.h5").string();
  }
  L.max_bridge_volume = lq["max_bridge_volume"].as<double>();
  L.threshold_volume = lq["threshold_volume"].as<double>();
  if (!(L.threshold_volume < L.max_bridge_volume))
    keys.fail("liquid.threshold_volume", "must be below liquid.max_bridge_volume");
  L.min_bridge_volume = lq["min_bridge_volume"].as<double>();
  if (!(L.min_bridge_volume < L.max_bridge_volume))
    keys.fail("liquid.min_bridge_volume", "must be below liquid.max_bridge_volume");
  L.formation_fraction = lq["formation_fraction"].as<double>();
  if (!(L.formation_fraction <= 1)) keys.fail("liquid.formation_fraction", "expected a value in (0, 1]");
  L.redistribution = lq["redistribution"].as<std::string>();
  L.kappa = lq["kappa"].as<double>();
  if (keys.active && parallel::Communicator::mpi_ready()) check_bridge_table_covers(keys, L);
}

void check_bridge_table_covers(const scene::LiquidKeys& keys, const scene::LiquidSpec& L) {
  liquid::BridgeTable::Axes axes;
  try {
    axes = liquid::BridgeTable::read(L.bridge_table).axes();
  } catch (const InputError& e) {
    keys.fail("liquid.bridge_table", e.what());
    return;
  }
  const auto& th = axes.theta;
  if (L.contact_angle < th.front() || L.contact_angle > th.back() + 1e-12)
    keys.fail("liquid.contact_angle",
              "the bridge table " + L.bridge_table + " covers " + std::to_string(th.front() * 180 / std::numbers::pi) +
                  " to " + std::to_string(th.back() * 180 / std::numbers::pi) + " degrees, got " +
                  std::to_string(L.contact_angle * 180 / std::numbers::pi) +
                  " (the Laplace pressures come from it; `wetcd bridge-table --thetas` writes a wider one)");
  if (L.max_bridge_volume > axes.volume.back())
    keys.fail("liquid.max_bridge_volume", "the bridge table " + L.bridge_table + " ends at V/R^3 = " +
                                              std::to_string(axes.volume.back()));
}

std::string pendular_reference() {
  return "| column | unit | meaning |\n|---|---|---|\n"
         "| `liquid_volume` | length^3 | all liquid: films plus bridges (conserved to round-off) |\n"
         "| `film_volume`, `bridge_volume` | length^3 | its two parts |\n"
         "| `bridges` | - | liquid bridges now |\n"
         "| `ruptures`, `bridges_formed` | - | bridges ruptured (criterion d3, or drained at kappa = .inf) and formed "
         "since the previous row |\n"
         "| `capillary_force` | force | sum of the bridges' capillary forces at the last step's start |\n"
         "| `film_flow_slowed` | - | grain-steps since the previous row whose film flow was slowed so that no bridge "
         "gave more than a quarter of its volume (finite kappa) |\n"
         "\nSnapshots and checkpoints of pendular scenes hold `/particles/film_volume` and `/bridges/ids` (B x 2, "
         "lower id first), `/bridges/volume`, `/bridges/pressure` (Laplace pressure at the written positions) and "
         "`/bridges/force` (capillary force at the step's start gap).\n";
}

}  // namespace wetcd
