#pragma once
// The one declaration of every scene key: type, default, unit, constraint and meaning.
// The same table validates a scene, fills in defaults for `wetcd check` and the resolved
// scene, and generates docs/SCENES.md (`wetcd docs`).
#include <optional>
#include <string>
#include <vector>

namespace wetcd::scene {

enum class ValueType {
  Real,       // a number
  Integer,    // a whole number >= 0
  Boolean,    // true / false
  Text,       // a string
  Choice,     // one string of `choices`
  Vector3,    // [x, y, z]
  AxisList,   // a list of axis names among x, y, z
  Rows,       // a list of rows of numbers (particles.list)
  Path,       // a file path, relative to the scene file
};

enum class Bound { None, Positive, NonNegative, NonNegativeOrInfinite, UnitInterval, AtLeastOne, OpenZeroTwo };

struct Parameter {
  std::string path;                   // dotted; "walls[]." marks the items of the walls list
  ValueType type;
  std::optional<std::string> fallback;  // default as YAML text; nullopt: none
  std::string unit;                   // "-" for dimensionless
  Bound bound = Bound::None;
  bool required = false;              // required whenever its enclosing section is present
  std::string doc;
  std::vector<std::string> choices = {};
};

const std::vector<Parameter>& parameter_table();

// Accuracy presets (scene key `accuracy`): for each key a preset governs, the value that `fast`
// and `reference` give it where the scene does not set it. `balanced` is every key's default of
// the table (so a scene without `accuracy` runs as before presets existed). Declared once, in
// src/scene/parameter_table.cpp; `wetcd docs` prints it.
struct PresetValues {
  std::string path;       // a key of the parameter table
  std::string fast;       // YAML text
  std::string reference;  // YAML text
  std::string why;        // the reasoning, for docs/SCENES.md
};
const std::vector<std::string>& accuracy_names();  // fast, balanced, reference
const std::vector<PresetValues>& accuracy_presets();
// The value preset `name` gives the key (YAML text); for balanced the table's default.
std::string preset_value(const PresetValues& v, const std::string& name);
const Parameter* find_parameter(const std::string& path);
// True when `path` names a section (a map that holds parameters), e.g. "solver".
bool is_section(const std::string& path);
// Markdown reference of every key (docs/SCENES.md).
std::string scene_keys_markdown();
std::string describe(ValueType t);
std::string describe(Bound b);

}  // namespace wetcd::scene
