#include "wetcd/io/hdf5_handle.hpp"

#include "wetcd/parallel/communicator.hpp"
#include "wetcd/parallel/mpi_io.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <exception>

namespace wetcd::io {

namespace {

// Memory type, on-disk type and type class of each element type the helpers store.
template <class T>
struct NumberType;
template <>
struct NumberType<double> {
  static hid_t memory() { return H5T_NATIVE_DOUBLE; }
  static hid_t stored() { return H5T_IEEE_F64LE; }
  static constexpr H5T_class_t type_class = H5T_FLOAT;
};
template <>
struct NumberType<std::uint64_t> {
  static hid_t memory() { return H5T_NATIVE_UINT64; }
  static hid_t stored() { return H5T_STD_U64LE; }
  static constexpr H5T_class_t type_class = H5T_INTEGER;
};
template <>
struct NumberType<std::uint32_t> {
  static hid_t memory() { return H5T_NATIVE_UINT32; }
  static hid_t stored() { return H5T_STD_U32LE; }
  static constexpr H5T_class_t type_class = H5T_INTEGER;
};
template <>
struct NumberType<std::int32_t> {
  static hid_t memory() { return H5T_NATIVE_INT32; }
  static hid_t stored() { return H5T_STD_I32LE; }
  static constexpr H5T_class_t type_class = H5T_INTEGER;
};

std::string class_name(H5T_class_t c) {
  switch (c) {
    case H5T_FLOAT: return "floating-point";
    case H5T_INTEGER: return "integer";
    case H5T_STRING: return "string";
    default: return "non-numeric";
  }
}

// H5E_WALK_UPWARD visits the innermost frame first: that is where the library says what
// actually went wrong ("truncated file: eof = ...") rather than "unable to open file".
herr_t keep_innermost(unsigned n, const H5E_error2_t* error, void* out) {
  if (n == 0 && error->desc) *static_cast<std::string*>(out) = error->desc;
  return 0;
}

std::string take_library_message() {
  std::string message;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, keep_innermost, &message);
  H5Eclear2(H5E_DEFAULT);
  return message;
}

[[noreturn]] void raise(const std::string& file, const std::string& object,
                        const std::string& problem) {
  std::string library = take_library_message();
  throw Hdf5Error(file, object, library.empty() ? problem : problem + " (HDF5: " + library + ")");
}

std::string attribute_label(const std::string& object, const std::string& name) {
  return "attribute " + name + (object == "/" ? "" : " of " + object);
}

// Selects this rank's rows [offset, offset + count) of a (total) or (total, columns) space.
void select_rows(const std::string& file, const std::string& dataset, hid_t space,
                 const RowRange& rows, std::size_t columns) {
  if (rows.offset + rows.count > rows.total)
    throw Hdf5Error(file, dataset,
                    "rows " + std::to_string(rows.offset) + ".." +
                        std::to_string(rows.offset + rows.count) + " lie outside the " +
                        std::to_string(rows.total) + " rows of the dataset");
  herr_t status;
  if (rows.count == 0) {
    status = H5Sselect_none(space);
  } else {
    hsize_t start[2] = {rows.offset, 0};
    hsize_t count[2] = {rows.count, columns};
    status = H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, count, nullptr);
  }
  if (status < 0) raise(file, dataset, "cannot select rows");
}

// Moves this rank's rows between memory and the file. Collective: ranks without rows take
// part with an empty selection.
void transfer_rows(const std::string& file, const std::string& dataset, hid_t set,
                   hid_t memory_type, hid_t file_space, void* buffer, int dimensions,
                   std::size_t columns, const RowRange& rows, hid_t transfer, bool write) {
  select_rows(file, dataset, file_space, rows, columns);
  hsize_t memory_dims[2] = {rows.count, columns};
  DataspaceHandle memory_space{H5Screate_simple(dimensions, memory_dims, nullptr)};
  if (!memory_space.valid()) raise(file, dataset, "cannot create the memory dataspace");
  if (rows.count == 0 && H5Sselect_none(memory_space.get()) < 0)
    raise(file, dataset, "cannot select rows");
  // HDF5 refuses a null buffer even when nothing is selected.
  char placeholder = 0;
  void* data = rows.count > 0 ? buffer : &placeholder;
  errno = 0;  // what the system said, where the library's message does not (a full disk)
  herr_t status =
      write ? H5Dwrite(set, memory_type, memory_space.get(), file_space, transfer, data)
            : H5Dread(set, memory_type, memory_space.get(), file_space, transfer, data);
  const int cause = errno;
  if (status < 0)
    raise(file, dataset, std::string(write ? "cannot write dataset" : "cannot read dataset") +
                             (cause != 0 ? std::string(": ") + std::strerror(cause) : ""));
}

// Memory string type matching a stored one in character set, fixed width or variable.
DatatypeHandle memory_string_type(hid_t stored, std::size_t width_or_variable) {
  DatatypeHandle type{H5Tcopy(H5T_C_S1)};
  if (!type.valid()) return type;
  if (H5Tset_size(type.get(), width_or_variable) < 0 ||
      H5Tset_cset(type.get(), H5Tget_cset(stored)) < 0 ||
      (width_or_variable != H5T_VARIABLE && H5Tset_strpad(type.get(), H5T_STR_NULLPAD) < 0))
    return DatatypeHandle{};
  return type;
}

DatatypeHandle fixed_string_type(std::size_t width) {
  DatatypeHandle type{H5Tcopy(H5T_C_S1)};
  if (!type.valid()) return type;
  if (H5Tset_size(type.get(), width) < 0 || H5Tset_strpad(type.get(), H5T_STR_NULLPAD) < 0)
    return DatatypeHandle{};
  return type;
}

// A fixed-width, null-padded cell holds the string up to its first NUL.
std::string from_fixed_cell(const char* cell, std::size_t width) {
  return std::string(cell, std::find(cell, cell + width, '\0'));
}

}  // namespace

Hdf5Error::Hdf5Error(const std::string& file, const std::string& object,
                     const std::string& problem)
    : std::runtime_error(file + ": " + (object.empty() ? problem : object + ": " + problem)),
      file_(file),
      object_(object),
      detail_(object.empty() ? problem : object + ": " + problem) {}

RowRange distribute_rows(const parallel::Communicator& comm, std::uint64_t local_rows) {
  return {comm.exclusive_sum(local_rows), local_rows, comm.sum(local_rows)};
}

// ---- file ---------------------------------------------------------------------------------

Hdf5File::Hdf5File(const std::string& path, const parallel::Communicator& comm, Mode mode)
    : path_(path), comm_(comm), mode_(mode), exceptions_at_open_(std::uncaught_exceptions()) {
  // Errors are reported through exceptions; the library's own stack dump would only be noise.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  PropertyListHandle access{H5Pcreate(H5P_FILE_ACCESS)};
  if (!access.valid() || !parallel::use_mpi_io(access.get(), comm_))
    raise(path_, "", "cannot set up the MPI-IO file driver");
  hid_t id = mode == Mode::CreateTruncate
                 ? H5Fcreate(path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.get())
                 : H5Fopen(path_.c_str(), H5F_ACC_RDONLY, access.get());
  if (id < 0)
    raise(path_, "", mode == Mode::CreateTruncate ? "cannot create the file"
                                                  : "cannot open the file as HDF5");
  file_ = FileHandle{id};
  collective_transfer_ = PropertyListHandle{H5Pcreate(H5P_DATASET_XFER)};
  if (!collective_transfer_.valid() ||
      H5Pset_dxpl_mpio(collective_transfer_.get(), H5FD_MPIO_COLLECTIVE) < 0)
    raise(path_, "", "cannot set up collective transfers");
}

namespace {
std::atomic<bool> g_file_abandoned{false};
}  // namespace

bool hdf5_file_abandoned() { return g_file_abandoned.load(); }

Hdf5File::~Hdf5File() {
  if (mode_ == Mode::CreateTruncate && file_.valid() && std::uncaught_exceptions() > exceptions_at_open_) {
    (void)file_.abandon();
    g_file_abandoned = true;
  }
}

void Hdf5File::fail(const std::string& object, const std::string& problem) const {
  raise(path_, object, problem);
}

void Hdf5File::close() {
  collective_transfer_.reset();
  errno = 0;
  if (!file_.close()) {
    const int cause = errno;
    if (mode_ == Mode::CreateTruncate) g_file_abandoned = true;  // HDF5 keeps it, and crashes on it at MPI finalisation
    fail("", std::string("cannot finish the file (flush or close failed)") +
                 (cause != 0 ? std::string(": ") + std::strerror(cause) : ""));
  }
}

void Hdf5File::create_group(const std::string& group) {
  GroupHandle g{H5Gcreate2(id(), group.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT)};
  if (!g.valid()) fail(group, "cannot create group");
}

bool Hdf5File::exists(const std::string& object_path) const {
  // H5Lexists needs every parent to exist, so test the path one component at a time.
  std::size_t next = 0;
  while (next != std::string::npos) {
    next = object_path.find('/', next + 1);
    std::string prefix = object_path.substr(0, next);
    if (prefix.empty() || prefix == "/") continue;
    if (H5Lexists(id(), prefix.c_str(), H5P_DEFAULT) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      return false;
    }
  }
  return true;
}

DatasetShape Hdf5File::dataset_shape(const std::string& dataset) const {
  DatasetHandle set{H5Dopen2(id(), dataset.c_str(), H5P_DEFAULT)};
  if (!set.valid()) fail(dataset, "cannot open dataset");
  DataspaceHandle space{H5Dget_space(set.get())};
  int dimensions = space.valid() ? H5Sget_simple_extent_ndims(space.get()) : -1;
  if (dimensions < 0) fail(dataset, "cannot read the dataspace");
  if (dimensions != 1 && dimensions != 2)
    fail(dataset, "has " + std::to_string(dimensions) + " dimensions, expected 1 or 2");
  hsize_t dims[2] = {0, 1};
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  return {dimensions, dims[0], dimensions == 2 ? dims[1] : 1};
}

// ---- numeric datasets ---------------------------------------------------------------------

template <Hdf5Number T>
void Hdf5File::write_rows(const std::string& dataset, const T* local, int dimensions,
                          std::size_t columns, const RowRange& rows) {
  hsize_t file_dims[2] = {rows.total, columns};
  DataspaceHandle file_space{H5Screate_simple(dimensions, file_dims, nullptr)};
  if (!file_space.valid()) fail(dataset, "cannot create the dataspace");
  DatasetHandle set{H5Dcreate2(id(), dataset.c_str(), NumberType<T>::stored(), file_space.get(),
                               H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT)};
  if (!set.valid()) fail(dataset, "cannot create dataset");
  if (rows.total == 0) return;  // every rank sees the same total, so all skip together
  transfer_rows(path_, dataset, set.get(), NumberType<T>::memory(), file_space.get(),
                const_cast<T*>(local), dimensions, columns, rows, collective_transfer_.get(),
                true);
}

template <Hdf5Number T>
void Hdf5File::write_1d(const std::string& dataset, std::span<const T> local,
                        const RowRange& rows) {
  if (local.size() != rows.count)
    fail(dataset, "this rank passed " + std::to_string(local.size()) + " values for " +
                      std::to_string(rows.count) + " rows");
  write_rows(dataset, local.data(), 1, 1, rows);
}

template <Hdf5Number T>
void Hdf5File::write_2d(const std::string& dataset, std::span<const T> local, std::size_t columns,
                        const RowRange& rows) {
  if (local.size() != rows.count * columns)
    fail(dataset, "this rank passed " + std::to_string(local.size()) + " values for " +
                      std::to_string(rows.count) + " rows of " + std::to_string(columns));
  write_rows(dataset, local.data(), 2, columns, rows);
}

template <Hdf5Number T>
std::vector<T> Hdf5File::read(const std::string& dataset, const RowRange& rows) const {
  DatasetHandle set{H5Dopen2(id(), dataset.c_str(), H5P_DEFAULT)};
  if (!set.valid()) fail(dataset, "cannot open dataset");
  DatatypeHandle type{H5Dget_type(set.get())};
  H5T_class_t stored_class = type.valid() ? H5Tget_class(type.get()) : H5T_NO_CLASS;
  if (stored_class != NumberType<T>::type_class)
    fail(dataset, "holds " + class_name(stored_class) + " values, expected " +
                      class_name(NumberType<T>::type_class));
  DataspaceHandle file_space{H5Dget_space(set.get())};
  int dimensions = file_space.valid() ? H5Sget_simple_extent_ndims(file_space.get()) : -1;
  if (dimensions != 1 && dimensions != 2)
    fail(dataset, "has " + std::to_string(dimensions) + " dimensions, expected 1 or 2");
  hsize_t dims[2] = {0, 1};
  H5Sget_simple_extent_dims(file_space.get(), dims, nullptr);
  std::size_t columns = dimensions == 2 ? dims[1] : 1;
  check_fits_file(dataset, dims[0], columns, sizeof(T));
  RowRange range = rows;
  range.total = dims[0];
  std::vector<T> values(rows.count * columns);
  if (dims[0] == 0 || columns == 0) {
    select_rows(path_, dataset, file_space.get(), range, columns);  // range check only
    return values;
  }
  transfer_rows(path_, dataset, set.get(), NumberType<T>::memory(), file_space.get(),
                values.data(), dimensions, columns, range, collective_transfer_.get(), false);
  bytes_read_ += values.size() * sizeof(T);
  return values;
}

template <Hdf5Number T>
std::vector<T> Hdf5File::read(const std::string& dataset) const {
  return read<T>(dataset, all_rows(dataset_shape(dataset).rows));
}

// A damaged file may claim far more rows than it holds (HDF5 allocates a dataset's storage only
// when it is written, so a small file can declare terabytes); reading them would allocate that
// much memory (found by fuzzing). wetcd's files are not compressed: a dataset never holds more
// bytes than the whole file.
void Hdf5File::check_fits_file(const std::string& dataset, std::uint64_t rows, std::uint64_t columns,
                               std::size_t value_size) const {
  // Only a file opened to read: one being written may not have its size on disk yet.
  unsigned intent = 0;
  if (H5Fget_intent(id(), &intent) < 0 || (intent & H5F_ACC_RDWR)) return;
  hsize_t file_size = 0;
  if (H5Fget_filesize(id(), &file_size) < 0) fail(dataset, "cannot read the file's size");
  if (columns > 0 && rows > file_size / value_size / columns)
    fail(dataset, "claims " + std::to_string(rows) + " rows of " + std::to_string(columns) + " values (" +
                      std::to_string(value_size) + " bytes each), more than the file's " +
                      std::to_string(file_size) + " bytes: the file is damaged");
}

// ---- strings ------------------------------------------------------------------------------

void Hdf5File::write_strings(const std::string& dataset, const std::vector<std::string>& local,
                             const RowRange& rows) {
  if (local.size() != rows.count)
    fail(dataset, "this rank passed " + std::to_string(local.size()) + " strings for " +
                      std::to_string(rows.count) + " rows");
  // One width for the whole dataset: the longest string over all ranks.
  std::uint64_t longest = 0;
  for (const auto& s : local) longest = std::max<std::uint64_t>(longest, s.size());
  longest = comm_.max(longest);
  std::size_t width = std::max<std::size_t>(1, longest);
  DatatypeHandle type = fixed_string_type(width);
  if (!type.valid()) fail(dataset, "cannot create the string type");

  hsize_t file_dims[1] = {rows.total};
  DataspaceHandle file_space{H5Screate_simple(1, file_dims, nullptr)};
  if (!file_space.valid()) fail(dataset, "cannot create the dataspace");
  DatasetHandle set{H5Dcreate2(id(), dataset.c_str(), type.get(), file_space.get(), H5P_DEFAULT,
                               H5P_DEFAULT, H5P_DEFAULT)};
  if (!set.valid()) fail(dataset, "cannot create dataset");
  if (rows.total == 0) return;
  std::vector<char> cells(local.size() * width, '\0');
  for (std::size_t i = 0; i < local.size(); ++i)
    std::memcpy(cells.data() + i * width, local[i].data(), local[i].size());
  transfer_rows(path_, dataset, set.get(), type.get(), file_space.get(), cells.data(), 1, 1, rows,
                collective_transfer_.get(), true);
}

std::vector<std::string> Hdf5File::read_strings(const std::string& dataset) const {
  DatasetHandle set{H5Dopen2(id(), dataset.c_str(), H5P_DEFAULT)};
  if (!set.valid()) fail(dataset, "cannot open dataset");
  DatatypeHandle stored{H5Dget_type(set.get())};
  H5T_class_t stored_class = stored.valid() ? H5Tget_class(stored.get()) : H5T_NO_CLASS;
  if (stored_class != H5T_STRING)
    fail(dataset, "holds " + class_name(stored_class) + " values, expected strings");
  DataspaceHandle space{H5Dget_space(set.get())};
  if (!space.valid() || H5Sget_simple_extent_ndims(space.get()) != 1)
    fail(dataset, "is not a 1-D dataset");
  hsize_t rows = 0;
  H5Sget_simple_extent_dims(space.get(), &rows, nullptr);
  check_fits_file(dataset, rows, 1, 1);  // at least a byte a row, whatever the string type
  std::vector<std::string> out;
  out.reserve(rows);
  if (rows == 0) return out;

  if (H5Tis_variable_str(stored.get()) > 0) {
    DatatypeHandle memory = memory_string_type(stored.get(), H5T_VARIABLE);
    if (!memory.valid()) fail(dataset, "cannot create the string type");
    std::vector<char*> pointers(rows, nullptr);
    // Independent transfer: collective I/O does not cover variable-length data.
    if (H5Dread(set.get(), memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, pointers.data()) < 0)
      fail(dataset, "cannot read dataset");
    for (char* p : pointers) out.emplace_back(p ? p : "");
    for (const std::string& text : out) bytes_read_ += text.size();
    H5Dvlen_reclaim(memory.get(), space.get(), H5P_DEFAULT, pointers.data());
  } else {
    std::size_t width = H5Tget_size(stored.get());
    DatatypeHandle memory = memory_string_type(stored.get(), width);
    if (width == 0 || !memory.valid()) fail(dataset, "cannot create the string type");
    check_fits_file(dataset, rows, 1, width);
    std::vector<char> cells(rows * width);
    if (H5Dread(set.get(), memory.get(), H5S_ALL, H5S_ALL, collective_transfer_.get(),
                cells.data()) < 0)
      fail(dataset, "cannot read dataset");
    for (hsize_t i = 0; i < rows; ++i)
      out.push_back(from_fixed_cell(cells.data() + i * width, width));
    bytes_read_ += cells.size();
  }
  return out;
}

// ---- attributes ---------------------------------------------------------------------------

template <Hdf5Number T>
void Hdf5File::write_attribute(const std::string& object, const std::string& name, T value) {
  const std::string label = attribute_label(object, name);
  ObjectHandle target{H5Oopen(id(), object.c_str(), H5P_DEFAULT)};
  if (!target.valid()) fail(label, "cannot open " + object);
  DataspaceHandle scalar{H5Screate(H5S_SCALAR)};
  AttributeHandle attribute{H5Acreate2(target.get(), name.c_str(), NumberType<T>::stored(),
                                       scalar.get(), H5P_DEFAULT, H5P_DEFAULT)};
  if (!attribute.valid()) fail(label, "cannot create attribute");
  if (H5Awrite(attribute.get(), NumberType<T>::memory(), &value) < 0)
    fail(label, "cannot write attribute");
}

void Hdf5File::write_string_attribute(const std::string& object, const std::string& name,
                                      const std::string& value) {
  const std::string label = attribute_label(object, name);
  ObjectHandle target{H5Oopen(id(), object.c_str(), H5P_DEFAULT)};
  if (!target.valid()) fail(label, "cannot open " + object);
  std::size_t width = std::max<std::size_t>(1, value.size());
  DatatypeHandle type = fixed_string_type(width);
  DataspaceHandle scalar{H5Screate(H5S_SCALAR)};
  if (!type.valid() || !scalar.valid()) fail(label, "cannot create the string type");
  AttributeHandle attribute{
      H5Acreate2(target.get(), name.c_str(), type.get(), scalar.get(), H5P_DEFAULT, H5P_DEFAULT)};
  if (!attribute.valid()) fail(label, "cannot create attribute");
  std::vector<char> cell(width, '\0');
  std::memcpy(cell.data(), value.data(), value.size());
  if (H5Awrite(attribute.get(), type.get(), cell.data()) < 0) fail(label, "cannot write attribute");
}

bool Hdf5File::has_attribute(const std::string& object, const std::string& name) const {
  htri_t found = H5Aexists_by_name(id(), object.c_str(), name.c_str(), H5P_DEFAULT);
  if (found < 0) H5Eclear2(H5E_DEFAULT);
  return found > 0;
}

template <Hdf5Number T>
T Hdf5File::read_attribute(const std::string& object, const std::string& name) const {
  const std::string label = attribute_label(object, name);
  AttributeHandle attribute{H5Aopen_by_name(id(), object.c_str(), name.c_str(), H5P_DEFAULT,
                                            H5P_DEFAULT)};
  if (!attribute.valid()) fail(label, "cannot open attribute");
  DatatypeHandle type{H5Aget_type(attribute.get())};
  H5T_class_t stored_class = type.valid() ? H5Tget_class(type.get()) : H5T_NO_CLASS;
  if (stored_class != NumberType<T>::type_class)
    fail(label, "holds a " + class_name(stored_class) + " value, expected " +
                    class_name(NumberType<T>::type_class));
  DataspaceHandle space{H5Aget_space(attribute.get())};
  if (!space.valid() || H5Sget_simple_extent_npoints(space.get()) != 1)
    fail(label, "is not a single value");
  T value{};
  if (H5Aread(attribute.get(), NumberType<T>::memory(), &value) < 0)
    fail(label, "cannot read attribute");
  return value;
}

std::string Hdf5File::read_string_attribute(const std::string& object,
                                            const std::string& name) const {
  const std::string label = attribute_label(object, name);
  AttributeHandle attribute{H5Aopen_by_name(id(), object.c_str(), name.c_str(), H5P_DEFAULT,
                                            H5P_DEFAULT)};
  if (!attribute.valid()) fail(label, "cannot open attribute");
  DatatypeHandle stored{H5Aget_type(attribute.get())};
  H5T_class_t stored_class = stored.valid() ? H5Tget_class(stored.get()) : H5T_NO_CLASS;
  if (stored_class != H5T_STRING)
    fail(label, "holds a " + class_name(stored_class) + " value, expected a string");
  DataspaceHandle space{H5Aget_space(attribute.get())};
  if (!space.valid() || H5Sget_simple_extent_npoints(space.get()) != 1)
    fail(label, "is not a single string");

  if (H5Tis_variable_str(stored.get()) > 0) {
    DatatypeHandle memory = memory_string_type(stored.get(), H5T_VARIABLE);
    char* text = nullptr;
    if (!memory.valid() || H5Aread(attribute.get(), memory.get(), &text) < 0)
      fail(label, "cannot read attribute");
    std::string value = text ? text : "";
    H5free_memory(text);
    return value;
  }
  std::size_t width = H5Tget_size(stored.get());
  DatatypeHandle memory = memory_string_type(stored.get(), width);
  std::vector<char> cell(std::max<std::size_t>(width, 1), '\0');
  if (width == 0 || !memory.valid() || H5Aread(attribute.get(), memory.get(), cell.data()) < 0)
    fail(label, "cannot read attribute");
  return from_fixed_cell(cell.data(), width);
}

// ---- the element types the helpers are built for ------------------------------------------

#define WETCD_IO_INSTANTIATE(T)                                                                \
  template void Hdf5File::write_1d<T>(const std::string&, std::span<const T>, const RowRange&); \
  template void Hdf5File::write_2d<T>(const std::string&, std::span<const T>, std::size_t,     \
                                      const RowRange&);                                        \
  template std::vector<T> Hdf5File::read<T>(const std::string&, const RowRange&) const;        \
  template std::vector<T> Hdf5File::read<T>(const std::string&) const;                         \
  template void Hdf5File::write_attribute<T>(const std::string&, const std::string&, T);       \
  template T Hdf5File::read_attribute<T>(const std::string&, const std::string&) const;

WETCD_IO_INSTANTIATE(double)
WETCD_IO_INSTANTIATE(std::uint64_t)
WETCD_IO_INSTANTIATE(std::uint32_t)
WETCD_IO_INSTANTIATE(std::int32_t)
#undef WETCD_IO_INSTANTIATE

}  // namespace wetcd::io
