// The fuzz build compiles the scene and state-file readers only; the liquid models' registry
// (liquid/model_registry.cpp) also names their factories, which would pull in the whole
// simulation. No fuzz target builds a model, so these stand in for them.
#include <stdexcept>

#include "wetcd/liquid/funicular/funicular_model.hpp"
#include "wetcd/liquid/pendular/pendular_model.hpp"
#include "wetcd/liquid/pressure/pressure_model.hpp"

namespace wetcd {

namespace {
[[noreturn]] std::unique_ptr<LiquidModel> not_in_fuzz_build() {
  throw std::logic_error("liquid models are not part of the fuzz build");
}
}  // namespace

std::unique_ptr<LiquidModel> make_pendular_model(const LiquidModelSetUp&) { not_in_fuzz_build(); }
std::unique_ptr<LiquidModel> make_pressure_model(const LiquidModelSetUp&) { not_in_fuzz_build(); }
std::unique_ptr<LiquidModel> make_funicular_model(const LiquidModelSetUp&) { not_in_fuzz_build(); }

}  // namespace wetcd
