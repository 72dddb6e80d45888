#include "fuzz_harness.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <vector>

#include "wetcd/core/errors.hpp"
#include "wetcd/io/state_file.hpp"
#include "wetcd/scene/scene.hpp"

namespace wetcd::fuzz {

namespace {

// The scene that --set lines modify: walls, a protocol and a liquid block give the overrides
// something to reach (a dry model, so the bridge table is never read).
const char* const kSetBase =
    "name: fuzz\n"
    "domain: {min: [0, 0, 0], max: [4, 4, 4], periodic: [x]}\n"
    "particles: {density: 2, list: [[2, 2, 1, 0.5], [2, 2, 2.2, 0.5, 0, 0, -1]]}\n"
    "walls: [{name: floor, point: [0, 0, 0], normal: [0, 0, 1]}]\n"
    "time: {dt: 0.01, steps: 5}\n"
    "liquid: {model: none}\n"
    "protocol: [{name: one, set: {contact.friction: 0}, until: {steps: 2}}]\n";

Refusal refused(const auto& parse) {
  try {
    parse();
  } catch (const InputError& e) {
    return std::string(e.what());
  }
  return std::nullopt;
}

void write_file(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
}

// Hands out the input's bytes; zeros once they run out, so every input makes some file.
class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint8_t next() { return pos_ < size_ ? data_[pos_++] : 0; }
  std::uint64_t word() {
    std::uint64_t v = 0;
    for (int k = 0; k < 8; ++k) v = (v << 8) | next();
    return v;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_, pos_ = 0;
};

enum class Kind { F64, U64, U32, I32, Str };

struct DatasetPlan {
  const char* path;
  Kind kind;
  int columns;  // 0: 1-D
  int group;    // which row count: 0 particles, 1 contacts, 2 bridges, 3 clusters, 4 faces,
                // 5 cells, 6 one, 7 wall contacts, 8 walls, 9 pore cells, 10 vertices
  bool optional;
};

const DatasetPlan kLayout[] = {
    {"/particles/id", Kind::U64, 0, 0, false},          {"/particles/position", Kind::F64, 3, 0, false},
    {"/particles/velocity", Kind::F64, 3, 0, false},    {"/particles/angular_velocity", Kind::F64, 3, 0, false},
    {"/particles/radius", Kind::F64, 0, 0, false},      {"/particles/glued_wall", Kind::I32, 0, 0, true},
    {"/particles/film_volume", Kind::F64, 0, 0, true},  {"/contacts/ids", Kind::U64, 2, 1, false},
    {"/contacts/impulse", Kind::F64, 3, 1, false},      {"/bridges/ids", Kind::U64, 2, 2, true},
    {"/bridges/volume", Kind::F64, 0, 2, true},         {"/bridges/pressure", Kind::F64, 0, 2, true},
    {"/bridges/force", Kind::F64, 0, 2, true},          {"/bridges/alive", Kind::U32, 0, 2, true},
    {"/bridges/cluster", Kind::I32, 0, 2, true},        {"/clusters/volume", Kind::F64, 0, 3, true},
    {"/clusters/pressure", Kind::F64, 0, 3, true},      {"/clusters/radius", Kind::F64, 0, 3, true},
    {"/clusters/trapped_gas", Kind::F64, 0, 3, true},   {"/clusters/morphology", Kind::U32, 0, 3, true},
    {"/clusters/pores", Kind::U32, 0, 3, true},         {"/clusters/throats", Kind::U32, 0, 3, true},
    {"/clusters/menisci", Kind::U32, 0, 3, true},       {"/clusters/bridges", Kind::U32, 0, 3, true},
    {"/clusters/face_cluster", Kind::I32, 0, 4, true},  {"/clusters/cell_cluster", Kind::I32, 0, 5, true},
    {"/clusters/cell_gas", Kind::F64, 0, 5, true},      {"/clusters/source_volume", Kind::F64, 0, 6, true},
    {"/pores/cell_state", Kind::U32, 0, 9, true},       {"/pores/cell_content", Kind::F64, 0, 9, true},
    {"/pores/cell_pressure", Kind::F64, 0, 9, true},    {"/pores/cell_vertex", Kind::U32, 4, 9, true},
    {"/pores/vertex_grain", Kind::U64, 0, 10, true},    {"/pores/reservoir_inflow", Kind::F64, 0, 6, true},
    {"/wall_contacts/particle", Kind::U64, 0, 7, false}, {"/wall_contacts/wall", Kind::U32, 0, 7, false},
    {"/wall_contacts/impulse", Kind::F64, 3, 7, false}, {"/walls/name", Kind::Str, 0, 8, false},
    {"/walls/position", Kind::F64, 3, 8, false},        {"/walls/velocity", Kind::F64, 3, 8, false},
    {"/walls/force", Kind::F64, 3, 8, false},           {"/walls/initial_position", Kind::F64, 3, 8, true},
    {"/decomposition/bin_owner", Kind::I32, 0, 0, true},
};

hid_t memory_type(Kind k) {
  switch (k) {
    case Kind::F64: return H5T_NATIVE_DOUBLE;
    case Kind::U64: return H5T_NATIVE_UINT64;
    case Kind::U32: return H5T_NATIVE_UINT32;
    case Kind::I32: return H5T_NATIVE_INT32;
    case Kind::Str: break;
  }
  return H5T_NATIVE_UINT8;
}

// Creates the groups above `path` that are missing.
void make_groups(hid_t file, const std::string& path) {
  for (auto slash = path.find('/', 1); slash != std::string::npos; slash = path.find('/', slash + 1)) {
    const std::string group = path.substr(0, slash);
    if (H5Lexists(file, group.c_str(), H5P_DEFAULT) > 0) continue;
    const hid_t g = H5Gcreate2(file, group.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (g >= 0) H5Gclose(g);
  }
}

void write_dataset(hid_t file, const std::string& path, Kind kind, int rank, hsize_t rows, hsize_t columns,
                   Bytes& in) {
  make_groups(file, path);
  const hsize_t dims[2] = {rows, columns};
  const hid_t space = H5Screate_simple(rank, dims, nullptr);
  const hsize_t count = rank == 2 ? rows * columns : rows;
  if (kind == Kind::Str) {
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, 8);
    std::vector<char> text(count * 8);
    for (char& c : text) c = char(in.next());
    const hid_t set = H5Dcreate2(file, path.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (set >= 0) {
      H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data());
      H5Dclose(set);
    }
    H5Tclose(type);
  } else {
    // Small values mostly (ids and wall rows near the valid range), any bit pattern sometimes.
    std::vector<std::uint64_t> raw(count);
    for (auto& v : raw) {
      const std::uint8_t b = in.next();
      v = b == 0xff ? in.word() : b;
    }
    std::vector<std::uint8_t> buffer(count * 8);
    for (hsize_t k = 0; k < count; ++k) {
      switch (kind) {
        case Kind::F64: { const double d = double(raw[k]) * 0.125; std::memcpy(&buffer[8 * k], &d, 8); break; }
        case Kind::U64: std::memcpy(&buffer[8 * k], &raw[k], 8); break;
        case Kind::U32: { const auto u = std::uint32_t(raw[k]); std::memcpy(&buffer[4 * k], &u, 4); break; }
        case Kind::I32: { const auto i = std::int32_t(raw[k]) - 2; std::memcpy(&buffer[4 * k], &i, 4); break; }
        case Kind::Str: break;
      }
    }
    const hid_t type = memory_type(kind);
    const hid_t set = H5Dcreate2(file, path.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (set >= 0) {
      H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data());
      H5Dclose(set);
    }
  }
  H5Sclose(space);
}

void write_number_attribute(hid_t file, const char* name, Kind kind, Bytes& in) {
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t type = memory_type(kind);
  std::uint64_t raw = in.next();
  if (raw == 0xff) raw = in.word();
  std::uint8_t buffer[8] = {};
  if (kind == Kind::F64) {
    const double d = double(raw);
    std::memcpy(buffer, &d, 8);
  } else {
    std::memcpy(buffer, &raw, 8);  // little-endian: the low bytes are the narrower types' value
  }
  const hid_t a = H5Acreate2(file, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  if (a >= 0) {
    H5Awrite(a, type, buffer);
    H5Aclose(a);
  }
  H5Sclose(space);
}

void write_string_attribute(hid_t file, const char* name, Bytes& in) {
  const std::size_t length = 1 + in.next() % 16;
  std::string text(length, ' ');
  for (char& c : text) c = char(in.next());
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, length);
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(file, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  if (a >= 0) {
    H5Awrite(a, type, text.data());
    H5Aclose(a);
  }
  H5Sclose(space);
  H5Tclose(type);
}

struct AttributePlan {
  const char* name;
  Kind kind;
};
const AttributePlan kAttributes[] = {
    {"complete", Kind::U32},   {"step", Kind::U64},          {"time", Kind::F64},
    {"dt", Kind::F64},         {"version", Kind::Str},       {"ranks", Kind::I32},
    {"scene_hash", Kind::Str}, {"scene_name", Kind::Str},    {"kind", Kind::Str},
    {"time_origin", Kind::F64}, {"step_origin", Kind::U64},  {"capped_steps", Kind::U64},
    {"protocol_phase", Kind::I32}, {"phase_start_step", Kind::U64}, {"phase_start_time", Kind::F64},
};

// The structured mutation: every choice of the layout is one byte of the input.
void write_structured(const std::string& path, Bytes& in) {
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) return;
  for (const auto& a : kAttributes) {
    const std::uint8_t choice = in.next() % 8;
    if (choice == 7) continue;  // missing
    const Kind kind = choice == 6 ? (a.kind == Kind::Str ? Kind::F64 : Kind::Str) : a.kind;  // wrong type
    if (std::string(a.name) == "complete" && choice < 6) {
      // mostly the value a finished writer leaves, so the reader gets past it
      const std::uint8_t one[1] = {1};
      Bytes fixed(one, 1);
      write_number_attribute(file, a.name, kind, fixed);
    } else if (kind == Kind::Str) {
      write_string_attribute(file, a.name, in);
    } else {
      write_number_attribute(file, a.name, kind, in);
    }
  }
  hsize_t rows[11];
  for (auto& r : rows) r = in.next() % 6;
  rows[6] = 1;
  for (const auto& d : kLayout) {
    const std::uint8_t choice = in.next() % 16;
    if (choice == 15 || (d.optional && choice >= 11)) continue;  // left out
    Kind kind = d.kind;
    int rank = d.columns == 0 ? 1 : 2;
    hsize_t columns = d.columns == 0 ? 1 : d.columns;
    hsize_t n = rows[d.group];
    if (choice == 8) kind = kind == Kind::F64 ? Kind::U64 : (kind == Kind::Str ? Kind::I32 : Kind::F64);
    if (choice == 9) rank = 3 - rank;                       // 1-D where 2-D is expected, or back
    if (choice == 10) columns += 1 + in.next() % 3, n += in.next() % 3;  // other columns, other rows
    if (choice == 14 && !d.optional) {
      // a dataset that claims 2^36+ rows: HDF5 allocates its storage only when it is written,
      // so the file stays small while the reader is told of terabytes
      n = (hsize_t(1) << 36) + in.next();
      make_groups(file, d.path);
      const hsize_t dims[2] = {n, columns};
      const hid_t space = H5Screate_simple(rank, dims, nullptr);
      const hid_t type = kind == Kind::Str ? H5Tcopy(H5T_C_S1) : H5Tcopy(memory_type(kind));
      const hid_t set = H5Dcreate2(file, d.path, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      if (set >= 0) H5Dclose(set);
      H5Tclose(type);
      H5Sclose(space);
      continue;
    }
    write_dataset(file, d.path, kind, rank, n, columns, in);
  }
  H5Fclose(file);
}

}  // namespace

Refusal feed_scene(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  return refused([&] { (void)scene::parse_scene(text, "fuzz.yaml"); });
}

Refusal feed_set(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> overrides;
  std::string line;
  for (std::size_t k = 0; k <= size; ++k) {
    if (k == size || data[k] == '\n') {
      overrides.push_back(line);
      line.clear();
    } else {
      line += char(data[k]);
    }
  }
  return refused([&] { (void)scene::parse_scene(kSetBase, "fuzz.yaml", overrides); });
}

Refusal feed_particles(const std::uint8_t* data, std::size_t size, const std::string& scratch) {
  write_file(scratch + "/particles.txt", data, size);
  const std::string scene =
      "name: fuzz\n"
      "domain: {min: [0, 0, 0], max: [4, 4, 4]}\n"
      "particles: {density: 2, file: particles.txt}\n"
      "time: {dt: 0.01, steps: 5}\n";
  return refused([&] { (void)scene::parse_scene(scene, scratch + "/fuzz.yaml"); });
}

Refusal feed_checkpoint(const std::uint8_t* data, std::size_t size, const std::string& scratch,
                        const parallel::Communicator& comm) {
  const std::string path = scratch + "/checkpoint.h5";
  if (size > 0 && data[0] % 2 == 1) {
    Bytes in(data + 1, size - 1);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // the writer's own failures (odd shapes) are quiet
    write_structured(path, in);
  } else {
    write_file(path, size > 0 ? data + 1 : data, size > 0 ? size - 1 : 0);
  }
  return refused([&] { (void)io::read_state_file(path, comm); });
}

}  // namespace wetcd::fuzz
