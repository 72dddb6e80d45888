#pragma once
// Whether a run can write its output directory, asked before anything runs, so that a run whose
// directory cannot be made or written stops at once with exit 1 (bad input), not after hours of
// set-up or at its first file. Creates nothing: bad input leaves no directory behind.
#include <string>

namespace wetcd::io {

// Empty when dir exists as a writable directory, or when it does not exist and its nearest
// existing ancestor is a writable directory (so create_directories can make it). Otherwise what
// is in the way, naming the path: "output directory 'D': 'P' is a regular file, not a directory",
// "... 'P' is not writable: Read-only file system". access(2) is asked for write and search
// permission, which also answers EROFS for a read-only mount (root passes every mode bit, not
// that).
std::string output_dir_problem(const std::string& dir);

}  // namespace wetcd::io
