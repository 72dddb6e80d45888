// Tests of the io module: HDF5 state files, the XDMF index, the CSV series and profile.json.
// They run alone or under mpirun; state files are then written with rows spread over ranks.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <mpi.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "wetcd/core/errors.hpp"
#include "wetcd/io/hdf5_handle.hpp"
#include "wetcd/io/profile_json.hpp"
#include "wetcd/io/series_writer.hpp"
#include "wetcd/io/state_file.hpp"
#include "wetcd/io/xdmf.hpp"
#include "wetcd/parallel/communicator.hpp"

namespace fs = std::filesystem;
using namespace wetcd::io;

namespace {

int world_rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

int world_size() {
  int s = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &s);
  return s;
}

wetcd::parallel::Communicator world() { return wetcd::parallel::Communicator(MPI_COMM_WORLD); }

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t count_of(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t at = text.find(needle); at != std::string::npos;
       at = text.find(needle, at + needle.size()))
    ++n;
  return n;
}

template <class T>
bool bitwise_equal(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Any 64-bit pattern: NaNs with payloads, infinities, denormals, both zeros.
std::vector<double> random_bits(std::mt19937_64& rng, std::size_t n) {
  std::vector<double> v(n);
  for (double& x : v) x = std::bit_cast<double>(rng());
  static const double specials[] = {std::numeric_limits<double>::denorm_min(),
                                    -std::numeric_limits<double>::denorm_min(),
                                    std::numeric_limits<double>::min() / 3,
                                    -0.0,
                                    0.0,
                                    std::numeric_limits<double>::infinity(),
                                    std::numeric_limits<double>::max()};
  for (std::size_t i = 0; i < n && i < std::size(specials); ++i) v[i * 3 % n] = specials[i];
  return v;
}

// A record with n particles, m contacts, k wall contacts and w walls, ids ascending.
StateRecord make_record(std::size_t n, std::size_t m, std::size_t k, std::size_t w, bool film,
                        std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  StateRecord s;
  s.step = 0xFFFFFFFFFFFFull + seed;
  s.time = std::numeric_limits<double>::denorm_min() * 7;
  s.dt = 1.0 / 3.0;
  s.ranks = world_size();
  s.scene_hash = "0123456789abcdef";
  s.scene_name = "round trip \"scene\"";
  for (std::size_t i = 0; i < n; ++i) s.id.push_back(i == n - 1 ? ~0ull : 3 * i + 1);
  s.position = random_bits(rng, 3 * n);
  s.velocity = random_bits(rng, 3 * n);
  s.angular_velocity = random_bits(rng, 3 * n);
  s.radius = random_bits(rng, n);
  if (film) s.film_volume = random_bits(rng, n);
  for (std::size_t c = 0; c < m; ++c) {
    s.contact_ids.push_back(c);
    s.contact_ids.push_back(c + 1);
  }
  s.contact_impulse = random_bits(rng, 3 * m);
  for (std::size_t c = 0; c < k; ++c) {
    s.wall_contact_particle.push_back(rng());
    s.wall_contact_wall.push_back(static_cast<std::uint32_t>(c % std::max<std::size_t>(w, 1)));
  }
  s.wall_contact_impulse = random_bits(rng, 3 * k);
  // names of different lengths, the empty one included (fixed-width strings pad them)
  for (std::size_t i = 0; i < w; ++i)
    s.wall_name.push_back(i == 0 ? "" : "wall_" + std::to_string(i) + std::string(i, 'x'));
  s.wall_position = random_bits(rng, 3 * w);
  s.wall_velocity = random_bits(rng, 3 * w);
  s.wall_force = random_bits(rng, 3 * w);
  return s;
}

// Rank r's contiguous share of rows [0, rows) (rank order = global order).
std::pair<std::size_t, std::size_t> share(std::size_t rows) {
  const std::size_t ranks = world_size(), r = world_rank();
  const std::size_t base = rows / ranks, extra = rows % ranks;
  const std::size_t begin = r * base + std::min(r, extra);
  return {begin, begin + base + (r < extra ? 1 : 0)};
}

template <class T>
std::vector<T> rows_of(const std::vector<T>& all, std::size_t columns, std::size_t total_rows) {
  auto [begin, end] = share(total_rows);
  return std::vector<T>(all.begin() + begin * columns, all.begin() + end * columns);
}

// What this rank passes to write_state_file when the record is spread over all ranks.
StateRecord local_part(const StateRecord& s) {
  StateRecord p = s;
  const std::size_t n = s.id.size(), m = s.contact_ids.size() / 2,
                    k = s.wall_contact_particle.size(), w = s.wall_name.size();
  p.id = rows_of(s.id, 1, n);
  p.position = rows_of(s.position, 3, n);
  p.velocity = rows_of(s.velocity, 3, n);
  p.angular_velocity = rows_of(s.angular_velocity, 3, n);
  p.radius = rows_of(s.radius, 1, n);
  if (!s.film_volume.empty()) p.film_volume = rows_of(s.film_volume, 1, n);
  p.contact_ids = rows_of(s.contact_ids, 2, m);
  p.contact_impulse = rows_of(s.contact_impulse, 3, m);
  p.wall_contact_particle = rows_of(s.wall_contact_particle, 1, k);
  p.wall_contact_wall = rows_of(s.wall_contact_wall, 1, k);
  p.wall_contact_impulse = rows_of(s.wall_contact_impulse, 3, k);
  p.wall_name = rows_of(s.wall_name, 1, w);
  p.wall_position = rows_of(s.wall_position, 3, w);
  p.wall_velocity = rows_of(s.wall_velocity, 3, w);
  p.wall_force = rows_of(s.wall_force, 3, w);
  return p;
}

void expect_same_record(const StateRecord& a, const StateRecord& b) {
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.time), std::bit_cast<std::uint64_t>(b.time));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.dt), std::bit_cast<std::uint64_t>(b.dt));
  EXPECT_EQ(a.ranks, b.ranks);
  EXPECT_EQ(a.scene_hash, b.scene_hash);
  EXPECT_EQ(a.scene_name, b.scene_name);
  EXPECT_TRUE(bitwise_equal(a.id, b.id));
  EXPECT_TRUE(bitwise_equal(a.position, b.position));
  EXPECT_TRUE(bitwise_equal(a.velocity, b.velocity));
  EXPECT_TRUE(bitwise_equal(a.angular_velocity, b.angular_velocity));
  EXPECT_TRUE(bitwise_equal(a.radius, b.radius));
  EXPECT_TRUE(bitwise_equal(a.film_volume, b.film_volume));
  EXPECT_TRUE(bitwise_equal(a.contact_ids, b.contact_ids));
  EXPECT_TRUE(bitwise_equal(a.contact_impulse, b.contact_impulse));
  EXPECT_TRUE(bitwise_equal(a.wall_contact_particle, b.wall_contact_particle));
  EXPECT_TRUE(bitwise_equal(a.wall_contact_wall, b.wall_contact_wall));
  EXPECT_TRUE(bitwise_equal(a.wall_contact_impulse, b.wall_contact_impulse));
  EXPECT_EQ(a.wall_name, b.wall_name);
  EXPECT_TRUE(bitwise_equal(a.wall_position, b.wall_position));
  EXPECT_TRUE(bitwise_equal(a.wall_velocity, b.wall_velocity));
  EXPECT_TRUE(bitwise_equal(a.wall_force, b.wall_force));
}

// The message of the InputError that reading path throws ("" when it does not throw).
std::string read_error(const std::string& path, StateRows rows = StateRows::Whole) {
  try {
    read_state_file(path, world(), rows);
  } catch (const wetcd::InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "reading " << path << " did not throw InputError";
  return "";
}

// Alters a finished file with the serial HDF5 API on rank 0, the way a damaged copy would be.
void edit_on_rank0(const std::string& path, const std::function<void(hid_t)>& edit) {
  if (world_rank() == 0) {
    hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    edit(file);
    ASSERT_GE(H5Fclose(file), 0);
  }
  MPI_Barrier(MPI_COMM_WORLD);
}

// A directory shared by all ranks, removed after the test.
class IoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    long pid = getpid();
    MPI_Bcast(&pid, 1, MPI_LONG, 0, MPI_COMM_WORLD);
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("wetcd_io_" + std::to_string(pid) + "_" + info->name());
    if (world_rank() == 0) fs::create_directories(dir_);
    MPI_Barrier(MPI_COMM_WORLD);
  }
  void TearDown() override {
    MPI_Barrier(MPI_COMM_WORLD);
    if (world_rank() == 0) fs::remove_all(dir_);
  }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  // A path private to this rank, for the writers that are not collective.
  std::string own_file(const std::string& name) const {
    return file("rank" + std::to_string(world_rank()) + "_" + name);
  }

  fs::path dir_;
};

// ---- state files ----------------------------------------------------------------------------

TEST_F(IoTest, StateFileRoundTripIsBitwise) {
  const StateRecord all = make_record(100, 0, 7, 3, true, 1);
  const std::string path = file("checkpoint_00000100.h5");
  write_state_file(path, local_part(all), world(), true);
  EXPECT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  expect_same_record(read_state_file(path, world()), all);

  Hdf5File h5(path, world(), Hdf5File::Mode::ReadOnly);
  EXPECT_EQ(h5.read_string_attribute("/", "kind"), "checkpoint");
  EXPECT_EQ(h5.read_string_attribute("/", "version"), WETCD_VERSION);
  EXPECT_EQ(h5.read_attribute<std::uint32_t>("/", "complete"), 1u);
  EXPECT_EQ(h5.dataset_shape("/contacts/ids").rows, 0u);
  EXPECT_EQ(h5.dataset_shape("/contacts/ids").columns, 2u);
  EXPECT_EQ(h5.dataset_shape("/particles/position").columns, 3u);
  h5.close();
}

// Read in blocks (issue 19), rank r of P holds rows [n r / P, n (r + 1) / P) of each table of
// /particles, /contacts and /wall_contacts, bitwise those of the record written, and every wall;
// its bytes of those tables are its rows times a row's bytes (particle: id 8, three vectors 72,
// radius 8, film 8; contact: ids 16, impulse 24; wall contact: id 8, wall 4, impulse 24), and
// the ranks' bytes add up to the tables' sizes, which a whole read reads on every rank.
TEST_F(IoTest, BlocksHoldEachRanksRowsOfTheFile) {
  const std::size_t n = 101, m = 13, k = 7;
  const StateRecord all = make_record(n, m, k, 3, true, 2);
  const std::string path = file("checkpoint_00000100.h5");
  write_state_file(path, local_part(all), world(), true);
  const StateRecord whole = read_state_file(path, world());
  const StateRecord mine = read_state_file(path, world(), StateRows::Blocks);
  EXPECT_FALSE(whole.spread);
  EXPECT_TRUE(mine.spread);
  const std::size_t P = world_size(), r = world_rank();
  auto rows = [&](std::size_t total) { return total * (r + 1) / P - total * r / P; };
  auto block = [&](const auto& v, std::size_t total, std::size_t columns) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    return std::vector<T>(v.begin() + total * r / P * columns, v.begin() + total * (r + 1) / P * columns);
  };
  EXPECT_TRUE(bitwise_equal(mine.id, block(all.id, n, 1)));
  EXPECT_TRUE(bitwise_equal(mine.position, block(all.position, n, 3)));
  EXPECT_TRUE(bitwise_equal(mine.velocity, block(all.velocity, n, 3)));
  EXPECT_TRUE(bitwise_equal(mine.angular_velocity, block(all.angular_velocity, n, 3)));
  EXPECT_TRUE(bitwise_equal(mine.radius, block(all.radius, n, 1)));
  EXPECT_TRUE(bitwise_equal(mine.film_volume, block(all.film_volume, n, 1)));
  EXPECT_TRUE(bitwise_equal(mine.contact_ids, block(all.contact_ids, m, 2)));
  EXPECT_TRUE(bitwise_equal(mine.contact_impulse, block(all.contact_impulse, m, 3)));
  EXPECT_TRUE(bitwise_equal(mine.wall_contact_particle, block(all.wall_contact_particle, k, 1)));
  EXPECT_TRUE(bitwise_equal(mine.wall_contact_wall, block(all.wall_contact_wall, k, 1)));
  EXPECT_TRUE(bitwise_equal(mine.wall_contact_impulse, block(all.wall_contact_impulse, k, 3)));
  EXPECT_EQ(mine.wall_name, all.wall_name);
  EXPECT_TRUE(bitwise_equal(mine.wall_position, all.wall_position));
  EXPECT_EQ(mine.step, all.step);
  EXPECT_EQ(mine.block_bytes_read, rows(n) * 96 + rows(m) * 40 + rows(k) * 36);
  EXPECT_EQ(whole.block_bytes_read, n * 96 + m * 40 + k * 36);
  std::uint64_t sum = mine.block_bytes_read;
  MPI_Allreduce(MPI_IN_PLACE, &sum, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
  EXPECT_EQ(sum, whole.block_bytes_read);
  // the rest (walls: names, three vectors) is read whole by both
  EXPECT_EQ(mine.bytes_read - mine.block_bytes_read, whole.bytes_read - whole.block_bytes_read);
}

// The room a state file checks for before it is written comes from the same list of datasets as
// the file (state_file_data_bytes): here it must equal what HDF5 itself stored for the datasets
// of a record with every group (particles with film and glue, contacts, bridges with clusters,
// clusters, pores, wall contacts, walls), all rows on rank 0.
TEST_F(IoTest, DataBytesEqualTheStorageOfEveryDataset) {
  StateRecord s;
  s.ranks = world_size();
  if (world_rank() == 0) {
    s = make_record(37, 11, 5, 3, true, 9);
    std::mt19937_64 rng(4);
    s.glued_wall.assign(37, -1);
    const std::size_t b = 13, nk = 4, nf = 29, nc = 17, nv = 23;
    for (std::size_t i = 0; i < b; ++i) s.bridge_ids.insert(s.bridge_ids.end(), {i, i + 1});
    s.bridge_volume = random_bits(rng, b);
    s.bridge_pressure = random_bits(rng, b);
    s.bridge_force = random_bits(rng, b);
    s.bridge_alive.assign(b, 1);
    s.bridge_cluster.assign(b, -1);
    s.has_clusters = true;
    for (auto* v : {&s.cluster_volume, &s.cluster_pressure, &s.cluster_radius, &s.cluster_trapped_gas})
      *v = random_bits(rng, nk);
    for (auto* v : {&s.cluster_morphology, &s.cluster_pores, &s.cluster_throats, &s.cluster_menisci,
                    &s.cluster_bridges})
      v->assign(nk, 2);
    s.cluster_of_face.assign(nf, 1);
    s.cluster_of_cell.assign(nc, 0);
    s.cluster_cell_gas = random_bits(rng, nc);
    s.cluster_source_volume = {0.5};
    s.has_pores = true;
    s.pore_vertex_position = random_bits(rng, 3 * nv);
    s.pore_vertex_grain.assign(nv, 3);
    s.pore_cell_vertex.assign(4 * nc, 1);
    for (auto* v : {&s.pore_cell_volume, &s.pore_cell_saturation, &s.pore_cell_content, &s.pore_cell_pressure,
                    &s.pore_cell_cluster_volume})
      *v = random_bits(rng, nc);
    s.pore_cell_state.assign(nc, 1);
    s.pore_cell_centre = random_bits(rng, 3 * nc);
    s.pore_face_cells.assign(2 * nf, 0);
    for (auto* v : {&s.pore_face_area, &s.pore_face_r_eff, &s.pore_face_conductance, &s.pore_face_meniscus_radius})
      *v = random_bits(rng, nf);
    s.pore_reservoir_inflow = {0.25};
    s.wall_initial_position = random_bits(rng, 9);
    s.bin_owner.assign(8, 0);
  } else {
    s.has_clusters = s.has_pores = true;  // the other ranks hold no rows
  }
  const std::string path = file("checkpoint_00000001.h5");
  write_state_file(path, s, world(), true);
  const std::uint64_t counted = state_file_data_bytes(s, world());

  std::uint64_t stored = 0, datasets = 0;
  const hid_t h5 = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(h5, 0);
  struct Sum {
    std::uint64_t* bytes;
    std::uint64_t* count;
  } sum{&stored, &datasets};
  H5Ovisit(h5, H5_INDEX_NAME, H5_ITER_NATIVE,
           [](hid_t object, const char* name, const H5O_info_t* info, void* data) -> herr_t {
             if (info->type != H5O_TYPE_DATASET) return 0;
             const hid_t set = H5Dopen2(object, name, H5P_DEFAULT);
             auto* sum = static_cast<Sum*>(data);
             *sum->bytes += H5Dget_storage_size(set);
             ++*sum->count;
             H5Dclose(set);
             return 0;
           },
           &sum);
  H5Fclose(h5);
  // 7 particles, 2 contacts, 6 bridges, 13 clusters, 16 pores, 3 wall contacts, 5 walls, 1 decomposition
  EXPECT_EQ(datasets, 53u);
  EXPECT_EQ(counted, stored);
}

TEST_F(IoTest, DrySnapshotWithContactsRoundTrips) {
  const StateRecord all = make_record(13, 20, 0, 0, false, 2);
  const std::string path = file("snap_00000007.h5");
  write_state_file(path, local_part(all), world(), false);
  const StateRecord back = read_state_file(path, world());
  expect_same_record(back, all);
  EXPECT_TRUE(back.film_volume.empty());
  Hdf5File h5(path, world(), Hdf5File::Mode::ReadOnly);
  EXPECT_FALSE(h5.exists("/particles/film_volume"));
  EXPECT_EQ(h5.read_string_attribute("/", "kind"), "snapshot");
}

TEST_F(IoTest, EmptyStateRoundTrips) {
  const StateRecord all = make_record(0, 0, 0, 0, false, 3);
  const std::string path = file("empty.h5");
  write_state_file(path, all, world(), true);
  expect_same_record(read_state_file(path, world()), all);
}

TEST_F(IoTest, RewritingReplacesTheFile) {
  const std::string path = file("checkpoint.h5");
  write_state_file(path, local_part(make_record(10, 2, 1, 1, false, 4)), world(), true);
  const StateRecord second = make_record(5, 1, 0, 2, true, 5);
  write_state_file(path, local_part(second), world(), true);
  expect_same_record(read_state_file(path, world()), second);
}

TEST_F(IoTest, InconsistentRecordIsRefusedBeforeWriting) {
  StateRecord s = make_record(4, 0, 0, 0, false, 6);
  s.velocity.pop_back();
  const std::string path = file("bad.h5");
  EXPECT_THROW(write_state_file(path, s, world(), true), std::invalid_argument);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST_F(IoTest, TruncatedFileIsRefused) {
  const std::string path = file("checkpoint_00000100.h5");
  write_state_file(path, local_part(make_record(200, 50, 5, 2, true, 7)), world(), true);
  if (world_rank() == 0) fs::resize_file(path, fs::file_size(path) / 2);
  MPI_Barrier(MPI_COMM_WORLD);
  const std::string message = read_error(path);
  EXPECT_NE(message.find(path), std::string::npos) << message;
}

TEST_F(IoTest, FileWithoutCompleteIsRefused) {
  const std::string path = file("checkpoint_00000001.h5");
  write_state_file(path, local_part(make_record(10, 1, 1, 1, false, 8)), world(), true);
  edit_on_rank0(path, [](hid_t f) { ASSERT_GE(H5Adelete(f, "complete"), 0); });
  const std::string message = read_error(path);
  EXPECT_NE(message.find("checkpoint " + path), std::string::npos) << message;
  EXPECT_NE(message.find("complete"), std::string::npos) << message;
}

TEST_F(IoTest, MissingFileIsRefused) {
  const std::string path = file("nowhere.h5");
  const std::string message = read_error(path);
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("no such file"), std::string::npos) << message;
}

TEST_F(IoTest, NonHdf5FileIsRefused) {
  const std::string path = file("text.h5");
  if (world_rank() == 0) std::ofstream(path) << "step,time\n0,0\n";
  MPI_Barrier(MPI_COMM_WORLD);
  const std::string message = read_error(path);
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("not an HDF5 file"), std::string::npos) << message;
}

TEST_F(IoTest, RowCountMismatchIsRefused) {
  const std::string path = file("checkpoint_00000100.h5");
  write_state_file(path, local_part(make_record(100, 0, 0, 0, false, 9)), world(), true);
  edit_on_rank0(path, [](hid_t f) {
    ASSERT_GE(H5Ldelete(f, "/particles/velocity", H5P_DEFAULT), 0);
    hsize_t dims[2] = {99, 3};
    hid_t space = H5Screate_simple(2, dims, nullptr);
    hid_t set = H5Dcreate2(f, "/particles/velocity", H5T_IEEE_F64LE, space, H5P_DEFAULT,
                           H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(set, 0);
    H5Dclose(set);
    H5Sclose(space);
  });
  for (const StateRows rows : {StateRows::Whole, StateRows::Blocks}) {
    const std::string message = read_error(path, rows);
    EXPECT_NE(message.find("checkpoint " + path +
                           ": dataset /particles/velocity has 99 rows, expected 100"),
              std::string::npos)
        << message;
  }
}

TEST_F(IoTest, MissingDatasetIsRefused) {
  const std::string path = file("snap_00000003.h5");
  write_state_file(path, local_part(make_record(10, 3, 0, 0, false, 10)), world(), false);
  edit_on_rank0(path,
                [](hid_t f) { ASSERT_GE(H5Ldelete(f, "/contacts/impulse", H5P_DEFAULT), 0); });
  const std::string message = read_error(path);
  EXPECT_NE(message.find("snapshot " + path + ": dataset /contacts/impulse is missing"),
            std::string::npos)
      << message;
}

TEST_F(IoTest, WrongColumnCountIsRefused) {
  const std::string path = file("snap.h5");
  write_state_file(path, local_part(make_record(4, 0, 0, 0, false, 11)), world(), false);
  edit_on_rank0(path, [](hid_t f) {
    ASSERT_GE(H5Ldelete(f, "/particles/radius", H5P_DEFAULT), 0);
    hsize_t dims[2] = {4, 2};
    hid_t space = H5Screate_simple(2, dims, nullptr);
    hid_t set = H5Dcreate2(f, "/particles/radius", H5T_IEEE_F64LE, space, H5P_DEFAULT,
                           H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(set, 0);
    H5Dclose(set);
    H5Sclose(space);
  });
  const std::string message = read_error(path);
  EXPECT_NE(message.find("dataset /particles/radius has shape (4, 2)"), std::string::npos)
      << message;
}

// ---- the HDF5 layer ---------------------------------------------------------------------------

TEST_F(IoTest, Hdf5ErrorNamesFileAndDataset) {
  const std::string path = file("plain.h5");
  Hdf5File h5(path, world(), Hdf5File::Mode::CreateTruncate);
  const std::vector<double> mine(world_rank() == 0 ? 6 : 0, 1.5);
  h5.write_2d<double>("/table", mine, 3, distribute_rows(world(), mine.size() / 3));
  try {
    h5.read<double>("/no_such_dataset");
    ADD_FAILURE() << "no exception";
  } catch (const Hdf5Error& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.object(), "/no_such_dataset");
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
  EXPECT_THROW(h5.read<std::uint64_t>("/table"), Hdf5Error);  // floats are not integers
  EXPECT_EQ(h5.read<double>("/table"), std::vector<double>(6, 1.5));
  h5.close();
}

TEST_F(IoTest, VariableLengthStringsAreRead) {
  const std::string path = file("strings.h5");
  const std::vector<std::string> names = {"left", "", "a longer wall name"};
  if (world_rank() == 0) {
    hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    H5Tset_cset(type, H5T_CSET_UTF8);
    hsize_t rows = names.size();
    hid_t space = H5Screate_simple(1, &rows, nullptr);
    hid_t set = H5Dcreate2(f, "/names", type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    std::vector<const char*> pointers;
    for (const auto& n : names) pointers.push_back(n.c_str());
    H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, pointers.data());
    hid_t scalar = H5Screate(H5S_SCALAR);
    hid_t attribute = H5Acreate2(f, "label", type, scalar, H5P_DEFAULT, H5P_DEFAULT);
    const char* label = "variable";
    H5Awrite(attribute, type, &label);
    H5Aclose(attribute);
    H5Sclose(scalar);
    H5Dclose(set);
    H5Sclose(space);
    H5Tclose(type);
    H5Fclose(f);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  Hdf5File h5(path, world(), Hdf5File::Mode::ReadOnly);
  EXPECT_EQ(h5.read_strings("/names"), names);
  EXPECT_EQ(h5.read_string_attribute("/", "label"), "variable");
}

// ---- XDMF -----------------------------------------------------------------------------------

// Checks that every element opened is closed in order; returns the element count (0 if broken).
std::size_t balanced_elements(const std::string& xml) {
  std::vector<std::string> open;
  std::size_t elements = 0;
  for (std::size_t at = xml.find('<'); at != std::string::npos; at = xml.find('<', at + 1)) {
    const std::size_t end = xml.find('>', at);
    if (end == std::string::npos) return 0;
    const std::string tag = xml.substr(at + 1, end - at - 1);
    if (tag.empty() || tag[0] == '?' || tag[0] == '!') continue;
    if (tag[0] == '/') {
      if (open.empty() || open.back() != tag.substr(1)) return 0;
      open.pop_back();
      continue;
    }
    ++elements;
    const std::string name = tag.substr(0, tag.find_first_of(" \t\n/"));
    if (tag.back() != '/') open.push_back(name);
  }
  return open.empty() ? elements : 0;
}

TEST_F(IoTest, XdmfListsOneGridPerSnapshot) {
  const std::string path = own_file("snapshots.xdmf");
  const std::vector<XdmfEntry> entries = {
      {"snap_00000000.h5", 0.0, 100}, {"snap_00000010.h5", 0.1, 100}, {"a&b.h5", 1.0 / 3.0, 7}};
  write_xdmf_series(path, entries);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  const std::string xml = read_text(path);
  EXPECT_EQ(count_of(xml, "<Grid "), entries.size() + 1);  // + the temporal collection
  EXPECT_EQ(count_of(xml, "</Grid>"), entries.size() + 1);
  EXPECT_EQ(count_of(xml, "CollectionType=\"Temporal\""), 1u);
  EXPECT_EQ(count_of(xml, "TopologyType=\"Polyvertex\""), entries.size());
  EXPECT_EQ(count_of(xml, "<DataItem "), 5 * entries.size());
  EXPECT_EQ(count_of(xml, "</DataItem>"), 5 * entries.size());
  EXPECT_EQ(count_of(xml, "<Attribute "), 4 * entries.size());
  EXPECT_NE(xml.find("snap_00000010.h5:/particles/position"), std::string::npos);
  EXPECT_NE(xml.find("Dimensions=\"100 3\""), std::string::npos);
  EXPECT_NE(xml.find("<Time Value=\"0.33333333333333331\"/>"), std::string::npos);
  EXPECT_NE(xml.find("a&amp;b.h5:/particles/radius"), std::string::npos);
  EXPECT_EQ(xml.find("a&b"), std::string::npos);
  EXPECT_GT(balanced_elements(xml), 0u) << xml;

  write_xdmf_series(path, {});  // an empty series is still a valid document
  EXPECT_EQ(count_of(read_text(path), "<Grid "), 1u);
  EXPECT_GT(balanced_elements(read_text(path)), 0u);
}

// ---- series.csv -----------------------------------------------------------------------------

std::vector<std::vector<std::string>> csv_rows(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(read_text(path));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::istringstream cells_in(line);
    for (std::string cell; std::getline(cells_in, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

TEST_F(IoTest, SeriesValuesRoundTripBitwise) {
  const std::string path = own_file("series.csv");
  const std::vector<std::string> columns = {"step", "time", "residual", "wall.top.force"};
  std::mt19937_64 rng(12);
  std::vector<std::vector<double>> written;
  const double specials[] = {-0.0, 0.0, std::numeric_limits<double>::denorm_min(),
                             -std::numeric_limits<double>::infinity(), 0x1p53 - 1, 0x1p53,
                             -3.0, 1e300, 0.1, std::numeric_limits<double>::max()};
  {
    SeriesWriter series(path, columns);
    for (std::uint64_t step = 0; step < 60; ++step) {
      double x = std::bit_cast<double>(rng());
      while (std::isnan(x)) x = std::bit_cast<double>(rng());  // NaN payloads do not print
      const double special = specials[step % std::size(specials)];
      written.push_back({static_cast<double>(step * 1000), x, special, -x / 7});
      series.append(written.back());
    }
    EXPECT_THROW(series.append({1, 2}), std::invalid_argument);
  }
  const auto rows = csv_rows(path);
  ASSERT_EQ(rows.size(), written.size() + 1);
  EXPECT_EQ(rows[0], columns);
  EXPECT_EQ(rows[3][0], "2000");  // integral values print without a decimal point
  for (std::size_t r = 0; r < written.size(); ++r) {
    ASSERT_EQ(rows[r + 1].size(), columns.size());
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const double back = std::strtod(rows[r + 1][c].c_str(), nullptr);
      EXPECT_EQ(std::bit_cast<std::uint64_t>(back), std::bit_cast<std::uint64_t>(written[r][c]))
          << "row " << r << " column " << columns[c] << ": " << rows[r + 1][c];
    }
  }
}

TEST_F(IoTest, SeriesRestartDropsRowsAfterTheRestartStep) {
  const std::string path = own_file("series.csv");
  const std::vector<std::string> columns = {"time", "step", "contacts"};
  {
    SeriesWriter series(path, columns);
    for (int step = 0; step <= 10; ++step) series.append({step * 0.5, double(step), 3.0 * step});
  }
  std::ofstream(path, std::ios::app) << "5.5,11";  // a row cut short by the kill
  {
    SeriesWriter series(path, columns, SeriesWriter::RestartFrom{5});
    series.append({3.0, 6.0, 18.0});
  }
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  const auto rows = csv_rows(path);
  ASSERT_EQ(rows.size(), 1u + 7u);
  EXPECT_EQ(rows[0], columns);
  for (int step = 0; step <= 6; ++step) EXPECT_EQ(rows[step + 1][1], std::to_string(step));
  EXPECT_EQ(rows[7], (std::vector<std::string>{"3", "6", "18"}));
}

TEST_F(IoTest, SeriesRestartRefusesAnotherHeader) {
  const std::string path = own_file("series.csv");
  { SeriesWriter series(path, {"step", "time"}); series.append({0, 0}); }
  const std::string before = read_text(path);
  try {
    SeriesWriter series(path, {"step", "time", "kinetic_energy"}, SeriesWriter::RestartFrom{0});
    ADD_FAILURE() << "no exception";
  } catch (const wetcd::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_text(path), before);  // left untouched
  EXPECT_THROW(SeriesWriter(own_file("missing.csv"), {"step"}, SeriesWriter::RestartFrom{0}),
               wetcd::InputError);
}

// ---- profile.json ---------------------------------------------------------------------------

TEST_F(IoTest, ProfileJsonHoldsTheCounters) {
  const std::string path = own_file("profile.json");
  write_profile_json(path, 4, 1000, 123456789012ull,
                     {{"contact detection", 1.5}, {"nlgs \"sweep\"\\\n", 0.25},
                      {"bad", std::nan("")}});
  EXPECT_EQ(read_text(path),
            "{\n"
            "  \"ranks\": 4,\n"
            "  \"steps\": 1000,\n"
            "  \"contact_updates\": 123456789012,\n"
            "  \"stages\": {\n"
            "    \"contact detection\": 1.5,\n"
            "    \"nlgs \\\"sweep\\\"\\\\\\n\": 0.25,\n"
            "    \"bad\": null\n"
            "  }\n"
            "}\n");
  write_profile_json(path, 2, 3, 4, {}, {{"migrated", 5}}, {{"restart_bytes_read", {6, 70}}, {"none", {}}});
  EXPECT_EQ(read_text(path),
            "{\n  \"ranks\": 2,\n  \"steps\": 3,\n  \"contact_updates\": 4,\n  \"migrated\": 5,\n"
            "  \"per_rank\": {\n    \"restart_bytes_read\": [6, 70],\n    \"none\": []\n  },\n  \"stages\": {}\n}\n");
  write_profile_json(path, 1, 0, 0, {});
  EXPECT_EQ(read_text(path),
            "{\n  \"ranks\": 1,\n  \"steps\": 0,\n  \"contact_updates\": 0,\n"
            "  \"stages\": {}\n}\n");
}

// Per-rank arrays (issue 19: each rank's partners and traffic) after the counters.
TEST_F(IoTest, ProfileJsonHoldsPerRankArrays) {
  const std::string path = own_file("profile.json");
  write_profile_json(path, 2, 3, 4, {}, {{"partitions", 1}}, {{"partners", {1, 1}}, {"step_bytes", {0, 12}}});
  EXPECT_EQ(read_text(path),
            "{\n  \"ranks\": 2,\n  \"steps\": 3,\n  \"contact_updates\": 4,\n  \"partitions\": 1,\n"
            "  \"per_rank\": {\n    \"partners\": [1, 1],\n    \"step_bytes\": [0, 12]\n  },\n"
            "  \"stages\": {}\n}\n");
}

}  // namespace

// issue 17: a device that is always full (/dev/full answers every write with ENOSPC) fails the
// header's write with a RuntimeFailure that names the file and the system's reason.
TEST(SeriesWriterFullDisk, AFailedWriteIsARuntimeFailureNamingTheFile) {
  try {
    wetcd::io::SeriesWriter series("/dev/full", {"step", "time"});
    FAIL() << "writing to /dev/full succeeded";
  } catch (const wetcd::RuntimeFailure& e) {
    EXPECT_STREQ(e.what(), "series /dev/full: cannot write: No space left on device");
  }
}
