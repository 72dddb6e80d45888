#include "wetcd/liquid/funicular/funicular_keys.hpp"

#include <cmath>

#include "wetcd/liquid/pendular/pendular_keys.hpp"
#include "wetcd/parallel/communicator.hpp"

namespace wetcd {

using scene::Bound;
using scene::ValueType;
using B = Bound;
using VT = ValueType;

std::vector<scene::Parameter> funicular_parameters() {
  return {
      {"liquid.epsilon", VT::Real, "0.07", "-", B::NonNegative, false,
       "Geometric correction epsilon of Eq. 7 (funicular model): a meniscus takes (0.5 + epsilon) of each bridge "
       "it touches; the chapter calibrates 0.07 on trimer formation and decay (Sec. 4.2)."},
      {"liquid.film_conductance", VT::Real, "0.01", "1/time", B::NonNegative, false,
       "omega of Eq. 8 (funicular model): film flux between bodies sharing a grain of radius R, dV_i/dt = omega "
       "(R^4 / gamma) sum_j (P_j - P_i); 0 switches the film flux off."},
      {"liquid.bridge_gap", VT::Real, "0", "length", B::NonNegative, false,
       "Funicular model: at the start, bridges form between grains whose surface gap is at most this (or the "
       "contact search margin, whichever is larger), with the liquid of liquid.content."},
      {"liquid.max_criteria_events", VT::Integer, "1000000", "-", B::AtLeastOne, false,
       "Funicular model: criteria fired in one relaxation beyond which the run stops with a checkpoint (a "
       "configuration that never settles)."},
      {"liquid.source.kind", VT::Choice, std::nullopt, "-", B::None, true,
       "Funicular model: condensation (the rate is spread over the liquid-gas interfaces in proportion to their "
       "area; negative: evaporation) or injection (at liquid.source.point, into the body there).",
       {"condensation", "injection"}},
      {"liquid.source.rate", VT::Real, std::nullopt, "length^3/time", B::None, true,
       "Funicular model: liquid volume added per time (negative removes it)."},
      {"liquid.source.point", VT::Vector3, std::nullopt, "length", B::None, false,
       "Funicular model: the injection point (required for injection), inside the domain."},
      {"liquid.source.until_content", VT::Real, std::nullopt, "-", B::NonNegative, false,
       "Funicular model: the source stops once the liquid content Wc (liquid over the void, as liquid.content) "
       "reaches this value (falls to it, for a negative rate). At most 1 (saturation)."},
  };
}

void read_funicular_keys(const scene::LiquidKeys& keys, scene::LiquidSpec& L) {
  const YAML::Node lq = keys.liquid;
  L.epsilon = lq["epsilon"].as<double>();
  L.film_conductance = lq["film_conductance"].as<double>();
  L.bridge_gap = lq["bridge_gap"].as<double>();
  L.max_criteria_events = scene::whole_number(lq["max_criteria_events"]);
  // the pendular block's keys, read before (MPI: see check_bridge_table_covers)
  if (keys.active && parallel::Communicator::mpi_ready()) check_bridge_table_covers(keys, L);
  L.source = scene::LiquidSpec::Source::None;
  const YAML::Node src = lq["source"];
  if (!src) return;
  if (keys.active || src["kind"]) {
    const std::string kind = src["kind"].as<std::string>();
    L.source = kind == "injection" ? scene::LiquidSpec::Source::Injection : scene::LiquidSpec::Source::Condensation;
    L.source_rate = src["rate"].as<double>();
    if (!std::isfinite(L.source_rate)) keys.fail("liquid.source.rate", "expected a finite rate");
    if (L.source == scene::LiquidSpec::Source::Injection) {
      if (!src["point"]) keys.fail("liquid.source.point", "required by liquid.source.kind: injection");
      const YAML::Node p = src["point"];
      L.source_point = {p[0].as<double>(), p[1].as<double>(), p[2].as<double>()};
      for (int a = 0; a < 3; ++a)
        if (!(L.source_point[a] >= keys.domain_min[a] && L.source_point[a] < keys.domain_max[a]))
          keys.fail("liquid.source.point", "the injection point lies outside the domain");
    }
    L.source_until = bool(src["until_content"]);
    if (L.source_until) L.source_until_content = src["until_content"].as<double>();
    if (L.source_until && L.source_until_content > 1)
      keys.fail("liquid.source.until_content", "expected at most 1 (saturation: Wc = V_liquid / V_void), got " +
                                                   std::to_string(L.source_until_content));
  }
}

std::string funicular_reference() {
  return "| column | unit | meaning |\n|---|---|---|\n"
         "| `liquid_volume` | length^3 | all liquid: free bridges, clusters, films (conserved; with a source, the "
         "initial volume plus `source_volume` to round-off) |\n"
         "| `source_volume` | length^3 | liquid the source added since the start (negative: removed) |\n"
         "| `liquid_content` | - | Wc: liquid volume over the void (as liquid.content) |\n"
         "| `film_volume` | length^3 | liquid in the grains' films: what a free bridge beyond the bridge table's "
         "largest volume or a rupture without a neighbour body left there |\n"
         "| `clusters` | - | liquid clusters (trimers and larger) |\n"
         "| `largest_cluster_volume` | length^3 | liquid of the largest cluster |\n"
         "| `largest_body_pressure` | force/length^2 | Laplace pressure of the body (bridge or cluster) holding the most "
         "liquid (the first of equal ones) |\n"
         "| `filled_pores`, `menisci`, `wet_throats` | - | pore bodies filled with liquid, menisci, throats holding "
         "liquid |\n"
         "| `trapped_gas_volume` | length^3 | gas trapped in filled pores (i3 with four menisci) |\n"
         "| `n_bridges`, `n_trimers`, `n_pentamers`, `n_heptamers`, `n_tetrahedral`, `n_large` | - | bodies of each "
         "morphology: a single bridge; one wet throat; two; three; the four throats of one pore; anything else |\n"
         "| `v_bridges` ... `v_large` | length^3 | the liquid in each morphology |\n"
         "| `pressure_source_body` | force/length^2 | Laplace pressure of the body the injection point feeds (NaN "
         "without injection) |\n"
         "| `fired_i1` ... `fired_d3` | - | criteria fired since the previous row |\n"
         "| `criteria_deferred` | - | i1 or pore fillings refused since the previous row: the liquid would not hold "
         "the new menisci |\n"
         "| `film_limited` | - | film steps since the previous row in which an exchange was capped |\n"
         "| `clusters_dissolved` | - | parts of split clusters since the previous row that held no liquid at the common "
         "pressure (Eq. 6-7 negative: small filled pores whose menisci bulge into them) and were dissolved |\n"
         "| `bridges_formed` | - | moving grains: bridges formed since the previous row where grains came into "
         "contact (the pendular rule; docs/FUNICULAR.md, \"Moving grains\") |\n"
         "| `network_rebuilds` | - | moving grains: pore networks triangulated anew since the previous row (the grains' "
         "network no longer Delaunay; not the one a checkpoint asks for) |\n"
         "| `rebuild_liquid_change` | length^3 | moving grains: liquid created (+) or lost (-) by those rebuilds' "
         "carry-over (round-off) |\n"
         "| `liquid_force` | force | moving grains: sum over the grains of the magnitude of the liquid's force "
         "(bridges, menisci, filled pores); 0 with fixed grains |\n"
         "| `liquid_force_imbalance` | - | moving grains: what was taken back to make each cluster's pore-body and "
         "meniscus forces sum to zero, over their summed magnitude (docs/FUNICULAR.md); 0 with fixed grains |\n"
         "\nSnapshots and checkpoints of funicular scenes hold `/pores` (the network, as for pressure scenes; "
         "`cell_state` 2 marks a filled pore, `cell_pressure` its cluster's pressure), `/bridges` (every bridge "
         "site: `ids`, `volume`, `pressure`, `force` 0, `alive`, `cluster` -1 for a free bridge) and `/clusters`: "
         "per cluster `volume`, `pressure`, `radius` (r_men), `morphology` (0 bridge ... 5 large), `pores`, "
         "`throats`, `menisci`, `bridges`, `trapped_gas`; per member `face_cluster` (F), `cell_cluster` (C) and "
         "`cell_gas` (C); `source_volume`. `pores.xdmf` shows the filled pores (threshold `state` >= 2, colour by "
         "`pressure`).\n";
}

}  // namespace wetcd
