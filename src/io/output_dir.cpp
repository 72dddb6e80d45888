#include "wetcd/io/output_dir.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

namespace wetcd::io {

namespace fs = std::filesystem;

std::string output_dir_problem(const std::string& dir) {
  const std::string label = "output directory '" + dir + "'";
  // The nearest part of the path that exists: dir itself, or the ancestor it would be made in.
  fs::path at = fs::absolute(fs::path(dir)).lexically_normal();
  std::error_code error;
  fs::file_status status = fs::status(at, error);
  while (!fs::exists(status) && at.has_parent_path() && at.parent_path() != at) {
    at = at.parent_path();
    status = fs::status(at, error);
  }
  if (!fs::exists(status)) return label + ": no part of the path exists";
  if (!fs::is_directory(status)) {
    const char* kind = fs::is_regular_file(status) ? "a regular file, not a directory" : "not a directory";
    return label + ": '" + at.string() + "' is " + kind;
  }
  if (::access(at.c_str(), W_OK | X_OK) != 0) {
    const int cause = errno;
    return label + ": '" + at.string() + "' is not writable: " + std::strerror(cause);
  }
  return "";
}

}  // namespace wetcd::io
