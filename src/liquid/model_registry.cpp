#include "wetcd/liquid/model_registry.hpp"

#include "wetcd/liquid/funicular/funicular_keys.hpp"
#include "wetcd/liquid/funicular/funicular_model.hpp"
#include "wetcd/liquid/liquid_model.hpp"
#include "wetcd/liquid/pendular/pendular_keys.hpp"
#include "wetcd/liquid/pendular/pendular_model.hpp"
#include "wetcd/liquid/pressure/pressure_keys.hpp"
#include "wetcd/liquid/pressure/pressure_model.hpp"

namespace wetcd {

namespace {

// Dry grains: the interface's defaults do nothing.
class NoLiquid : public LiquidModel {};

std::unique_ptr<LiquidModel> make_no_liquid(const LiquidModelSetUp&) { return std::make_unique<NoLiquid>(); }

}  // namespace

const std::vector<LiquidModelEntry>& liquid_models() {
  // One line per model.
  static const std::vector<LiquidModelEntry> models = {
      {"none", "Dry", "dry grains", nullptr, nullptr, nullptr, make_no_liquid, 0, true},
      {"pendular", "Pendular", "liquid films and capillary bridges (chapter Sec. 3.2, 4.1)", pendular_parameters,
       read_pendular_keys, pendular_reference, make_pendular_model,
       // Peak RSS of 20 steps of a dense packing (solid fraction 0.55, Wc = 0.01, 2.9 bridges a
       // grain) against the same grains dry (bench/memory_per_grain.py): 1.38 to 1.40 kB a grain
       // beyond the dry state's (docs/VALIDATION.md)
       1300, true},
      {"pressure", "Pressure", "pressure-driven imbibition of the pore network from a reservoir (chapter Sec. 3.4, "
       "4.3; docs/PORES.md)", pressure_parameters, read_pressure_keys, pressure_reference, make_pressure_model,
       // 57 MB at 1750 grains, 127 MB at 17 500 (input/imbibition_front.yaml grown to 0.57, one
       // step): 4.4 kB a grain, 3.3 kB beyond the dry state's (docs/VALIDATION.md)
       3000},
      {"funicular", "Funicular", "liquid bridges and clusters on the pore network of fixed or moving grains: trimers, menisci, "
       "filled pores, criteria i1-i4 and d1-d3, film flux, condensation and injection (chapter Sec. 3.3, 4.2; "
       "docs/FUNICULAR.md)", funicular_parameters, read_funicular_keys, funicular_reference, make_funicular_model,
       // 72 MB at 2000 grains, 312 MB at 20 000 (input/morphology.yaml at Wc = 0.001): 13.3 kB a
       // grain, the pore network's share replicated on every rank (docs/PERFORMANCE.md)
       13000},
  };
  return models;
}

const LiquidModelEntry* find_liquid_model(const std::string& name) {
  for (const auto& m : liquid_models())
    if (m.name == name) return &m;
  return nullptr;
}

}  // namespace wetcd
