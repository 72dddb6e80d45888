// The accuracy presets (scene key `accuracy`): what each preset resolves a key to, that a key the
// scene sets wins, that balanced is the table's default, and how `wetcd check` reports it.
#include <gtest/gtest.h>

#include <string>

#include "wetcd/core/errors.hpp"
#include "wetcd/scene/parameter_table.hpp"
#include "wetcd/scene/scene.hpp"

namespace {

using wetcd::scene::parse_scene;

const char* const kBase =
    "name: s\n"
    "domain: {min: [0, 0, 0], max: [4, 4, 4]}\n"
    "particles: {density: 2, list: [[2, 2, 1, 0.5]]}\n"
    "time: {dt: 0.01, steps: 5}\n";

std::string with(const std::string& extra) { return std::string(kBase) + extra; }

const wetcd::scene::PresetResolution& resolution(const wetcd::scene::Scene& s, const std::string& key) {
  for (const auto& r : s.preset_resolution)
    if (r.key == key) return r;
  throw std::out_of_range("no preset resolution for " + key);
}

TEST(Presets, EveryGovernedKeyIsATableKeyAndEveryValueIsValid) {
  for (const auto& v : wetcd::scene::accuracy_presets()) {
    const auto* p = wetcd::scene::find_parameter(v.path);
    ASSERT_NE(p, nullptr) << v.path;
    EXPECT_TRUE(p->fallback.has_value()) << v.path << ": balanced is the default, so the key needs one";
    EXPECT_FALSE(v.why.empty()) << v.path;
  }
  // Each preset's values pass the table's checks (apply_accuracy_preset validates what it inserts).
  for (const char* name : {"fast", "balanced", "reference"})
    EXPECT_NO_THROW(parse_scene(with(std::string("accuracy: ") + name + "\n"), "s.yaml")) << name;
}

TEST(Presets, BalancedIsTheDefaultAndResolvesToTheTablesDefaults) {
  const auto none = parse_scene(kBase, "s.yaml");
  const auto balanced = parse_scene(with("accuracy: balanced\n"), "s.yaml");
  EXPECT_EQ(none.accuracy, "balanced");
  EXPECT_DOUBLE_EQ(none.solver.tolerance, 1e-5);
  EXPECT_EQ(none.solver.max_iterations, 1000u);
  EXPECT_EQ(none.solver.criterion, wetcd::scene::SolverSpec::Criterion::ImpulseChange);
  EXPECT_FALSE(none.liquid.table_force);
  EXPECT_DOUBLE_EQ(none.liquid.pressure_tolerance, 1e-12);
  EXPECT_DOUBLE_EQ(none.liquid.delaunay_tolerance, 1e-6);
  EXPECT_DOUBLE_EQ(none.liquid.substep_fill, 0.25);
  EXPECT_DOUBLE_EQ(none.max_step_displacement, 0.25);
  // The same scene in every respect, the fingerprint included (checkpoints stay usable).
  EXPECT_EQ(wetcd::scene::emit_resolved(none), wetcd::scene::emit_resolved(balanced));
  EXPECT_EQ(none.physics_hash, balanced.physics_hash);
  for (const auto& v : wetcd::scene::accuracy_presets()) {
    EXPECT_EQ(resolution(none, v.path).source, "default") << v.path;
    EXPECT_EQ(wetcd::scene::preset_value(v, "balanced"), *wetcd::scene::find_parameter(v.path)->fallback);
  }
}

TEST(Presets, FastAndReferenceGiveTheirValues) {
  const auto fast = parse_scene(with("accuracy: fast\n"), "s.yaml");
  EXPECT_DOUBLE_EQ(fast.solver.tolerance, 1e-3);
  EXPECT_EQ(fast.solver.max_iterations, 200u);
  EXPECT_EQ(fast.solver.criterion, wetcd::scene::SolverSpec::Criterion::ImpulseChange);
  EXPECT_FALSE(fast.liquid.table_force);
  EXPECT_DOUBLE_EQ(fast.liquid.pressure_tolerance, 1e-8);
  EXPECT_DOUBLE_EQ(fast.liquid.delaunay_tolerance, 1e-4);
  EXPECT_DOUBLE_EQ(fast.liquid.substep_fill, 1.0);
  EXPECT_DOUBLE_EQ(fast.max_step_displacement, 0.4);
  EXPECT_EQ(resolution(fast, "solver.tolerance").source, "preset fast");
  EXPECT_EQ(resolution(fast, "solver.tolerance").value, "1e-3");

  const auto ref = parse_scene(with("accuracy: reference\n"), "s.yaml");
  EXPECT_DOUBLE_EQ(ref.solver.tolerance, 1e-6);
  EXPECT_EQ(ref.solver.max_iterations, 5000u);
  EXPECT_EQ(ref.solver.criterion, wetcd::scene::SolverSpec::Criterion::Violation);
  EXPECT_TRUE(ref.liquid.table_force);
  EXPECT_DOUBLE_EQ(ref.liquid.delaunay_tolerance, 1e-8);
  EXPECT_DOUBLE_EQ(ref.liquid.substep_fill, 0.0625);
  EXPECT_DOUBLE_EQ(ref.max_step_displacement, 0.05);
  // The resolved scene holds the values (what scene.resolved.yaml records).
  EXPECT_EQ(ref.resolved["liquid"]["bridge_force"].as<std::string>(), "table");
  EXPECT_EQ(ref.resolved["solver"]["max_iterations"].as<int>(), 5000);
}

TEST(Presets, ExplicitKeysWinOverThePreset) {
  const auto s = parse_scene(with("accuracy: fast\nsolver: {tolerance: 1e-7}\nliquid: {bridge_force: table}\n"),
                             "s.yaml", {"time.max_step_displacement=0.3"});
  EXPECT_DOUBLE_EQ(s.solver.tolerance, 1e-7);
  EXPECT_TRUE(s.liquid.table_force);
  EXPECT_DOUBLE_EQ(s.max_step_displacement, 0.3);
  EXPECT_EQ(s.solver.max_iterations, 200u);  // not set: the preset's
  EXPECT_EQ(resolution(s, "solver.tolerance").source, "explicit");
  EXPECT_EQ(resolution(s, "liquid.bridge_force").source, "explicit");
  EXPECT_EQ(resolution(s, "time.max_step_displacement").source, "explicit");
  EXPECT_EQ(resolution(s, "solver.max_iterations").source, "preset fast");
  // --set KEY=null hands a key back to the preset.
  const auto back = parse_scene(with("accuracy: fast\nsolver: {tolerance: 1e-7}\n"), "s.yaml", {"solver.tolerance=null"});
  EXPECT_DOUBLE_EQ(back.solver.tolerance, 1e-3);
  // An explicit value equal to the default still counts as explicit under another preset.
  const auto same = parse_scene(with("accuracy: reference\nsolver: {max_iterations: 1000}\n"), "s.yaml");
  EXPECT_EQ(same.solver.max_iterations, 1000u);
}

TEST(Presets, ReportNamesEveryKeyItsValueAndWhy) {
  const auto s = parse_scene(with("accuracy: reference\nsolver: {tolerance: 1e-7}\n"), "s.yaml");
  const std::string text = wetcd::scene::emit_resolved(s);
  EXPECT_NE(text.find("# accuracy: reference"), std::string::npos) << text;
  EXPECT_NE(text.find("#   solver.tolerance = 1e-7 (explicit)"), std::string::npos) << text;
  EXPECT_NE(text.find("#   solver.criterion = violation (preset reference)"), std::string::npos) << text;
  EXPECT_NE(text.find("#   liquid.bridge_force = table (preset reference)"), std::string::npos) << text;
  // The report is comments: the resolved scene reads back as the same scene.
  const auto again = parse_scene(text, "s.yaml");
  EXPECT_EQ(again.physics_hash, s.physics_hash);
  EXPECT_EQ(again.solver.max_iterations, s.solver.max_iterations);
}

TEST(Presets, ThePresetIsNotPhysicsButWhatItResolvesToIs) {
  // fast and balanced differ in phase keys only on a dry scene without moving pores: same physics.
  const auto fast = parse_scene(with("accuracy: fast\n"), "s.yaml");
  const auto balanced = parse_scene(kBase, "s.yaml");
  const auto fast_as_balanced = parse_scene(
      with("accuracy: fast\nliquid: {pressure_tolerance: 1e-12, delaunay_tolerance: 1e-6, substep_fill: 0.25}\n"),
      "s.yaml");
  EXPECT_EQ(fast_as_balanced.physics_hash, balanced.physics_hash);
  EXPECT_NE(fast.physics_hash, balanced.physics_hash);  // pressure and delaunay tolerances, substep fill: physics keys
  const auto ref = parse_scene(with("accuracy: reference\n"), "s.yaml");
  EXPECT_NE(ref.physics_hash, balanced.physics_hash);  // the bridge law
}

TEST(Presets, BadValuesAreRefusedNamingTheKey) {
  try {
    parse_scene(with("accuracy: turbo\n"), "s.yaml");
    FAIL() << "accuracy: turbo was accepted";
  } catch (const wetcd::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("key 'accuracy'"), std::string::npos) << m;
    EXPECT_NE(m.find("fast, balanced, reference"), std::string::npos) << m;
  }
  try {
    parse_scene(kBase, "s.yaml", {"time.max_step_displacement=-0.1"});
    FAIL() << "a negative max_step_displacement was accepted";
  } catch (const wetcd::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("key 'time.max_step_displacement'"), std::string::npos) << e.what();
  }
}

}  // namespace
