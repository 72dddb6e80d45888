#pragma once
// A scene: the validated, typed form of a scene file with every default filled in.
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "wetcd/core/vec3.hpp"
#include "wetcd/scene/protocol.hpp"

namespace wetcd::scene {

// The largest overlap of two explicit grains (particles.list, particles.file), or of such a grain
// and a wall or the domain's bounds, that a new run accepts, in units of the smallest radius (of
// the grain's own radius for the bounds): the packing generator's default overlap tolerance, so
// that a generated packing written out reads back.
inline constexpr double kExplicitOverlapTolerance = 1e-5;

struct ParticleRow {
  Vec3 position;
  double radius = 0;
  Vec3 velocity;
};

// The typed scene. Every field that a scene key sets is filled from the parameter table
// (scene/parameter_table.hpp and the liquid models' blocks), where its default is declared;
// the fields here are only zero-initialised.
struct GenerateSpec {
  std::uint64_t count = 0;
  double radius = 0, radius_max = 0;
  double solid_fraction = 0;  // 0: no growth
  std::uint64_t seed = 0;
  Vec3 region_min, region_max;
  double growth_rate = 0;
  double overlap_tolerance = 0;
};

struct WallSpec {
  std::string name;
  std::string shape = "plane";  // a name of wall_shapes() (contact/wall_shapes.hpp)
  Vec3 point, normal, velocity;
  bool has_normal = false;
  bool has_radius = false;
  double radius = 0;         // cylinder
  std::string side;          // cylinder: inside | outside; empty: not given
  bool has_r_min = false, has_r_max = false;
  double r_min = 0, r_max = 0;  // plane: annulus about the z axis through point
  double angular_velocity = 0;  // about +z through point
  bool stress_controlled = false;
  double stress = 0;
  double mass = 0;  // 0: the total grain mass (resolved once the grains exist)
  bool strain_rate_controlled = false;
  double strain_rate = 0;  // v / L towards the opposite wall (app/wall_controls/strain_rate.cpp)
  double friction = 0;
  double glue_depth = 0;
};

struct SolverSpec {
  enum class Criterion { ImpulseChange, Violation };
  double tolerance = 0;
  std::uint64_t max_iterations = 0;
  std::uint64_t seed = 0;
  std::uint64_t block_size = 0;
  Criterion criterion = Criterion::ImpulseChange;
  double violation_tolerance = 0;  // length per step over the grain radius
  std::uint64_t check_every = 0;
  std::string method = "nlgs";  // nlgs | nncg | apgd
  double relaxation = 1;
  bool warm_start = true;
};

struct OutputSpec {
  std::uint64_t every = 0, snapshot_every = 0, checkpoint_every = 0;
};

struct LiquidSpec {
  double surface_tension = 0;
  double contact_angle = 0;  // radians
  // pendular model (Sec. 3.2; liquid/pendular/pendular_keys.cpp)
  enum class Profile { Uniform, Gaussian } profile = Profile::Uniform;
  double content = 0;        // Wc
  double gaussian_amplitude = 0, gaussian_center = 0, gaussian_width = 0;
  bool table_force = false;  // liquid.bridge_force: table
  std::string bridge_table;  // resolved path
  double max_bridge_volume = 0, threshold_volume = 0;  // units of R^3
  double min_bridge_volume = 0;  // units of R^3: no smaller bridge forms (numerical floor)
  double formation_fraction = 0;
  std::string redistribution;  // a rule of liquid/pendular/redistribution.hpp
  double kappa = 0;            // may be infinite
  // pressure model (Sec. 3.4; liquid/pressure/pressure_keys.cpp)
  double viscosity = 0, liquid_density = 0;
  double reservoir_pressure = 0;
  bool entry_top = false;
  double entry_depth = 0;    // length; resolved to the largest radius when not given
  double drainage_lambda = 0;
  double pressure_tolerance = 0;
  double substep_fill = 0;        // pressure model: largest content change of a cell a substep / pore volume
  double delaunay_tolerance = 0;  // moving grains: rebuild trigger (relative circumsphere excess)
  // funicular model (Sec. 3.3, 4.2; liquid/funicular/funicular_keys.cpp)
  double epsilon = 0;             // Eq. 7
  double film_conductance = 0;    // omega of Eq. 8, 1/time
  double bridge_gap = 0;          // length: initial bridges up to this surface gap
  std::uint64_t max_criteria_events = 0;
  enum class Source { None, Condensation, Injection } source = Source::None;
  double source_rate = 0;         // volume/time
  Vec3 source_point;
  bool source_until = false;      // until_content given
  double source_until_content = 0;
};

// What a liquid model's key reader gets (liquid/model_registry.hpp).
struct LiquidKeys {
  YAML::Node liquid;        // the liquid section, defaults filled (a reader may resolve more)
  std::string scene_dir;    // relative paths are relative to it
  double domain_mid_z = 0;  // (the default height of the gaussian profile)
  Vec3 domain_min, domain_max;
  bool active = false;      // the scene's liquid.model is this reader's model
  std::function<void(const std::string& key, const std::string& what)> fail;  // throws InputError
};

// How a key governed by the accuracy presets got its value (`wetcd check`, scene.resolved.yaml).
struct PresetResolution {
  std::string key;     // dotted path
  std::string value;   // as resolved (YAML text)
  std::string source;  // "explicit", "preset NAME" or "default"
};

struct Scene {
  std::string file;  // the scene file as given (for messages)
  std::string name;
  Vec3 domain_min, domain_max;
  std::array<bool, 3> periodic{false, false, false};
  Vec3 gravity;
  double density = 0;
  bool fixed = false;
  enum class Source { List, File, Generate } source = Source::List;
  std::vector<ParticleRow> rows;  // List and File sources
  GenerateSpec generate;
  std::vector<WallSpec> walls;
  double friction = 0;
  double search_margin = 0;
  double verlet_skin = 0;  // Verlet list skin, in units of the smallest radius (0: search every step)
  SolverSpec solver;
  double dt = 0;
  std::uint64_t steps = 0;
  double max_step_displacement = 0;  // time.max_step_displacement: |v| dt / R a step may reach unreported
  std::string accuracy;              // the accuracy preset (fast, balanced, reference)
  std::vector<PresetResolution> preset_resolution;  // each preset-governed key, in the presets' order
  OutputSpec output;
  double imbalance_threshold = 0;
  std::uint64_t rebalance_every = 0;
  double skin = 0;  // ghost skin, in units of the largest radius
  bool all_to_all = false;  // parallel.exchange: all_to_all (every ghost exchange over all ranks)
  std::string liquid_model;  // a name of the liquid-model registry (liquid/model_registry.hpp)
  LiquidSpec liquid;
  std::vector<Phase> protocol;  // empty: one phase, the scene itself (scene/protocol.hpp)

  YAML::Node resolved;       // the scene with defaults filled (what `wetcd check` prints)
  std::string physics_hash;  // fingerprint of everything but the parallel keys and the phase keys
  YAML::Node written;        // the scene as written, with --set, before defaults (what phases override)
  std::string scene_dir;     // relative paths are relative to it

  Vec3 domain_length() const { return domain_max - domain_min; }
};

// Reads, overrides (dotted KEY=VALUE), validates and types a scene. Throws InputError with
// a message "FILE: key 'K': what was expected" on any problem.
Scene load_scene(const std::string& file, const std::vector<std::string>& overrides = {});
// Same, from YAML text (tests); `file` only labels the messages.
Scene parse_scene(const std::string& yaml_text, const std::string& file,
                  const std::vector<std::string>& overrides = {});
// The resolved scene as YAML, ending with comment lines (so that it stays a scene) that say what
// each key the accuracy preset governs resolved to and why.
std::string emit_resolved(const Scene& s);
std::string preset_report(const Scene& s);
// The scene of phase `phase` of the base scene's protocol: the sets of the phases up to it
// applied to the scene as written. Every phase's scene was checked when the base was read.
Scene phase_scene(const Scene& base, std::size_t phase);
// The table's default of a key that has one, as a number (tests and tools that build a
// kernel's parameters without a scene).
double default_number(const std::string& key);
// The value of an Integer key that the key table has checked, parsed the way the check parsed it
// (yaml-cpp's own unsigned conversion refuses '-0', which the check accepts as 0: found by fuzzing).
std::uint64_t whole_number(const YAML::Node& n);

}  // namespace wetcd::scene
