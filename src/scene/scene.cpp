#include "wetcd/scene/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include "wetcd/core/errors.hpp"
#include "wetcd/core/memory.hpp"
#include "wetcd/contact/wall_shapes.hpp"
#include "wetcd/core/wall_box.hpp"
#include "wetcd/scene/parameter_table.hpp"
#include "wetcd/scene/protocol.hpp"
#include "wetcd/liquid/model_registry.hpp"

namespace wetcd::scene {

namespace {

// Sections that always exist in a resolved scene (so their defaults are filled).
const char* const kSections[] = {"domain", "particles", "contact", "solver", "time", "output", "parallel", "liquid"};

struct Context {
  std::string file;
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError(file + ": key '" + key + "': " + what);
  }
};

// Every map key of the tree must be a plain scalar: the readers take keys as strings, and
// yaml-cpp throws its own BadConversion for a key such as [x] or {a: 1} (found by fuzzing).
void check_map_keys(const std::string& where, const YAML::Node& n, const std::string& path) {
  if (n.IsMap()) {
    for (const auto& kv : n) {
      if (!kv.first.IsScalar()) {
        YAML::Emitter e;
        e << YAML::Flow << kv.first;
        throw InputError(where + "key '" + (path.empty() ? std::string("(top level)") : path) +
                         "': a key must be a plain name, got " + e.c_str());
      }
      check_map_keys(where, kv.second, path.empty() ? kv.first.Scalar() : path + "." + kv.first.Scalar());
    }
  } else if (n.IsSequence()) {
    for (std::size_t k = 0; k < n.size(); ++k) check_map_keys(where, n[k], path + "[" + std::to_string(k) + "]");
  }
}

std::string show(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

// A quoted scalar ("0.01") is a string in YAML, never a number or a boolean.
bool is_quoted(const YAML::Node& n) { return n.Tag() == "!"; }

bool to_real(const YAML::Node& n, double& out) {
  if (!n.IsScalar() || is_quoted(n)) return false;
  try {
    out = n.as<double>();
  } catch (const YAML::Exception&) {
    return false;
  }
  return !std::isnan(out);
}

bool to_integer(const YAML::Node& n, long long& out) {
  if (!n.IsScalar() || is_quoted(n)) return false;
  try {
    out = n.as<long long>();
  } catch (const YAML::Exception&) {
    return false;
  }
  return true;
}

// 007, -010 and +08, but not 0, 0x1f or 0.5
bool has_leading_zero(const std::string& text) {
  const std::size_t at = !text.empty() && (text[0] == '-' || text[0] == '+') ? 1 : 0;
  return text.size() > at + 1 && text[at] == '0' && text[at + 1] >= '0' && text[at + 1] <= '9';
}

void check_bound(const Context& ctx, const std::string& key, const Parameter& p, const YAML::Node& n, double v) {
  bool ok = true;
  switch (p.bound) {
    case Bound::None: break;
    case Bound::Positive: ok = v > 0; break;
    case Bound::NonNegative: ok = v >= 0; break;
    case Bound::NonNegativeOrInfinite: ok = v >= 0; break;
    case Bound::UnitInterval: ok = v > 0 && v < 1; break;
    case Bound::OpenZeroTwo: ok = v > 0 && v < 2; break;
    case Bound::AtLeastOne: ok = v >= 1; break;
  }
  if (ok) return;
  const std::string what = describe(p.type);
  const char* article = std::string("aeiou").find(what[0]) == std::string::npos ? "a " : "an ";
  ctx.fail(key, "expected " + std::string(article) + what + " " + describe(p.bound) + ", got " + show(n));
}

void check_value(const Context& ctx, const std::string& key, const Parameter& p, const YAML::Node& n) {
  const std::string expected = "expected " + describe(p.type);
  double v = 0;
  long long k = 0;
  switch (p.type) {
    case ValueType::Real:
      if (!to_real(n, v) || (std::isinf(v) && p.bound != Bound::NonNegativeOrInfinite))
        ctx.fail(key, "expected a number, got " + show(n));
      check_bound(ctx, key, p, n, v);
      break;
    case ValueType::Integer:
      // yaml-cpp (YAML 1.1) reads 010 as octal 8 and refuses 08; YAML 1.2 and Python read 10 and 8.
      // Rather than pick one reading silently, a leading zero is refused (0x10 stays hexadecimal).
      if (n.IsScalar() && !is_quoted(n) && has_leading_zero(n.Scalar()))
        ctx.fail(key, "expected a whole number without a leading zero (YAML readers disagree on whether 010 is 8 "
                      "or 10), got " + show(n));
      // A run of digits that does not fit a 64-bit count says so, rather than "not a whole number".
      if (!to_integer(n, k) && n.IsScalar() && !is_quoted(n) && !n.Scalar().empty() &&
          n.Scalar().find_first_not_of("0123456789") == std::string::npos)
        ctx.fail(key, "expected a whole number >= 0 of at most 2^63 - 1 = 9223372036854775807, got " + show(n));
      if (!to_integer(n, k) || k < 0) ctx.fail(key, "expected a whole number >= 0, got " + show(n));
      check_bound(ctx, key, p, n, double(k));
      break;
    case ValueType::Boolean:
      try {
        if (is_quoted(n)) throw YAML::Exception(YAML::Mark::null_mark(), "quoted");
        (void)n.as<bool>();
      } catch (const YAML::Exception&) {
        ctx.fail(key, "expected true or false, got " + show(n));
      }
      break;
    case ValueType::Text:
    case ValueType::Path:
      if (!n.IsScalar() || n.Scalar().empty()) ctx.fail(key, "expected a non-empty string, got " + show(n));
      break;
    case ValueType::Choice: {
      bool found = false;
      std::string list;
      for (const auto& c : p.choices) {
        found = found || (n.IsScalar() && n.Scalar() == c);
        list += (list.empty() ? "" : ", ") + c;
      }
      if (!found) ctx.fail(key, "expected one of " + list + ", got " + show(n));
      break;
    }
    case ValueType::Vector3:
      if (!n.IsSequence() || n.size() != 3) ctx.fail(key, "expected [x, y, z], got " + show(n));
      for (const auto& c : n)
        if (!to_real(c, v)) ctx.fail(key, "expected [x, y, z] of numbers, got " + show(n));
      break;
    case ValueType::AxisList: {
      if (!n.IsSequence()) ctx.fail(key, "expected a list of axes among x, y, z, got " + show(n));
      std::string seen;
      for (const auto& c : n) {
        if (!c.IsScalar() || (c.Scalar() != "x" && c.Scalar() != "y" && c.Scalar() != "z") ||
            seen.find(c.Scalar()) != std::string::npos)
          ctx.fail(key, "expected a list of distinct axes among x, y, z, got " + show(n));
        seen += c.Scalar();
      }
      break;
    }
    case ValueType::Rows: {
      if (!n.IsSequence()) ctx.fail(key, "expected a list of rows [x, y, z, r] or [x, y, z, r, vx, vy, vz]");
      std::size_t row = 0;
      for (const auto& r : n) {
        bool ok = r.IsSequence() && (r.size() == 4 || r.size() == 7);
        if (ok)
          for (const auto& c : r) ok = ok && to_real(c, v);
        if (!ok)
          ctx.fail(key, "row " + std::to_string(row) + ": expected 4 or 7 numbers, got " + show(r));
        ++row;
      }
      break;
    }
  }
}

// Checks every key present in `node` against the table, recursively.
void validate_keys(const Context& ctx, const YAML::Node& node, const std::string& table_path,
                   const std::string& shown_path) {
  if (!node.IsMap()) {
    ctx.fail(shown_path, "expected a map of keys, got " + show(node));
  }
  std::vector<std::string> seen;
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    const std::string tpath = table_path.empty() ? key : table_path + "." + key;
    const std::string spath = shown_path.empty() ? key : shown_path + "." + key;
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) ctx.fail(spath, "given twice");
    seen.push_back(key);
    if (const Parameter* p = find_parameter(tpath)) {
      check_value(ctx, spath, *p, kv.second);
    } else if (tpath == "protocol") {
      // read and checked by read_protocol
    } else if (tpath == "walls") {
      if (!kv.second.IsSequence()) ctx.fail(spath, "expected a list of walls, got " + show(kv.second));
      for (std::size_t k = 0; k < kv.second.size(); ++k)
        validate_keys(ctx, kv.second[k], "walls[]", "walls." + std::to_string(k));
    } else if (is_section(tpath)) {
      validate_keys(ctx, kv.second, tpath, spath);
    } else {
      ctx.fail(spath, "unknown key (see docs/SCENES.md for the keys of a scene)");
    }
  }
}

// Fills defaults and reports missing required keys for the parameters directly below
// `table_prefix` (e.g. "solver." or "walls[].") in `section`.
void fill_section(const Context& ctx, YAML::Node section, const std::string& table_prefix,
                  const std::string& shown_prefix) {
  for (const auto& p : parameter_table()) {
    if (p.path.compare(0, table_prefix.size(), table_prefix) != 0) continue;
    const std::string rest = p.path.substr(table_prefix.size());
    if (rest.find('.') != std::string::npos) continue;  // belongs to a subsection
    if (section[rest]) continue;
    if (p.required) ctx.fail(shown_prefix + rest, "missing (required)");
    if (p.fallback) section[rest] = YAML::Load(*p.fallback);
  }
}

// An item of a list by its index or, for lists of named items (walls), by its name.
std::size_t list_index(const std::string& where, const std::string& part, const YAML::Node& list) {
  const std::size_t size = list.size();
  const bool digits = !part.empty() && part.find_first_not_of("0123456789") == std::string::npos;
  if (!digits) {
    for (std::size_t k = 0; k < size; ++k)
      if (list[k].IsMap() && list[k]["name"] && list[k]["name"].IsScalar() && list[k]["name"].Scalar() == part)
        return k;
    throw InputError(where + "'" + part + "' is neither a list index nor the name of an item");
  }
  const std::size_t idx = std::stoul(part);
  if (idx >= size) throw InputError(where + "list index " + part + " is out of range (the list has " +
                                    std::to_string(size) + " items)");
  return idx;
}

std::vector<std::string> key_parts(const std::string& where, const std::string& key) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string part; std::getline(ss, part, '.');) {
    if (part.empty()) throw InputError(where + "empty part in the key");
    parts.push_back(part);
  }
  if (parts.empty() || key.back() == '.') throw InputError(where + "empty part in the key");
  return parts;
}

// Sets the dotted `key` (list items by index or name) to `value` in the document; a null value
// removes the key, so that it returns to its default.
void assign(const std::string& where, YAML::Node root, const std::string& key, const YAML::Node& value) {
  const std::vector<std::string> parts = key_parts(where, key);
  // yaml-cpp nodes are handles: assigning through a copy modifies the document.
  YAML::Node cur = root;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const bool last = k + 1 == parts.size();
    if (cur.IsSequence()) {
      const std::size_t idx = list_index(where, parts[k], cur);
      if (last) {
        if (value.IsNull()) throw InputError(where + "a list item cannot be removed");
        cur[idx] = value;
      } else {
        YAML::Node next = cur[idx];
        cur.reset(next);
      }
    } else if (cur.IsMap() || cur.IsNull()) {
      if (last) {
        if (value.IsNull())
          cur.remove(parts[k]);
        else
          cur[parts[k]] = value;
      } else {
        if (!cur[parts[k]]) cur[parts[k]] = YAML::Node(YAML::NodeType::Map);
        YAML::Node next = cur[parts[k]];
        cur.reset(next);
      }
    } else {
      throw InputError(where + "'" + parts[k - 1] + "' holds a value, not keys");
    }
  }
}

void apply_override(const Context& ctx, YAML::Node root, const std::string& assignment) {
  const std::string where = ctx.file + ": --set '" + assignment + "': ";
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError(where + "expected KEY=VALUE");
  const std::string key = assignment.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw InputError(where + "the value is not valid YAML: " + e.msg);
  }
  check_map_keys(where, value, key);
  (void)ctx;
  assign(where, root, key, value);
}

Vec3 vec(const YAML::Node& n) { return {n[0].as<double>(), n[1].as<double>(), n[2].as<double>()}; }

// table_path: the key in the parameter table ("walls[].stress" for every wall's stress); empty
// where the node lies below a parameter.
void canonical_lines(const YAML::Node& n, const std::string& path, const std::string& table_path,
                     std::vector<std::string>& out);

// A key at its default is left out of the fingerprint, so that a key added to the table later (at
// a default that keeps the old behaviour) does not make older checkpoints another scene's.
bool at_default(const YAML::Node& n, const std::string& path, const std::string& table_path) {
  if (table_path.empty()) return false;
  const Parameter* p = find_parameter(table_path);
  if (!p || !p->fallback) return false;
  std::vector<std::string> value, fallback;
  canonical_lines(n, path, "", value);
  canonical_lines(YAML::Load(*p->fallback), path, "", fallback);
  return value == fallback;
}

void canonical_lines(const YAML::Node& n, const std::string& path, const std::string& table_path,
                     std::vector<std::string>& out) {
  // Phase keys drive a run (a restart or a protocol phase may change them), as time does.
  if (!table_path.empty() && is_phase_key(table_path)) return;
  // The Verlet skin changes when the pairs are searched, not which: the run is the same bit for bit.
  if (table_path == "contact.verlet_skin") return;
  if (at_default(n, path, table_path)) return;
  if (n.IsMap()) {
    for (const auto& kv : n) {
      const std::string key = kv.first.as<std::string>();
      canonical_lines(kv.second, path + "." + key, table_path.empty() ? "" : table_path + "." + key, out);
    }
  } else if (n.IsSequence()) {
    const bool items = table_path == "walls";  // the one list whose items hold parameters
    for (std::size_t k = 0; k < n.size(); ++k)
      canonical_lines(n[k], path + "[" + std::to_string(k) + "]", items ? "walls[]" : "", out);
  } else if (n.IsScalar()) {
    // Numbers compare by value (1e-3 and 0.001 are the same scene).
    double v = 0;
    std::ostringstream s;
    if (to_real(n, v)) {
      s.precision(17);
      s << v;
    } else {
      s << n.Scalar();
    }
    out.push_back(path + "=" + s.str());
  }
}

std::string physics_fingerprint(const YAML::Node& resolved) {
  std::vector<std::string> lines;
  for (const auto& kv : resolved) {
    const std::string key = kv.first.as<std::string>();
    // (accuracy: the keys it resolves are fingerprinted themselves)
    if (key == "time" || key == "output" || key == "solver" || key == "parallel" || key == "accuracy") continue;
    canonical_lines(kv.second, key, key, lines);
  }
  std::sort(lines.begin(), lines.end());
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a
  for (const auto& l : lines)
    for (unsigned char c : l + "\n") h = (h ^ c) * 1099511628211ull;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// A scene of `grains` grains must fit into the memory this machine has left (core/memory.hpp).
void check_memory(const Context& ctx, const std::string& key, double grains, double model_bytes = 0,
                  const std::string& model = "") {
  const std::string problem = memory_problem(grains, model_bytes, model);
  if (!problem.empty()) ctx.fail(key, problem);
}

std::vector<ParticleRow> read_particle_file(const Context& ctx, const std::string& path) {
  std::ifstream in(path);
  if (!in) ctx.fail("particles.file", "cannot read file '" + path + "'");
  std::vector<ParticleRow> rows;
  std::string line;
  for (std::size_t lineno = 1; std::getline(in, line); ++lineno) {
    if (auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream ls(line);
    std::vector<double> v;
    std::string tok;
    while (ls >> tok) {
      char* end = nullptr;
      const double d = std::strtod(tok.c_str(), &end);
      if (*end != '\0' || !std::isfinite(d))
        ctx.fail("particles.file", path + " line " + std::to_string(lineno) + ": '" + tok + "' is not a number");
      v.push_back(d);
    }
    if (v.empty()) continue;
    if (v.size() != 4 && v.size() != 7)
      ctx.fail("particles.file", path + " line " + std::to_string(lineno) + ": expected 4 or 7 numbers, got " +
                                     std::to_string(v.size()));
    ParticleRow r{{v[0], v[1], v[2]}, v[3], {}};
    if (v.size() == 7) r.velocity = {v[4], v[5], v[6]};
    rows.push_back(r);
    // Every 2^20 rows: a file too large for the machine is refused before it is read whole.
    if (rows.size() % (std::size_t(1) << 20) == 0) check_memory(ctx, "particles.file", double(rows.size()));
  }
  if (rows.empty()) ctx.fail("particles.file", "file '" + path + "' holds no particles");
  return rows;
}

// The phases of `protocol:` (scene/protocol.hpp). The values a phase sets are checked when the
// phase's scene is resolved (phase_scene); here the keys, which must be phase keys.
std::vector<Phase> read_protocol(const Context& ctx, const YAML::Node& list, const Scene& s) {
  if (!list.IsSequence() || list.size() == 0)
    ctx.fail("protocol", "expected a list of phases ({set: {KEY: VALUE}, until: {CONDITION: VALUE}}), got " + show(list));
  std::string phase_keys;
  for (const auto& k : phase_key_list()) phase_keys += (phase_keys.empty() ? "" : ", ") + k;
  std::vector<Phase> phases;
  for (std::size_t k = 0; k < list.size(); ++k) {
    const YAML::Node item = list[k];
    const std::string at = "protocol." + std::to_string(k);
    if (!item.IsMap()) ctx.fail(at, "expected a map with set, until (and name, zero_strain), got " + show(item));
    Phase phase;
    phase.name = "phase " + std::to_string(k);
    for (const auto& kv : item) {
      const std::string key = kv.first.as<std::string>();
      if (key != "name" && key != "set" && key != "until" && key != "zero_strain")
        ctx.fail(at + "." + key, "unknown key of a phase (expected name, set, until, zero_strain)");
    }
    if (item["name"]) {
      if (!item["name"].IsScalar() || item["name"].Scalar().empty())
        ctx.fail(at + ".name", "expected a non-empty string, got " + show(item["name"]));
      phase.name = item["name"].Scalar();
    }
    if (item["zero_strain"]) {
      try {
        phase.zero_strain = item["zero_strain"].as<bool>();
      } catch (const YAML::Exception&) {
        ctx.fail(at + ".zero_strain", "expected true or false, got " + show(item["zero_strain"]));
      }
    }
    if (const YAML::Node set = item["set"]) {
      if (!set.IsMap()) ctx.fail(at + ".set", "expected a map of dotted scene keys to values, got " + show(set));
      // Nested maps are dotted keys too ({walls: {top: {stress: 1}}} is walls.top.stress), which
      // is what --set protocol.K.set.walls.top.stress=1 writes; in order, a later one wins.
      std::vector<std::pair<std::string, YAML::Node>> entries;
      const std::function<void(const YAML::Node&, const std::string&)> flatten = [&](const YAML::Node& map,
                                                                                     const std::string& prefix) {
        for (const auto& kv : map) {
          const std::string key = prefix + kv.first.as<std::string>();
          if (kv.second.IsMap())
            flatten(kv.second, key + ".");
          else
            entries.emplace_back(key, kv.second);
        }
      };
      flatten(set, "");
      for (const auto& kv : entries) {
        const std::string& key = kv.first;
        const std::string shown = at + ".set." + key;
        std::vector<std::string> parts = key_parts(ctx.file + ": key '" + shown + "': ", key);
        std::string table_path = key;
        if (parts[0] == "walls") {
          if (parts.size() != 3) ctx.fail(shown, "expected walls.NAME.KEY (or walls.INDEX.KEY)");
          bool found = false;
          for (std::size_t w = 0; w < s.walls.size(); ++w)
            found = found || s.walls[w].name == parts[1] || std::to_string(w) == parts[1];
          if (!found) ctx.fail(shown, "no wall named (or numbered) '" + parts[1] + "'");
          table_path = "walls[]." + parts[2];
        }
        if (!find_parameter(table_path) || !is_phase_key(table_path))
          ctx.fail(shown, "not a key a phase may set (the phase keys: " + phase_keys + ")");
        phase.set.emplace_back(key, YAML::Clone(kv.second));
      }
    }
    const YAML::Node until = item["until"];
    if (!until || !until.IsMap() || until.size() == 0)
      ctx.fail(at + ".until", "expected one end condition: {steps: N}, {time: T}, {solid_fraction: X}, "
                              "{kinetic_energy: X}, {axial_strain: X} or {wall: NAME, position: X}");
    PhaseEnd& end = phase.until;
    auto number = [&](const char* name, Bound bound) {
      double v = 0;
      const Parameter p{std::string(name), ValueType::Real, std::nullopt, "-", bound, false, ""};
      check_value(ctx, at + ".until." + name, p, until[name]);
      to_real(until[name], v);
      return v;
    };
    if (until["wall"] || until["position"]) {
      if (until.size() != 2 || !until["wall"] || !until["position"])
        ctx.fail(at + ".until", "a wall's position is {wall: NAME, position: X}, alone");
      end.kind = PhaseEnd::Kind::WallPosition;
      end.wall = until["wall"].IsScalar() ? until["wall"].Scalar() : "";
      bool found = false;
      for (const auto& w : s.walls) found = found || w.name == end.wall;
      if (!found) ctx.fail(at + ".until.wall", "no wall named " + show(until["wall"]));
      end.value = number("position", Bound::None);
    } else {
      if (until.size() != 1)
        ctx.fail(at + ".until", "expected exactly one end condition, got " + show(until));
      const std::string key = until.begin()->first.as<std::string>();
      if (key == "steps") {
        long long n = 0;
        if (!to_integer(until["steps"], n) || n < 1 || has_leading_zero(until["steps"].Scalar()))
          ctx.fail(at + ".until.steps", "expected a whole number >= 1, got " + show(until["steps"]));
        end.kind = PhaseEnd::Kind::Steps;
        end.steps = std::uint64_t(n);
      } else {
        // The conditions on one number: its kind and range.
        static const std::map<std::string, std::pair<PhaseEnd::Kind, Bound>> kNumberEnds = {
            {"time", {PhaseEnd::Kind::Time, Bound::Positive}},
            {"solid_fraction", {PhaseEnd::Kind::SolidFraction, Bound::UnitInterval}},
            {"kinetic_energy", {PhaseEnd::Kind::KineticEnergy, Bound::NonNegative}},
            {"axial_strain", {PhaseEnd::Kind::AxialStrain, Bound::Positive}}};
        const auto found = kNumberEnds.find(key);
        if (found == kNumberEnds.end())
          ctx.fail(at + ".until." + key, "unknown end condition (expected steps, time, solid_fraction, "
                                         "kinetic_energy, axial_strain or wall with position)");
        end.kind = found->second.first;
        end.value = number(key.c_str(), found->second.second);
      }
    }
    if (end.kind == PhaseEnd::Kind::SolidFraction || end.kind == PhaseEnd::Kind::AxialStrain) {
      std::vector<Vec3> normals;
      for (const WallSpec& ws : s.walls) normals.push_back(ws.normal);
      if (!find_wall_box(normals, s.domain_length()).closed())
        ctx.fail(at + ".until", "solid_fraction and axial_strain are those of a closed box of walls (one wall "
                                "facing each way on each axis: docs/SCENES.md, Walled samples); the scene has none");
    }
    phases.push_back(std::move(phase));
  }
  return phases;
}

Scene build(const Context& ctx, YAML::Node root, const std::string& scene_dir) {
  Scene s;
  s.file = ctx.file;
  s.name = root["name"].as<std::string>();
  const auto& d = root["domain"];
  s.domain_min = vec(d["min"]);
  s.domain_max = vec(d["max"]);
  for (int a = 0; a < 3; ++a)
    if (!(s.domain_max[a] > s.domain_min[a]))
      ctx.fail("domain.max", "every component must exceed domain.min");
  for (const auto& axis : d["periodic"]) s.periodic[axis.Scalar()[0] - 'x'] = true;
  s.gravity = vec(root["gravity"]);

  const auto& p = root["particles"];
  s.density = p["density"].as<double>();
  s.fixed = p["fixed"].as<bool>();
  const int sources = int(bool(p["list"])) + int(bool(p["file"])) + int(bool(p["generate"]));
  if (sources != 1) ctx.fail("particles", "expected exactly one of list, file, generate");
  if (p["list"]) {
    s.source = Scene::Source::List;
    for (const auto& r : p["list"]) {
      ParticleRow row{{r[0].as<double>(), r[1].as<double>(), r[2].as<double>()}, r[3].as<double>(), {}};
      if (r.size() == 7) row.velocity = {r[4].as<double>(), r[5].as<double>(), r[6].as<double>()};
      s.rows.push_back(row);
    }
    if (s.rows.empty()) ctx.fail("particles.list", "expected at least one particle");
    check_memory(ctx, "particles.list", double(s.rows.size()));
  } else if (p["file"]) {
    s.source = Scene::Source::File;
    std::filesystem::path f = p["file"].as<std::string>();
    if (f.is_relative()) f = std::filesystem::path(scene_dir) / f;
    s.rows = read_particle_file(ctx, f.string());
    check_memory(ctx, "particles.file", double(s.rows.size()));
  } else {
    s.source = Scene::Source::Generate;
    auto g = p["generate"];
    GenerateSpec& gs = s.generate;
    gs.count = whole_number(g["count"]);
    check_memory(ctx, "particles.generate.count", double(gs.count));  // before the generator allocates
    gs.radius = g["radius"].as<double>();
    gs.radius_max = g["radius_max"] ? g["radius_max"].as<double>() : gs.radius;
    if (gs.radius_max < gs.radius) ctx.fail("particles.generate.radius_max", "must be >= particles.generate.radius");
    if (!g["radius_max"]) g["radius_max"] = YAML::Clone(g["radius"]);
    gs.solid_fraction = g["solid_fraction"] ? g["solid_fraction"].as<double>() : 0.0;
    gs.seed = whole_number(g["seed"]);
    if (!g["region_min"]) g["region_min"] = YAML::Clone(d["min"]);
    if (!g["region_max"]) g["region_max"] = YAML::Clone(d["max"]);
    gs.region_min = vec(g["region_min"]);
    gs.region_max = vec(g["region_max"]);
    for (int a = 0; a < 3; ++a) {
      if (gs.region_min[a] < s.domain_min[a] || gs.region_max[a] > s.domain_max[a])
        ctx.fail("particles.generate.region_min", "the region must lie inside the domain");
      if (!(gs.region_max[a] > gs.region_min[a]))
        ctx.fail("particles.generate.region_max", "every component must exceed region_min");
    }
    gs.growth_rate = g["growth_rate"].as<double>();
    gs.overlap_tolerance = g["overlap_tolerance"].as<double>();
  }
  for (std::size_t k = 0; k < s.rows.size(); ++k) {
    const auto& r = s.rows[k];
    const std::string key = s.source == Scene::Source::List ? "particles.list" : "particles.file";
    if (!(r.radius > 0))
      ctx.fail(key, "particle " + std::to_string(k) + ": radius must be > 0, got " + std::to_string(r.radius));
    for (int a = 0; a < 3; ++a)
      if (s.periodic[a] ? (r.position[a] < s.domain_min[a] || r.position[a] >= s.domain_max[a])
                        : (r.position[a] - r.radius * (1 - kExplicitOverlapTolerance) < s.domain_min[a] ||
                           r.position[a] + r.radius * (1 - kExplicitOverlapTolerance) > s.domain_max[a]))
        ctx.fail(key, "particle " + std::to_string(k) + " lies outside the domain");
  }

  s.friction = root["contact"]["friction"].as<double>();
  s.search_margin = root["contact"]["search_margin"].as<double>();
  s.verlet_skin = root["contact"]["verlet_skin"].as<double>();

  if (root["walls"]) {
    std::map<std::string, int> names;
    for (std::size_t k = 0; k < root["walls"].size(); ++k) {
      auto w = root["walls"][k];
      const std::string key = "walls." + std::to_string(k);
      WallSpec ws;
      ws.name = w["name"].as<std::string>();
      if (names[ws.name]++) ctx.fail(key + ".name", "wall name '" + ws.name + "' used twice");
      ws.point = vec(w["point"]);
      ws.shape = w["shape"].as<std::string>();
      ws.has_normal = bool(w["normal"]);
      if (ws.has_normal) {
        ws.normal = vec(w["normal"]);
        const double len = norm(ws.normal);
        if (!(len > 0)) ctx.fail(key + ".normal", "must not be zero");
        ws.normal = (1.0 / len) * ws.normal;
        for (int a = 0; a < 3; ++a)
          if (s.periodic[a] && std::abs(ws.normal[a]) > 1e-12)
            ctx.fail(key + ".normal", "must be perpendicular to the periodic axes");
      }
      ws.has_radius = bool(w["radius"]);
      if (ws.has_radius) ws.radius = w["radius"].as<double>();
      if (w["side"]) ws.side = w["side"].as<std::string>();
      ws.has_r_min = bool(w["r_min"]);
      if (ws.has_r_min) ws.r_min = w["r_min"].as<double>();
      ws.has_r_max = bool(w["r_max"]);
      if (ws.has_r_max) ws.r_max = w["r_max"].as<double>();
      ws.angular_velocity = w["angular_velocity"].as<double>();
      if (ws.shape != "plane" && s.periodic[2])
        ctx.fail(key + ".shape", "a " + ws.shape + " wall is about the z axis, which must not be periodic");
      ws.velocity = vec(w["velocity"]);
      ws.stress_controlled = bool(w["stress"]);
      if (ws.stress_controlled) ws.stress = w["stress"].as<double>();
      ws.strain_rate_controlled = bool(w["strain_rate"]);
      if (ws.strain_rate_controlled) ws.strain_rate = w["strain_rate"].as<double>();
      if (!w["friction"]) w["friction"] = YAML::Clone(root["contact"]["friction"]);
      ws.friction = w["friction"].as<double>();
      ws.glue_depth = w["glue_depth"].as<double>();
      // the shape's own keys first (contact/wall_shapes/NAME.cpp; the table checked the name):
      // a shape that has no normal refuses the controls that need one by their key
      wall_shapes()[find_wall_shape(ws.shape)].check(
          ws, [&](const std::string& k, const std::string& what) { ctx.fail(key + "." + k, what); });
      if (ws.stress_controlled) {
        int axis_count = 0;
        for (int a = 0; a < 3; ++a) axis_count += std::abs(ws.normal[a]) > 1e-12;
        if (axis_count != 1) ctx.fail(key + ".normal", "a stress-controlled wall needs a normal along x, y or z");
        ws.mass = w["mass"] ? w["mass"].as<double>() : 0.0;
      } else if (w["mass"]) {
        ctx.fail(key + ".mass", "only a stress-controlled wall (with 'stress') has a mass");
      }
      if (ws.strain_rate_controlled) {
        if (ws.stress_controlled)
          ctx.fail(key + ".strain_rate", "a wall holds either a stress or a strain rate, not both");
        if (normal_axis(ws.normal) < 0)
          ctx.fail(key + ".normal", "a strain-rate wall needs a normal along x, y or z");
      }
      s.walls.push_back(ws);
    }
    // A strain rate is a speed over the distance to the wall across the box: that wall must
    // exist, and be the only one facing it on the axis.
    std::vector<Vec3> normals;
    for (const WallSpec& ws : s.walls) normals.push_back(ws.normal);
    const WallBox box = find_wall_box(normals, s.domain_length());
    for (std::size_t k = 0; k < s.walls.size(); ++k) {
      if (!s.walls[k].strain_rate_controlled) continue;
      const std::string key = "walls." + std::to_string(k) + ".strain_rate";
      const int other = box.opposite(k);
      if (other < 0)
        ctx.fail(key, "a strain-rate wall needs an opposite wall (exactly one wall with the opposite normal on its "
                      "axis, and no other wall facing its way) to measure the distance L");
      if (!(dot(s.walls[other].point - s.walls[k].point, s.walls[k].normal) > 0))
        ctx.fail(key, "the opposite wall '" + s.walls[other].name + "' must lie on the grains' side of the wall");
    }
  }

  const auto& sv = root["solver"];
  s.solver.tolerance = sv["tolerance"].as<double>();
  s.solver.max_iterations = whole_number(sv["max_iterations"]);
  s.solver.seed = whole_number(sv["seed"]);
  s.solver.block_size = whole_number(sv["block_size"]);
  s.solver.criterion = sv["criterion"].as<std::string>() == "violation" ? SolverSpec::Criterion::Violation
                                                                       : SolverSpec::Criterion::ImpulseChange;
  s.solver.violation_tolerance = sv["violation_tolerance"].as<double>();
  s.solver.check_every = whole_number(sv["check_every"]);
  s.solver.method = sv["method"].as<std::string>();
  s.solver.relaxation = sv["relaxation"].as<double>();
  s.solver.warm_start = sv["warm_start"].as<bool>();

  auto t = root["time"];
  s.dt = t["dt"].as<double>();
  if (bool(t["steps"]) == bool(t["end"])) ctx.fail("time", "expected exactly one of steps, end");
  if (t["steps"]) {
    s.steps = whole_number(t["steps"]);
  } else {
    const double n = std::round(t["end"].as<double>() / s.dt);
    if (n < 1) ctx.fail("time.end", "must be at least one time step");
    // 2^63 (exact in a double): the step counter's range, as for time.steps (a larger count would
    // not convert: undefined behaviour, found by fuzzing)
    if (!(n < 0x1p63)) {
      char steps[32];
      std::snprintf(steps, sizeof steps, "%.6g", n);
      ctx.fail("time.end", "time.end / time.dt is " + std::string(steps) + " steps, more than 2^63 - 1");
    }
    s.steps = static_cast<std::uint64_t>(n);
  }
  s.max_step_displacement = t["max_step_displacement"].as<double>();
  s.accuracy = root["accuracy"].as<std::string>();
  const auto& o = root["output"];
  s.output.every = whole_number(o["every"]);
  s.output.snapshot_every = whole_number(o["snapshot_every"]);
  s.output.checkpoint_every = whole_number(o["checkpoint_every"]);
  s.imbalance_threshold = root["parallel"]["imbalance_threshold"].as<double>();
  s.rebalance_every = whole_number(root["parallel"]["rebalance_every"]);
  s.skin = root["parallel"]["skin"].as<double>();
  s.all_to_all = root["parallel"]["exchange"].as<std::string>() == "all_to_all";
  auto lq = root["liquid"];
  s.liquid_model = lq["model"].as<std::string>();
  if (!find_liquid_model(s.liquid_model)) {  // a choice of the table that no model serves yet
    std::string names;
    for (const auto& m : liquid_models()) names += (names.empty() ? "" : ", ") + m.name;
    ctx.fail("liquid.model", "model '" + s.liquid_model + "' is not available in this version (" + names + ")");
  }
  LiquidSpec& L = s.liquid;
  L.surface_tension = lq["surface_tension"].as<double>();
  const double theta_deg = lq["contact_angle"].as<double>();
  if (!(theta_deg < 90)) ctx.fail("liquid.contact_angle", "expected a value in [0, 90) degrees, got " + std::to_string(theta_deg));
  L.contact_angle = theta_deg * std::numbers::pi / 180.0;
  // The keys of each liquid model, read and checked by the model.
  LiquidKeys keys{lq, scene_dir, 0.5 * (s.domain_min.z + s.domain_max.z), s.domain_min, s.domain_max, false,
                  [&](const std::string& key, const std::string& what) { ctx.fail(key, what); }};
  for (const auto& m : liquid_models()) {
    if (!m.read) continue;
    keys.active = m.name == s.liquid_model;
    m.read(keys, L);
  }
  // With the liquid model known: the grains' memory with the model's share (the dry share alone
  // was checked where the grains were read, before anything was allocated for them).
  if (const double model_bytes = find_liquid_model(s.liquid_model)->bytes_per_grain; model_bytes > 0) {
    const char* key = s.source == Scene::Source::Generate ? "particles.generate.count"
                      : s.source == Scene::Source::File   ? "particles.file"
                                                          : "particles.list";
    const double grains = s.source == Scene::Source::Generate ? double(s.generate.count) : double(s.rows.size());
    check_memory(ctx, key, grains, model_bytes, s.liquid_model);
  }

  if (root["protocol"]) s.protocol = read_protocol(ctx, root["protocol"], s);

  s.resolved = root;
  s.physics_hash = physics_fingerprint(root);
  return s;
}

// The scene of a protocol's phase: the scene as written (with --set) and the sets of the phases
// up to `phase`, in order, resolved.
Scene resolve_phase(const Context& ctx, const Scene& base, std::size_t phase);

// The node at a dotted path of plain sections (no list items), or an undefined node.
YAML::Node find_path(YAML::Node root, const std::string& path) {
  YAML::Node cur = root;
  std::stringstream ss(path);
  for (std::string part; std::getline(ss, part, '.');) {
    if (!cur.IsMap() || !cur[part]) return YAML::Node(YAML::NodeType::Undefined);
    YAML::Node next = cur[part];
    cur.reset(next);  // (operator= would assign through the handle into the document)
  }
  return cur;
}

// The accuracy preset: each governed key the scene does not set gets the preset's value (balanced:
// left to fill_section, which gives the table's default). Returns each key's source, in the
// presets' order; the values are read once the scene is resolved.
std::vector<PresetResolution> apply_accuracy_preset(const Context& ctx, YAML::Node root) {
  const std::string name = root["accuracy"] ? root["accuracy"].Scalar() : *find_parameter("accuracy")->fallback;
  std::vector<PresetResolution> out;
  for (const PresetValues& v : accuracy_presets()) {
    PresetResolution r{v.path, "", "default"};
    if (find_path(root, v.path).IsDefined()) {
      r.source = "explicit";
    } else if (name != "balanced") {
      const Parameter* p = find_parameter(v.path);
      const YAML::Node value = YAML::Load(preset_value(v, name));
      check_value(ctx, v.path + " (set by accuracy: " + name + ")", *p, value);
      const std::size_t dot = v.path.rfind('.');  // the presets govern keys one level deep
      const std::string section = v.path.substr(0, dot);
      if (!root[section]) root[section] = YAML::Node(YAML::NodeType::Map);
      root[section][v.path.substr(dot + 1)] = value;
      r.source = "preset " + name;
    }
    out.push_back(r);
  }
  return out;
}

Scene resolve(const Context& ctx, YAML::Node root, const std::vector<std::string>& overrides,
              const std::string& scene_dir) {
  if (!root.IsMap()) throw InputError(ctx.file + ": expected a YAML map of scene keys at the top level");
  for (const auto& o : overrides) apply_override(ctx, root, o);
  const YAML::Node written = YAML::Clone(root);
  validate_keys(ctx, root, "", "");
  std::vector<PresetResolution> preset = apply_accuracy_preset(ctx, root);
  fill_section(ctx, root, "", "");
  for (const char* sec : kSections) {
    if (!root[sec]) root[sec] = YAML::Node(YAML::NodeType::Map);
    fill_section(ctx, root[sec], std::string(sec) + ".", std::string(sec) + ".");
  }
  if (root["particles"]["generate"])
    fill_section(ctx, root["particles"]["generate"], "particles.generate.", "particles.generate.");
  if (root["walls"])
    for (std::size_t k = 0; k < root["walls"].size(); ++k)
      fill_section(ctx, root["walls"][k], "walls[].", "walls." + std::to_string(k) + ".");
  Scene s = build(ctx, root, scene_dir);
  for (PresetResolution& r : preset) {
    YAML::Emitter e;
    e << find_path(s.resolved, r.key);
    r.value = e.c_str();
  }
  s.preset_resolution = std::move(preset);
  s.written = written;
  s.scene_dir = scene_dir;
  return s;
}

Scene resolve_phase(const Context& ctx, const Scene& base, std::size_t phase) {
  YAML::Node root = YAML::Clone(base.written);
  for (std::size_t k = 0; k <= phase; ++k)
    for (const auto& [key, value] : base.protocol[k].set)
      assign(ctx.file + ": key 'protocol." + std::to_string(k) + ".set." + key + "': ", root, key, value);
  try {
    return resolve(ctx, root, {}, base.scene_dir);
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) + " (in the scene of protocol phase " + std::to_string(phase) + " '" +
                     base.protocol[phase].name + "', its sets and those of the phases before it applied)");
  }
}

// Every phase's scene must be valid: checked once, when the scene is read.
void check_phases(const Context& ctx, const Scene& s) {
  for (std::size_t k = 0; k < s.protocol.size(); ++k) {
    const Scene p = resolve_phase(ctx, s, k);
    if (p.physics_hash != s.physics_hash)  // phase keys are left out of the fingerprint
      throw std::logic_error("protocol phase " + std::to_string(k) + " changes the physics fingerprint");
  }
}

}  // namespace

Scene phase_scene(const Scene& base, std::size_t phase) {
  if (phase >= base.protocol.size()) throw std::out_of_range("phase_scene: no such phase");
  return resolve_phase(Context{base.file}, base, phase);
}

Scene parse_scene(const std::string& yaml_text, const std::string& file, const std::vector<std::string>& overrides) {
  Context ctx{file};
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw InputError(file + ": broken YAML at line " + std::to_string(e.mark.line + 1) + ", column " +
                     std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  check_map_keys(file + ": ", root, "");
  const auto dir = std::filesystem::path(file).parent_path().string();
  Scene s = resolve(ctx, root, overrides, dir.empty() ? "." : dir);
  check_phases(ctx, s);
  return s;
}

Scene load_scene(const std::string& file, const std::vector<std::string>& overrides) {
  std::ifstream in(file);
  if (!in) throw InputError(file + ": cannot read the scene file");
  std::stringstream buf;
  buf << in.rdbuf();
  return parse_scene(buf.str(), file, overrides);
}

std::uint64_t whole_number(const YAML::Node& n) {
  long long k = 0;
  if (!to_integer(n, k) || k < 0) {
    const YAML::Mark at = n.Mark();
    throw InputError("line " + std::to_string(at.line + 1) + ", column " + std::to_string(at.column + 1) +
                     ": expected a whole number >= 0, got " + show(n));
  }
  return static_cast<std::uint64_t>(k);
}

double default_number(const std::string& key) {
  const Parameter* p = find_parameter(key);
  if (!p || !p->fallback) throw InputError("no default for scene key '" + key + "'");
  return YAML::Load(*p->fallback).as<double>();
}

std::string preset_report(const Scene& s) {
  std::string out = "# accuracy: " + s.accuracy + " (what it governs, docs/SCENES.md, Accuracy presets)\n";
  for (const PresetResolution& r : s.preset_resolution) out += "#   " + r.key + " = " + r.value + " (" + r.source + ")\n";
  return out;
}

std::string emit_resolved(const Scene& s) {
  YAML::Emitter e;
  e << s.resolved;
  return std::string(e.c_str()) + "\n" + preset_report(s);
}

}  // namespace wetcd::scene
