#pragma once
// What the four libFuzzer targets share: MPI started once, and a scratch directory on tmpfs.
#include <string>

#include "wetcd/parallel/communicator.hpp"

namespace wetcd::fuzz {

void start_mpi();                              // from LLVMFuzzerInitialize
const parallel::Communicator& world();
const std::string& scratch();                  // /dev/shm/wetcd-fuzz-PID (or TMPDIR), made once

}  // namespace wetcd::fuzz
