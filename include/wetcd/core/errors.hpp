#pragma once
// Error kinds map onto the exit codes of the command line (CONTRACT.md):
// InputError -> 1 (bad scene, file or option), RuntimeFailure -> 2 (solver breakdown, NaN).
#include <stdexcept>
#include <string>

namespace wetcd {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct RuntimeFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace wetcd
