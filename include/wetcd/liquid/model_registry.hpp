#pragma once
// The liquid models by name (`liquid.model: NAME`). Each entry is one line in
// src/liquid/model_registry.cpp.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "wetcd/parallel/communicator.hpp"

#include "wetcd/scene/parameter_table.hpp"
#include "wetcd/scene/scene.hpp"

namespace wetcd {

class LiquidModel;

// What a model is built from: the scene (a model may resolve defaults of its keys into
// scene.resolved), the run's communicator and the checkpoint a restart reads (else empty).
struct LiquidModelSetUp {
  scene::Scene& scene;
  const parallel::Communicator& comm;
  const std::string& restart_file;
};

struct LiquidModelEntry {
  std::string name;
  std::string title;    // "Pendular" in "Pendular scenes add:" of `wetcd docs`
  std::string summary;  // one line for `wetcd docs`
  // The model's own scene keys (liquid.*): each declared once, with default, unit, range and
  // doc; the parameter table is the union of the core keys and these blocks. Null: none.
  std::vector<scene::Parameter> (*parameters)() = nullptr;
  // Reads its keys (defaults filled) into the scene's LiquidSpec and checks them; every
  // model's reader runs, `keys.active` tells the chosen one. Null: none.
  void (*read)(const scene::LiquidKeys& keys, scene::LiquidSpec& spec) = nullptr;
  // Its series columns and file groups, markdown for `wetcd docs`. Null: none.
  std::string (*reference)() = nullptr;
  // Builds the model for a run; throws InputError naming the file and key.
  std::function<std::unique_ptr<LiquidModel>(const LiquidModelSetUp&)> make;
  // Peak resident bytes per grain the model adds to the dry state's (core/memory.hpp), measured;
  // 0 where not measured (the scene is then checked against the dry bound alone).
  double bytes_per_grain = 0;
  // Whether a restart may read the checkpoint's grains in blocks (io::StateRows::Blocks): the
  // model's restore() takes each rank's block of /particles and /bridges. False where it needs
  // every grain on every rank (a pore network built from the whole packing): then every rank
  // reads the whole file.
  bool restores_from_blocks = false;
};

const std::vector<LiquidModelEntry>& liquid_models();
// The entry called `name`, or null.
const LiquidModelEntry* find_liquid_model(const std::string& name);

}  // namespace wetcd
