#include "wetcd/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>

#include "wetcd/parallel/communicator.hpp"

namespace wetcd::io {

namespace {

namespace fs = std::filesystem;

void remove_quietly(const std::string& file) {
  std::error_code ignored;
  fs::remove(file, ignored);
}

// Empty once what was written to the file (or, for a directory, its entries) is on the disk,
// else what went wrong. A rename can reach the disk before the data of the file it names (a new
// name on ext4, XFS, parallel file systems): after a crash of the node the checkpoint would be
// there, complete by its metadata, with blocks of zeros. A killed process alone loses nothing
// (the kernel still writes its pages), so this is for crashes and power loss.
std::string flush_to_disk(const std::string& file, bool directory) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC | (directory ? O_DIRECTORY : 0));
  if (fd < 0) return "cannot open " + file + " to flush it to disk: " + std::strerror(errno);
  const int status = ::fsync(fd);
  const int cause = errno;
  ::close(fd);
  // EINVAL: a file system without synchronisation (nothing to wait for)
  if (status == 0 || cause == EINVAL) return "";
  return "cannot flush " + file + " to disk: " + std::strerror(cause);
}

std::string directory_of(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? "." : parent.string();
}

// Empty on success, else what went wrong; the temporary is removed when the rename failed. The
// directory is flushed too, so that the new name survives a crash once the caller reports it.
std::string rename_onto(const std::string& temporary, const std::string& path) {
  std::error_code error;
  fs::rename(temporary, path, error);
  if (error) {
    remove_quietly(temporary);
    return "cannot rename " + temporary + " onto " + path + ": " + error.message();
  }
  return flush_to_disk(directory_of(path), true);
}

}  // namespace

AtomicWriteError::AtomicWriteError(const std::string& path, const std::string& detail)
    : RuntimeFailure("cannot write " + path + ": " + detail), path_(path), detail_(detail) {}

std::string temporary_path(const std::string& path) { return path + ".tmp"; }

void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& write) {
  replace_atomically(path, [&](const std::string& temporary) {
    errno = 0;
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) {
      const int cause = errno;
      const std::string why = cause != 0 ? std::string(": ") + std::strerror(cause) : "";
      throw AtomicWriteError(path, "cannot create " + temporary + why);
    }
    write(out);
    out.close();
    if (!out) throw AtomicWriteError(path, "cannot write " + temporary);
  });
}

void replace_atomically(const std::string& path,
                        const std::function<void(const std::string& temporary)>& write) {
  const std::string temporary = temporary_path(path);
  try {
    write(temporary);
  } catch (...) {
    remove_quietly(temporary);
    throw;
  }
  // The data on the disk before the name: a name never survives a crash without its data.
  std::string problem = flush_to_disk(temporary, false);
  if (!problem.empty()) {
    remove_quietly(temporary);
    throw AtomicWriteError(path, problem);
  }
  problem = rename_onto(temporary, path);
  if (!problem.empty()) throw AtomicWriteError(path, problem);
}

void replace_atomically(const std::string& path, const parallel::Communicator& comm,
                        const std::function<void(const std::string& temporary)>& write) {
  const std::string temporary = temporary_path(path);
  std::exception_ptr failure;
  try {
    write(temporary);
  } catch (...) {
    failure = std::current_exception();
  }
  // A reduction completes on no rank before every rank has joined it: past this line every rank
  // is done with the temporary (has closed its view of the file), and all know whether one failed.
  if (comm.any(failure != nullptr)) {
    if (comm.rank() == 0) remove_quietly(temporary);
    if (failure) std::rethrow_exception(failure);
    throw AtomicWriteError(path, "another rank could not write " + temporary);
  }
  // Every rank flushes the file (ranks on other nodes hold their part in their own page cache; on
  // one node the later flushes find nothing left), and all have before rank 0 gives it its name.
  std::string problem = flush_to_disk(temporary, false);
  if (comm.any(!problem.empty())) {
    if (comm.rank() == 0) remove_quietly(temporary);
    throw AtomicWriteError(path, problem.empty() ? "another rank could not flush " + temporary : problem);
  }
  if (comm.rank() == 0) problem = rename_onto(temporary, path);
  comm.broadcast(problem);
  if (!problem.empty()) throw AtomicWriteError(path, problem);
}

}  // namespace wetcd::io
