#include "wetcd/io/state_file.hpp"

#include "wetcd/parallel/communicator.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <optional>
#include <stdexcept>

#include "wetcd/core/errors.hpp"
#include "wetcd/io/atomic_file.hpp"
#include "wetcd/io/hdf5_handle.hpp"

#ifndef WETCD_VERSION
#error "WETCD_VERSION must be defined by the build (CMakeLists.txt)"
#endif

namespace wetcd::io {

namespace {

namespace fs = std::filesystem;

constexpr std::uint32_t kComplete = 1;

std::string size_problem(const char* what, std::size_t got, std::size_t rows, std::size_t columns,
                         const char* rows_of) {
  if (got == rows * columns) return "";
  return std::string(what) + " holds " + std::to_string(got) + " values, expected " +
         std::to_string(rows * columns) + " (" + std::to_string(rows) + " " + rows_of + " x " +
         std::to_string(columns) + ")";
}

// Empty when this rank's record can be written; otherwise what is inconsistent.
std::string layout_problem(const StateRecord& s, bool film_in_file, bool glue_in_file) {
  const std::size_t n = s.id.size();
  const std::size_t k = s.wall_contact_particle.size();
  const std::size_t w = s.wall_name.size();
  if (s.contact_ids.size() % 2 != 0) return "contact_ids has an odd number of values";
  const std::size_t m = s.contact_ids.size() / 2;
  for (const std::string& p :
       {size_problem("position", s.position.size(), n, 3, "particles"),
        size_problem("velocity", s.velocity.size(), n, 3, "particles"),
        size_problem("angular_velocity", s.angular_velocity.size(), n, 3, "particles"),
        size_problem("radius", s.radius.size(), n, 1, "particles"),
        glue_in_file ? size_problem("glued_wall", s.glued_wall.size(), n, 1, "particles") : std::string(),
        film_in_file ? size_problem("film_volume", s.film_volume.size(), n, 1, "particles")
                     : std::string(),
        size_problem("contact_impulse", s.contact_impulse.size(), m, 3, "contacts"),
        size_problem("bridge_volume", s.bridge_volume.size(), s.bridge_ids.size() / 2, 1, "bridges"),
        size_problem("bridge_pressure", s.bridge_pressure.size(), s.bridge_ids.size() / 2, 1, "bridges"),
        size_problem("bridge_force", s.bridge_force.size(), s.bridge_ids.size() / 2, 1, "bridges"),
        s.bridge_alive.empty() ? std::string()
                               : size_problem("bridge_alive", s.bridge_alive.size(), s.bridge_ids.size() / 2, 1, "bridges"),
        s.bridge_alive.empty() ? std::string()
                               : size_problem("bridge_cluster", s.bridge_cluster.size(), s.bridge_ids.size() / 2, 1, "bridges"),
        size_problem("wall_contact_wall", s.wall_contact_wall.size(), k, 1, "wall contacts"),
        size_problem("wall_contact_impulse", s.wall_contact_impulse.size(), k, 3,
                     "wall contacts"),
        size_problem("wall_position", s.wall_position.size(), w, 3, "walls"),
        size_problem("wall_velocity", s.wall_velocity.size(), w, 3, "walls"),
        size_problem("wall_force", s.wall_force.size(), w, 3, "walls"),
        s.wall_initial_position.empty()
            ? std::string()
            : size_problem("wall_initial_position", s.wall_initial_position.size(), w, 3, "walls")})
    if (!p.empty()) return p;
  return "";
}

// What write_datasets writes through: into an HDF5 file, or nowhere (file null), counting this
// rank's bytes either way, so that the room checked for a file comes from the same list of
// datasets as the file itself. (The collectives that decide which datasets exist run alike.)
class DatasetWriter {
 public:
  DatasetWriter(Hdf5File* file, const parallel::Communicator& comm) : file_(file), comm_(comm) {}
  const parallel::Communicator& comm() const { return comm_; }
  std::uint64_t bytes() const { return bytes_; }
  void create_group(const std::string& group) {
    if (file_) file_->create_group(group);
  }
  template <Hdf5Number T>
  void write_1d(const std::string& dataset, std::span<const T> local, const RowRange& rows) {
    bytes_ += local.size() * sizeof(T);
    if (file_) file_->write_1d<T>(dataset, local, rows);
  }
  template <Hdf5Number T>
  void write_2d(const std::string& dataset, std::span<const T> local, std::size_t columns, const RowRange& rows) {
    bytes_ += local.size() * sizeof(T);
    if (file_) file_->write_2d<T>(dataset, local, columns, rows);
  }
  void write_strings(const std::string& dataset, const std::vector<std::string>& local, const RowRange& rows) {
    if (file_) return file_->write_strings(dataset, local, rows);
    // As Hdf5File stores them: one width for all rows, the longest string over all ranks.
    std::uint64_t longest = 1;
    for (const std::string& n : local) longest = std::max<std::uint64_t>(longest, n.size());
    bytes_ += local.size() * comm_.max(longest);
  }

 private:
  Hdf5File* file_;
  const parallel::Communicator& comm_;
  std::uint64_t bytes_ = 0;
};

// The one list of a state file's datasets.
void write_datasets(DatasetWriter& file, const StateRecord& s, bool film_in_file, bool glue_in_file) {
  const parallel::Communicator& comm = file.comm();
  const RowRange particles = distribute_rows(comm, s.id.size());
  file.create_group("/particles");
  file.write_1d<std::uint64_t>("/particles/id", s.id, particles);
  file.write_2d<double>("/particles/position", s.position, 3, particles);
  file.write_2d<double>("/particles/velocity", s.velocity, 3, particles);
  file.write_2d<double>("/particles/angular_velocity", s.angular_velocity, 3, particles);
  file.write_1d<double>("/particles/radius", s.radius, particles);
  if (glue_in_file) file.write_1d<std::int32_t>("/particles/glued_wall", s.glued_wall, particles);
  if (film_in_file) file.write_1d<double>("/particles/film_volume", s.film_volume, particles);

  const RowRange contacts = distribute_rows(comm, s.contact_ids.size() / 2);
  file.create_group("/contacts");
  file.write_2d<std::uint64_t>("/contacts/ids", s.contact_ids, 2, contacts);
  file.write_2d<double>("/contacts/impulse", s.contact_impulse, 3, contacts);

  if (film_in_file) {
    const RowRange bridges = distribute_rows(comm, s.bridge_ids.size() / 2);
    file.create_group("/bridges");
    file.write_2d<std::uint64_t>("/bridges/ids", s.bridge_ids, 2, bridges);
    file.write_1d<double>("/bridges/volume", s.bridge_volume, bridges);
    file.write_1d<double>("/bridges/pressure", s.bridge_pressure, bridges);
    file.write_1d<double>("/bridges/force", s.bridge_force, bridges);
    if (comm.any(!s.bridge_alive.empty())) {
      file.write_1d<std::uint32_t>("/bridges/alive", s.bridge_alive, bridges);
      file.write_1d<std::int32_t>("/bridges/cluster", s.bridge_cluster, bridges);
    }
  }

  if (comm.any(s.has_clusters)) {
    const RowRange clusters = distribute_rows(comm, s.cluster_volume.size());
    const RowRange faces = distribute_rows(comm, s.cluster_of_face.size());
    const RowRange cells = distribute_rows(comm, s.cluster_of_cell.size());
    const RowRange one = distribute_rows(comm, s.cluster_source_volume.size());
    file.create_group("/clusters");
    file.write_1d<double>("/clusters/volume", s.cluster_volume, clusters);
    file.write_1d<double>("/clusters/pressure", s.cluster_pressure, clusters);
    file.write_1d<double>("/clusters/radius", s.cluster_radius, clusters);
    file.write_1d<double>("/clusters/trapped_gas", s.cluster_trapped_gas, clusters);
    file.write_1d<std::uint32_t>("/clusters/morphology", s.cluster_morphology, clusters);
    file.write_1d<std::uint32_t>("/clusters/pores", s.cluster_pores, clusters);
    file.write_1d<std::uint32_t>("/clusters/throats", s.cluster_throats, clusters);
    file.write_1d<std::uint32_t>("/clusters/menisci", s.cluster_menisci, clusters);
    file.write_1d<std::uint32_t>("/clusters/bridges", s.cluster_bridges, clusters);
    file.write_1d<std::int32_t>("/clusters/face_cluster", s.cluster_of_face, faces);
    file.write_1d<std::int32_t>("/clusters/cell_cluster", s.cluster_of_cell, cells);
    file.write_1d<double>("/clusters/cell_gas", s.cluster_cell_gas, cells);
    file.write_1d<double>("/clusters/source_volume", s.cluster_source_volume, one);
  }

  if (comm.any(s.has_pores)) {
    const RowRange vertices = distribute_rows(comm, s.pore_vertex_grain.size());
    const RowRange cells = distribute_rows(comm, s.pore_cell_state.size());
    const RowRange faces = distribute_rows(comm, s.pore_face_area.size());
    const RowRange one = distribute_rows(comm, s.pore_reservoir_inflow.size());
    file.create_group("/pores");
    file.write_2d<double>("/pores/vertex_position", s.pore_vertex_position, 3, vertices);
    file.write_1d<std::uint64_t>("/pores/vertex_grain", s.pore_vertex_grain, vertices);
    file.write_2d<std::uint32_t>("/pores/cell_vertex", s.pore_cell_vertex, 4, cells);
    file.write_1d<double>("/pores/cell_volume", s.pore_cell_volume, cells);
    file.write_1d<std::uint32_t>("/pores/cell_state", s.pore_cell_state, cells);
    file.write_1d<double>("/pores/cell_saturation", s.pore_cell_saturation, cells);
    file.write_1d<double>("/pores/cell_content", s.pore_cell_content, cells);
    file.write_1d<double>("/pores/cell_pressure", s.pore_cell_pressure, cells);
    file.write_2d<double>("/pores/cell_centre", s.pore_cell_centre, 3, cells);
    file.write_2d<std::int32_t>("/pores/face_cells", s.pore_face_cells, 2, faces);
    file.write_1d<double>("/pores/face_area", s.pore_face_area, faces);
    file.write_1d<double>("/pores/face_r_eff", s.pore_face_r_eff, faces);
    file.write_1d<double>("/pores/face_conductance", s.pore_face_conductance, faces);
    file.write_1d<double>("/pores/face_meniscus_radius", s.pore_face_meniscus_radius, faces);
    file.write_1d<double>("/pores/reservoir_inflow", s.pore_reservoir_inflow, one);
    if (comm.any(!s.pore_cell_cluster_volume.empty()))
      file.write_1d<double>("/pores/cell_cluster_volume", s.pore_cell_cluster_volume, cells);
  }

  const RowRange wall_contacts = distribute_rows(comm, s.wall_contact_particle.size());
  file.create_group("/wall_contacts");
  file.write_1d<std::uint64_t>("/wall_contacts/particle", s.wall_contact_particle, wall_contacts);
  file.write_1d<std::uint32_t>("/wall_contacts/wall", s.wall_contact_wall, wall_contacts);
  file.write_2d<double>("/wall_contacts/impulse", s.wall_contact_impulse, 3, wall_contacts);

  const RowRange walls = distribute_rows(comm, s.wall_name.size());
  file.create_group("/walls");
  file.write_strings("/walls/name", s.wall_name, walls);
  file.write_2d<double>("/walls/position", s.wall_position, 3, walls);
  file.write_2d<double>("/walls/velocity", s.wall_velocity, 3, walls);
  file.write_2d<double>("/walls/force", s.wall_force, 3, walls);
  if (comm.any(!s.wall_initial_position.empty()))
    file.write_2d<double>("/walls/initial_position", s.wall_initial_position, 3, walls);

  const RowRange bins = distribute_rows(comm, s.bin_owner.size());
  file.create_group("/decomposition");
  file.write_1d<std::int32_t>("/decomposition/bin_owner", s.bin_owner, bins);
}

// Rank 0: allocates the first `bytes` of the temporary; an empty string, or what went wrong.
// Claim: creates (truncates) the file and sets its size (posix_fallocate, which also meets a
// file-size limit). Hold: the file exists and keeps its size (FALLOC_FL_KEEP_SIZE); a file system
// without fallocate (EOPNOTSUPP) keeps the claim's check alone.
enum class Room { Claim, Hold };
std::string allocate_room(const std::string& temporary, std::uint64_t bytes, Room how) {
  const int fd = how == Room::Claim ? ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644)
                                    : ::open(temporary.c_str(), O_WRONLY | O_CLOEXEC);
  int cause = fd < 0 ? errno : 0;
  if (fd >= 0 && how == Room::Claim) cause = ::posix_fallocate(fd, 0, off_t(bytes));
  if (fd >= 0 && how == Room::Hold && ::fallocate(fd, FALLOC_FL_KEEP_SIZE, 0, off_t(bytes)) != 0)
    cause = errno == EOPNOTSUPP ? 0 : errno;
  if (fd >= 0) ::close(fd);
  if (cause == 0) return "";
  return std::string(how == Room::Claim ? "cannot reserve " : "cannot hold ") + std::to_string(bytes) +
         " bytes for " + temporary + ": " + std::strerror(cause);
}

// HDF5 1.10 cannot survive a write that fails for want of space: the file it fails to close
// stays registered, and the library crashes on it (H5Fclose, or its clean-up at MPI finalisation;
// see hdf5_file_abandoned). So the room is claimed on disk first: posix_fallocate of the
// temporary proves the file's size is free (a full disk or a file-size limit is then an error
// before HDF5 writes a byte). The HDF5 create truncates the temporary, which gives the room back;
// hold_room takes it again, without changing the file's size, before any data is written, so
// that another process filling the disk meanwhile cannot fail the writes (docs/VALIDATION.md,
// "Full disks"). Collective; throws AtomicWriteError (removing the temporary) when the room is
// not there. Returns the bytes claimed.
std::uint64_t reserve_room(const std::string& path, const std::string& temporary, const StateRecord& s,
                           bool film_in_file, bool glue_in_file, const parallel::Communicator& comm) {
  DatasetWriter count(nullptr, comm);
  write_datasets(count, s, film_in_file, glue_in_file);
  // The metadata of a state file: 13.8 kB for a dry scene of 2 grains; 64 KiB and 1 % cover it.
  const std::uint64_t data = comm.sum(count.bytes());
  const std::uint64_t bytes = data + data / 100 + 65536;
  std::string problem = comm.rank() == 0 ? allocate_room(temporary, bytes, Room::Claim) : "";
  if (!problem.empty()) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
  }
  comm.broadcast(problem);
  if (!problem.empty()) throw AtomicWriteError(path, problem);
  return bytes;
}

// Collective, once the HDF5 file exists: the blocks of its first `bytes` are allocated again,
// the size HDF5 sees staying what it wrote.
void hold_room(const std::string& path, const std::string& temporary, std::uint64_t bytes,
               const parallel::Communicator& comm) {
  std::string problem = comm.rank() == 0 ? allocate_room(temporary, bytes, Room::Hold) : "";
  comm.broadcast(problem);
  if (!problem.empty()) throw AtomicWriteError(path, problem);
}

// Rank 0, after the close: what the hold allocated beyond the file's end is given back (a
// truncation to its own size frees the blocks past it).
void release_unused_room(const std::string& temporary, const parallel::Communicator& comm) {
  if (comm.rank() != 0) return;
  std::error_code error;
  const auto size = fs::file_size(temporary, error);
  if (!error && ::truncate(temporary.c_str(), off_t(size)) != 0) {
    // the file is whole; only its unused tail stays allocated
  }
}

void write_root_attributes(Hdf5File& file, const StateRecord& s, const std::string& kind) {
  // Attributes are collective metadata: every rank must write the same values, so use rank 0's.
  const parallel::Communicator& c = file.comm();
  unsigned long long step = s.step;
  double time_dt[2] = {s.time, s.dt};
  int ranks = s.ranks;
  std::string scene_hash = s.scene_hash, scene_name = s.scene_name;
  c.broadcast(&step, 1);
  c.broadcast(time_dt, 2);
  c.broadcast(&ranks, 1);
  c.broadcast(scene_hash);
  c.broadcast(scene_name);
  double times[2] = {s.time_origin, s.phase_start_time};
  long long counts[6] = {static_cast<long long>(s.step_origin), static_cast<long long>(s.protocol_phase),
                         static_cast<long long>(s.phase_start_step), static_cast<long long>(s.capped_steps),
                         static_cast<long long>(s.displacement_exceeded), static_cast<long long>(s.neighbour_rebuilds)};
  c.broadcast(times, 2);
  c.broadcast(counts, 6);

  file.write_attribute<std::uint64_t>("/", "step", step);
  file.write_attribute<double>("/", "time", time_dt[0]);
  file.write_attribute<double>("/", "dt", time_dt[1]);
  file.write_string_attribute("/", "version", WETCD_VERSION);
  file.write_attribute<std::int32_t>("/", "ranks", ranks);
  file.write_string_attribute("/", "scene_hash", scene_hash);
  file.write_string_attribute("/", "scene_name", scene_name);
  file.write_string_attribute("/", "kind", kind);
  file.write_attribute<double>("/", "time_origin", times[0]);
  file.write_attribute<std::uint64_t>("/", "step_origin", static_cast<std::uint64_t>(counts[0]));
  file.write_attribute<std::uint64_t>("/", "capped_steps", static_cast<std::uint64_t>(counts[3]));
  file.write_attribute<std::uint64_t>("/", "displacement_exceeded", static_cast<std::uint64_t>(counts[4]));
  file.write_attribute<std::uint64_t>("/", "neighbour_rebuilds", static_cast<std::uint64_t>(counts[5]));
  if (counts[1] >= 0) {
    file.write_attribute<std::int32_t>("/", "protocol_phase", static_cast<std::int32_t>(counts[1]));
    file.write_attribute<std::uint64_t>("/", "phase_start_step", static_cast<std::uint64_t>(counts[2]));
    file.write_attribute<double>("/", "phase_start_time", times[1]);
  }
}

// Reads the datasets of one file, checking that each has the shape the layout prescribes.
class StateFileReader {
 public:
  // spread: the tables asked for in blocks are read in blocks over file.comm().
  StateFileReader(const Hdf5File& file, const std::string& label, bool spread)
      : file_(file), label_(label), spread_(spread) {}

  bool spread() const { return spread_; }
  std::uint64_t block_bytes() const { return block_bytes_; }

  [[noreturn]] void fail(const std::string& problem) const {
    throw InputError(label_ + ": " + problem);
  }

  // columns == 0: a 1-D dataset. expected_rows: the row count of the group's first dataset.
  // Returns the row count.
  std::uint64_t check_shape(const std::string& dataset, std::size_t columns,
                            std::optional<std::uint64_t> expected_rows) const {
    if (!file_.exists(dataset)) fail("dataset " + dataset + " is missing");
    const DatasetShape shape = file_.dataset_shape(dataset);
    const int dimensions = columns == 0 ? 1 : 2;
    if (shape.rank != dimensions || (columns > 0 && shape.columns != columns))
      fail("dataset " + dataset + " has shape " + describe(shape) + ", expected " +
           (columns == 0 ? std::string("(rows)")
                         : std::string("(rows, ").append(std::to_string(columns)) + ")"));
    if (expected_rows && shape.rows != *expected_rows)
      fail("dataset " + dataset + " has " + std::to_string(shape.rows) + " rows, expected " +
           std::to_string(*expected_rows));
    return shape.rows;
  }

  template <Hdf5Number T>
  std::vector<T> table(const std::string& dataset, std::size_t columns,
                       std::optional<std::uint64_t> expected_rows,
                       std::uint64_t* rows_out = nullptr) const {
    const std::uint64_t rows = check_shape(dataset, columns, expected_rows);
    if (rows_out) *rows_out = rows;
    return file_.read<T>(dataset);
  }

  // A table of /particles, /contacts, /wall_contacts or /bridges: this rank's block of its rows
  // when spread, else all of them. rows_out gets the dataset's row count either way.
  template <Hdf5Number T>
  std::vector<T> block(const std::string& dataset, std::size_t columns,
                       std::optional<std::uint64_t> expected_rows,
                       std::uint64_t* rows_out = nullptr) {
    const std::uint64_t rows = check_shape(dataset, columns, expected_rows);
    if (rows_out) *rows_out = rows;
    const parallel::Communicator& comm = file_.comm();
    const std::uint64_t before = file_.bytes_read();
    if (!spread_) {
      std::vector<T> values = file_.read<T>(dataset);
      block_bytes_ += file_.bytes_read() - before;
      return values;
    }
    // The shape is metadata, alike on every rank, so all ranks get here together; a transfer
    // may fail on some ranks only (the rows of a damaged region), so they agree on the failure.
    std::vector<T> values;
    std::string problem;
    try {
      values = file_.read<T>(dataset, block_rows(rows, comm.rank(), comm.size()));
    } catch (const Hdf5Error& e) {
      problem = e.detail();
    }
    problem = comm.first_non_empty(problem);
    if (!problem.empty()) throw Hdf5Error(file_.path(), "", problem);
    block_bytes_ += file_.bytes_read() - before;
    return values;
  }

  // A problem found in this rank's rows: every rank fails with the lowest rank's problem, or
  // none does (a collective when spread).
  void agree(const std::string& problem) const {
    const std::string first = spread_ ? file_.comm().first_non_empty(problem) : problem;
    if (!first.empty()) fail(first);
  }

  void require_attribute(const std::string& name) const {
    if (!file_.has_attribute("/", name)) fail("root attribute " + name + " is missing");
  }

 private:
  static std::string describe(const DatasetShape& shape) {
    std::string text = "(";
    text += std::to_string(shape.rows);
    if (shape.rank == 2) text.append(", ").append(std::to_string(shape.columns));
    return text + ")";
  }

  const Hdf5File& file_;
  std::string label_;
  bool spread_ = false;
  std::uint64_t block_bytes_ = 0;
};

StateRecord read_open_file(const Hdf5File& file, std::string& label, bool spread) {
  // The kind names the file in every later message ("checkpoint out/checkpoint_00000100.h5").
  if (file.has_attribute("/", "kind"))
    label = file.read_string_attribute("/", "kind") + " " + file.path();
  StateFileReader reader(file, label, spread);
  if (!file.has_attribute("/", "complete") ||
      file.read_attribute<std::uint32_t>("/", "complete") != kComplete)
    reader.fail(
        "is incomplete (root attribute complete = 1 is missing: the writer did not finish)");
  for (const char* name :
       {"step", "time", "dt", "version", "ranks", "scene_hash", "scene_name", "kind"})
    reader.require_attribute(name);

  StateRecord s;
  s.step = file.read_attribute<std::uint64_t>("/", "step");
  s.time = file.read_attribute<double>("/", "time");
  s.dt = file.read_attribute<double>("/", "dt");
  s.ranks = file.read_attribute<std::int32_t>("/", "ranks");
  s.scene_hash = file.read_string_attribute("/", "scene_hash");
  s.scene_name = file.read_string_attribute("/", "scene_name");
  if (file.has_attribute("/", "time_origin")) s.time_origin = file.read_attribute<double>("/", "time_origin");
  if (file.has_attribute("/", "step_origin")) s.step_origin = file.read_attribute<std::uint64_t>("/", "step_origin");
  if (file.has_attribute("/", "capped_steps")) s.capped_steps = file.read_attribute<std::uint64_t>("/", "capped_steps");
  if (file.has_attribute("/", "displacement_exceeded"))
    s.displacement_exceeded = file.read_attribute<std::uint64_t>("/", "displacement_exceeded");
  if (file.has_attribute("/", "neighbour_rebuilds"))
    s.neighbour_rebuilds = file.read_attribute<std::uint64_t>("/", "neighbour_rebuilds");
  if (file.has_attribute("/", "protocol_phase")) {
    s.protocol_phase = file.read_attribute<std::int32_t>("/", "protocol_phase");
    for (const char* name : {"phase_start_step", "phase_start_time"}) reader.require_attribute(name);
    s.phase_start_step = file.read_attribute<std::uint64_t>("/", "phase_start_step");
    s.phase_start_time = file.read_attribute<double>("/", "phase_start_time");
  }

  std::uint64_t n = 0, m = 0, k = 0, w = 0;
  s.id = reader.block<std::uint64_t>("/particles/id", 0, std::nullopt, &n);
  s.position = reader.block<double>("/particles/position", 3, n);
  s.velocity = reader.block<double>("/particles/velocity", 3, n);
  s.angular_velocity = reader.block<double>("/particles/angular_velocity", 3, n);
  s.radius = reader.block<double>("/particles/radius", 0, n);
  if (file.exists("/particles/glued_wall"))
    s.glued_wall = reader.block<std::int32_t>("/particles/glued_wall", 0, n);
  const bool film = file.exists("/particles/film_volume");
  if (film) s.film_volume = reader.block<double>("/particles/film_volume", 0, n);

  s.contact_ids = reader.block<std::uint64_t>("/contacts/ids", 2, std::nullopt, &m);
  s.contact_impulse = reader.block<double>("/contacts/impulse", 3, m);
  if (film && n > 0) {  // (the row count, not this rank's block: alike on every rank)
    std::uint64_t b = 0;
    s.bridge_ids = reader.block<std::uint64_t>("/bridges/ids", 2, std::nullopt, &b);
    s.bridge_volume = reader.block<double>("/bridges/volume", 0, b);
    s.bridge_pressure = reader.block<double>("/bridges/pressure", 0, b);
    s.bridge_force = reader.block<double>("/bridges/force", 0, b);
    if (file.exists("/bridges/alive")) {
      s.bridge_alive = reader.block<std::uint32_t>("/bridges/alive", 0, b);
      s.bridge_cluster = reader.block<std::int32_t>("/bridges/cluster", 0, b);
    }
  }

  if (file.exists("/clusters/volume")) {
    std::uint64_t nk = 0, nf = 0, nc = 0, one = 0;
    s.has_clusters = true;
    s.cluster_volume = reader.table<double>("/clusters/volume", 0, std::nullopt, &nk);
    s.cluster_pressure = reader.table<double>("/clusters/pressure", 0, nk);
    s.cluster_radius = reader.table<double>("/clusters/radius", 0, nk);
    s.cluster_trapped_gas = reader.table<double>("/clusters/trapped_gas", 0, nk);
    s.cluster_morphology = reader.table<std::uint32_t>("/clusters/morphology", 0, nk);
    s.cluster_pores = reader.table<std::uint32_t>("/clusters/pores", 0, nk);
    s.cluster_throats = reader.table<std::uint32_t>("/clusters/throats", 0, nk);
    s.cluster_menisci = reader.table<std::uint32_t>("/clusters/menisci", 0, nk);
    s.cluster_bridges = reader.table<std::uint32_t>("/clusters/bridges", 0, nk);
    s.cluster_of_face = reader.table<std::int32_t>("/clusters/face_cluster", 0, std::nullopt, &nf);
    s.cluster_of_cell = reader.table<std::int32_t>("/clusters/cell_cluster", 0, std::nullopt, &nc);
    s.cluster_cell_gas = reader.table<double>("/clusters/cell_gas", 0, nc);
    s.cluster_source_volume = reader.table<double>("/clusters/source_volume", 0, std::nullopt, &one);
    if (one != 1) reader.fail("dataset /clusters/source_volume must hold one value");
  }

  if (file.exists("/pores/cell_state")) {
    // The restart rebuilds the network from the grains; only the liquid state is read back.
    std::uint64_t c = 0, one = 0;
    s.has_pores = true;
    s.pore_cell_state = reader.table<std::uint32_t>("/pores/cell_state", 0, std::nullopt, &c);
    s.pore_cell_content = reader.table<double>("/pores/cell_content", 0, c);
    s.pore_cell_pressure = reader.table<double>("/pores/cell_pressure", 0, c);
    s.pore_cell_vertex = reader.table<std::uint32_t>("/pores/cell_vertex", 4, c);
    s.pore_vertex_grain = reader.table<std::uint64_t>("/pores/vertex_grain", 0, std::nullopt);
    s.pore_reservoir_inflow = reader.table<double>("/pores/reservoir_inflow", 0, std::nullopt, &one);
    if (one != 1) reader.fail("dataset /pores/reservoir_inflow must hold one value");
  }

  s.wall_contact_particle =
      reader.block<std::uint64_t>("/wall_contacts/particle", 0, std::nullopt, &k);
  s.wall_contact_wall = reader.block<std::uint32_t>("/wall_contacts/wall", 0, k);
  s.wall_contact_impulse = reader.block<double>("/wall_contacts/impulse", 3, k);

  reader.check_shape("/walls/name", 0, std::nullopt);
  s.wall_name = file.read_strings("/walls/name");
  w = s.wall_name.size();
  s.wall_position = reader.table<double>("/walls/position", 3, w);
  s.wall_velocity = reader.table<double>("/walls/velocity", 3, w);
  s.wall_force = reader.table<double>("/walls/force", 3, w);
  if (file.exists("/walls/initial_position"))
    s.wall_initial_position = reader.table<double>("/walls/initial_position", 3, w);

  if (file.exists("/decomposition/bin_owner")) s.bin_owner = file.read<std::int32_t>("/decomposition/bin_owner");

  std::string problem;
  for (std::int32_t wall : s.glued_wall)
    if (problem.empty() && (wall < -1 || wall >= std::int32_t(w)))
      problem = "dataset /particles/glued_wall holds " + std::to_string(wall) +
                ", expected -1 or a row of /walls (" + std::to_string(w) + " rows)";
  for (std::uint32_t wall : s.wall_contact_wall)
    if (problem.empty() && wall >= w)
      problem = "dataset /wall_contacts/wall refers to wall " + std::to_string(wall) + ", but /walls has " +
                std::to_string(w) + " rows";
  reader.agree(problem);
  s.spread = spread;
  s.block_bytes_read = reader.block_bytes();
  s.bytes_read = file.bytes_read();
  return s;
}

}  // namespace

void write_state_file(const std::string& path, const StateRecord& s,
                      const parallel::Communicator& comm, bool checkpoint) {
  const std::string kind = checkpoint ? "checkpoint" : "snapshot";
  const int rank = comm.rank();

  // Refuse on every rank together, or the others would wait forever in the collective writes.
  const bool has_film = comm.any(!s.film_volume.empty());
  const bool has_glue = comm.any(!s.glued_wall.empty());
  const std::string problem = layout_problem(s, has_film, has_glue);
  const bool all_fine = comm.all(problem.empty());
  if (!all_fine)
    throw std::invalid_argument(
        kind + " " + path + ": " +
        (problem.empty() ? "another rank passed an inconsistent record"
                         : "rank " + std::to_string(rank) + ": " + problem));

  // Only once every rank has closed its view of the file may it appear under its final name.
  try {
    const std::uint64_t room = reserve_room(path, temporary_path(path), s, has_film, has_glue, comm);
    replace_atomically(path, comm, [&](const std::string& temporary) {
      Hdf5File file(temporary, comm, Hdf5File::Mode::CreateTruncate);
      hold_room(path, temporary, room, comm);
      write_root_attributes(file, s, kind);
      DatasetWriter writer(&file, comm);
      write_datasets(writer, s, has_film, has_glue);
      // Last, so that a reader finding it knows every dataset before it was written.
      file.write_attribute<std::uint32_t>("/", "complete", kComplete);
      file.close();
      release_unused_room(temporary, comm);
    });
  } catch (const Hdf5Error& e) {
    throw RuntimeFailure("cannot write " + kind + " " + path + ": " + e.what());
  } catch (const AtomicWriteError& e) {
    throw RuntimeFailure("cannot write " + kind + " " + path + ": " + e.detail());
  }
}

std::uint64_t state_file_data_bytes(const StateRecord& s, const parallel::Communicator& comm) {
  DatasetWriter count(nullptr, comm);
  write_datasets(count, s, comm.any(!s.film_volume.empty()), comm.any(!s.glued_wall.empty()));
  return comm.sum(count.bytes());
}

StateRecord read_state_file(const std::string& path, const parallel::Communicator& comm, StateRows rows) {
  std::string label = "state file " + path;

  // A temporary was never renamed: its writer did not finish (the run was killed, at the latest
  // between closing it and the rename), and nothing made it durable. Even where its content looks
  // whole it is not a checkpoint.
  const std::string tmp = temporary_path("");
  if (path.size() >= tmp.size() && path.compare(path.size() - tmp.size(), tmp.size(), tmp) == 0)
    throw InputError(label + ": is the temporary of a write that did not finish (a killed run leaves it " +
                     "behind), not a checkpoint; restart from a file without " + tmp);

  // Rank 0 looks at the file first so that the common mistakes get a plain message, and tells
  // the others so that all ranks fail (or go on) together.
  enum Verdict : int { kFine, kMissing, kNotRegular, kNotHdf5 };
  int verdict = kFine;
  if (comm.rank() == 0) {
    std::error_code error;
    const fs::file_status status = fs::status(path, error);
    if (!fs::exists(status)) {
      verdict = kMissing;
    } else if (!fs::is_regular_file(status)) {
      verdict = kNotRegular;
    } else {
      H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
      if (H5Fis_hdf5(path.c_str()) <= 0) verdict = kNotHdf5;
      H5Eclear2(H5E_DEFAULT);
    }
  }
  comm.broadcast(&verdict, 1);
  switch (verdict) {
    case kMissing: throw InputError(label + ": no such file");
    case kNotRegular: throw InputError(label + ": is not a regular file");
    case kNotHdf5: throw InputError(label + ": is not an HDF5 file");
    default: break;
  }

  try {
    Hdf5File file(path, comm, Hdf5File::Mode::ReadOnly);
    StateRecord s = read_open_file(file, label, rows == StateRows::Blocks);
    file.close();
    return s;
  } catch (const Hdf5Error& e) {
    // e.g. "truncated file: eof = ..." when a copy was cut short
    throw InputError(label + ": " + e.detail());
  }
}

}  // namespace wetcd::io
