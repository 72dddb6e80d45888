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
      {"none", "Dry", "dry grains", nullptr, nullptr, nullptr, make_no_liquid},
      {"pendular", "Pendular", "liquid films and capillary bridges (chapter Sec. 3.2, 4.1)", pendular_parameters,
       read_pendular_keys, pendular_reference, make_pendular_model},
      {"pressure", "Pressure", "pressure-driven imbibition of the pore network from a reservoir (chapter Sec. 3.4, "
       "4.3; docs/PORES.md)", pressure_parameters, read_pressure_keys, pressure_reference, make_pressure_model},
      {"funicular", "Funicular", "liquid bridges and clusters on the pore network of fixed or moving grains: trimers, menisci, "
       "filled pores, criteria i1-i4 and d1-d3, film flux, condensation and injection (chapter Sec. 3.3, 4.2; "
       "docs/FUNICULAR.md)", funicular_parameters, read_funicular_keys, funicular_reference, make_funicular_model},
  };
  return models;
}

const LiquidModelEntry* find_liquid_model(const std::string& name) {
  for (const auto& m : liquid_models())
    if (m.name == name) return &m;
  return nullptr;
}

}  // namespace wetcd
