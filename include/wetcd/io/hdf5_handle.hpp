#pragma once
// Thin C++ layer over the parallel HDF5 C API: handles that close themselves, and an open file
// whose helpers read and write whole datasets and attributes. Files are always opened through
// the MPI-IO driver and datasets are transferred collectively, so every rank of the file's
// communicator must call every helper, in the same order, with the same dataset names.
// Tables are split over ranks by rows: each rank passes its own rows and a RowRange that says
// where they go (distribute_rows computes it). Every HDF5 failure becomes an Hdf5Error.
#include <hdf5.h>

#include <concepts>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "wetcd/core/unique_handle.hpp"
#include "wetcd/parallel/communicator.hpp"

namespace wetcd::io {

// An HDF5 call failed. Carries the file and the object (dataset, group or attribute) involved;
// what() reads "FILE: OBJECT: what failed (HDF5: innermost library message)".
class Hdf5Error : public std::runtime_error {
 public:
  Hdf5Error(const std::string& file, const std::string& object, const std::string& problem);
  const std::string& file() const { return file_; }
  const std::string& object() const { return object_; }
  // The problem without the "FILE: " prefix, for callers that name the file themselves.
  const std::string& detail() const { return detail_; }

 private:
  std::string file_, object_, detail_;
};

// HDF5 identifiers on the project's one move-only owner (wetcd::UniqueHandle: get, valid, close,
// reset, out): each alias closes its hid_t with the matching H5?close on destruction.
template <herr_t (*Close)(hid_t)>
struct Hdf5HandleTraits {
  using handle_type = hid_t;
  static constexpr hid_t empty = H5I_INVALID_HID;
  static bool valid(hid_t id) { return id >= 0; }
  static bool release(hid_t id) { return Close(id) >= 0; }
};

using FileHandle = UniqueHandle<Hdf5HandleTraits<H5Fclose>>;
using GroupHandle = UniqueHandle<Hdf5HandleTraits<H5Gclose>>;
using DatasetHandle = UniqueHandle<Hdf5HandleTraits<H5Dclose>>;
using DataspaceHandle = UniqueHandle<Hdf5HandleTraits<H5Sclose>>;
using PropertyListHandle = UniqueHandle<Hdf5HandleTraits<H5Pclose>>;
using AttributeHandle = UniqueHandle<Hdf5HandleTraits<H5Aclose>>;
using DatatypeHandle = UniqueHandle<Hdf5HandleTraits<H5Tclose>>;
using ObjectHandle = UniqueHandle<Hdf5HandleTraits<H5Oclose>>;

// The element types the helpers store (little-endian IEEE / fixed-width integers on disk).
template <class T>
concept Hdf5Number = std::same_as<T, double> || std::same_as<T, std::uint64_t> ||
                     std::same_as<T, std::uint32_t> || std::same_as<T, std::int32_t>;

// Rows [offset, offset + count) of a table of `total` rows live on this rank.
struct RowRange {
  std::uint64_t offset = 0;
  std::uint64_t count = 0;
  std::uint64_t total = 0;
};

// Collective: rank r's rows follow those of ranks < r; total is the sum over ranks.
RowRange distribute_rows(const parallel::Communicator& comm, std::uint64_t local_rows);
// All rows on this rank (every rank reads or holds the whole table).
inline RowRange all_rows(std::uint64_t rows) { return {0, rows, rows}; }
// Rank `rank` of `ranks`'s contiguous block of a table of `total` rows, for reading it spread
// over the ranks: rows [total * rank / ranks, total * (rank + 1) / ranks).
inline RowRange block_rows(std::uint64_t total, int rank, int ranks) {
  const std::uint64_t first = total * std::uint64_t(rank) / std::uint64_t(ranks);
  const std::uint64_t last = total * std::uint64_t(rank + 1) / std::uint64_t(ranks);
  return {first, last - first, total};
}

struct DatasetShape {
  int rank = 0;               // number of dimensions: 1 or 2
  std::uint64_t rows = 0;     // first dimension
  std::uint64_t columns = 1;  // second dimension, 1 for 1-D datasets
};

// True once this process gave up a file it was writing without closing it (see ~Hdf5File). HDF5
// 1.10 crashes (SIGSEGV in H5F__close_cb at MPI finalisation) on a file whose writes failed, whether
// H5Fclose was called on it or not; such a process must end without finalising MPI (main.cpp).
bool hdf5_file_abandoned();

// An HDF5 file opened collectively on a communicator with the MPI-IO driver.
class Hdf5File {
 public:
  enum class Mode { CreateTruncate, ReadOnly };

  Hdf5File(const std::string& path, const parallel::Communicator& comm, Mode mode);
  // A file being written that is destroyed by an exception (a write failed) is abandoned, not
  // closed: closing would crash if the failure was the disk's.
  ~Hdf5File();
  Hdf5File(Hdf5File&&) noexcept = default;
  Hdf5File& operator=(Hdf5File&&) noexcept = default;

  const std::string& path() const { return path_; }
  const parallel::Communicator& comm() const { return comm_; }
  hid_t id() const { return file_.get(); }
  // Bytes of dataset values this rank has read so far (the rows it selected times their size;
  // strings: the stored width of each row). Attributes and HDF5's metadata are not counted.
  std::uint64_t bytes_read() const { return bytes_read_; }

  // Collective. Flushes and closes; throws if HDF5 could not finish the file (e.g. disk full).
  void close();

  void create_group(const std::string& group);
  // True when every component of the absolute path (e.g. "/particles/id") exists.
  bool exists(const std::string& object_path) const;
  DatasetShape dataset_shape(const std::string& dataset) const;

  // Creates a dataset of shape (rows.total) or (rows.total, columns) and writes this rank's
  // rows (local holds rows.count rows, row-major). A table of 0 rows is created empty.
  template <Hdf5Number T>
  void write_1d(const std::string& dataset, std::span<const T> local, const RowRange& rows);
  template <Hdf5Number T>
  void write_2d(const std::string& dataset, std::span<const T> local, std::size_t columns,
                const RowRange& rows);
  // Fixed-length, null-padded strings (parallel HDF5 cannot write variable-length data).
  void write_strings(const std::string& dataset, const std::vector<std::string>& local,
                     const RowRange& rows);

  // Reads rows [rows.offset, rows.offset + rows.count) of all columns, row-major; the dataset's
  // element kind (float / integer) must match T.
  template <Hdf5Number T>
  std::vector<T> read(const std::string& dataset, const RowRange& rows) const;
  template <Hdf5Number T>
  std::vector<T> read(const std::string& dataset) const;
  // A 1-D dataset of fixed- or variable-length strings, all rows.
  std::vector<std::string> read_strings(const std::string& dataset) const;

  // Attributes of an object ("/" for the root group). Writing is collective and all ranks must
  // pass the same value.
  template <Hdf5Number T>
  void write_attribute(const std::string& object, const std::string& name, T value);
  void write_string_attribute(const std::string& object, const std::string& name,
                              const std::string& value);
  bool has_attribute(const std::string& object, const std::string& name) const;
  template <Hdf5Number T>
  T read_attribute(const std::string& object, const std::string& name) const;
  std::string read_string_attribute(const std::string& object, const std::string& name) const;

 private:
  template <Hdf5Number T>
  void write_rows(const std::string& dataset, const T* local, int dimensions, std::size_t columns,
                  const RowRange& rows);
  [[noreturn]] void fail(const std::string& object, const std::string& problem) const;
  // Fails when rows x columns values of value_size bytes are more than the whole file holds.
  void check_fits_file(const std::string& dataset, std::uint64_t rows, std::uint64_t columns,
                       std::size_t value_size) const;

  std::string path_;
  parallel::Communicator comm_;
  FileHandle file_;
  PropertyListHandle collective_transfer_;  // dataset transfer list: H5FD_MPIO_COLLECTIVE
  mutable std::uint64_t bytes_read_ = 0;
  Mode mode_ = Mode::ReadOnly;
  int exceptions_at_open_ = 0;  // std::uncaught_exceptions() when the file was opened
};

}  // namespace wetcd::io
