#pragma once
// Files that appear whole or not at all. Every output file of wetcd (snapshots, checkpoints, the
// XDMF indices, series.csv on restart, profile.json, permeability and bridge-table files) is
// written under PATH.tmp, in the same directory so on the same file system, and renamed onto PATH
// only once it is complete: a killed job or a failed write never leaves a half-written file under
// the final name, and a file that was there before stays as it was until the rename replaces it.
// The temporary is flushed to the disk (fsync) before the rename and the directory after it, so
// that a crash of the node cannot leave the new name on a file whose data never reached the disk.
// On any error the temporary is removed.
#include <functional>
#include <iosfwd>
#include <string>

#include "wetcd/core/errors.hpp"

namespace wetcd::parallel {
class Communicator;
}

namespace wetcd::io {

// Writing path through its temporary failed. what() reads "cannot write PATH: DETAIL"; detail()
// is the problem alone, for callers that name the file themselves ("cannot write checkpoint
// PATH: DETAIL"). Exceptions of the caller's writer propagate unchanged instead.
class AtomicWriteError : public RuntimeFailure {
 public:
  AtomicWriteError(const std::string& path, const std::string& detail);
  const std::string& path() const { return path_; }
  const std::string& detail() const { return detail_; }

 private:
  std::string path_, detail_;
};

// The name a file is written under before its rename: path + ".tmp".
std::string temporary_path(const std::string& path);

// Not collective. Opens the temporary (binary, truncated), lets write fill the stream, closes it
// and renames it onto path. Throws AtomicWriteError when the temporary cannot be created or
// written or the rename fails; an exception thrown by write propagates unchanged. Either way the
// temporary is removed and the file at path, if any, is left untouched.
void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write);

// Not collective, for writers that create the file themselves (HDF5): write(temporary) must
// create the complete file under that name and close it; it is then renamed onto path. Errors as
// for write_file_atomically.
void replace_atomically(const std::string& path,
                        const std::function<void(const std::string& temporary)>& write);

// Collective over comm, for files every rank writes into (parallel HDF5): every rank calls
// write(temporary); only when all of them have returned and flushed the file to the disk does
// rank 0 rename it. When write throws on any rank, rank 0 removes the temporary and every rank
// throws: the ranks whose write threw rethrow their own exception, the others an
// AtomicWriteError. A failed flush or rename throws AtomicWriteError on every rank.
void replace_atomically(const std::string& path, const parallel::Communicator& comm,
                        const std::function<void(const std::string& temporary)>& write);

}  // namespace wetcd::io
