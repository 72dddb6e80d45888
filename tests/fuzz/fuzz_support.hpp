#pragma once
// What the four libFuzzer targets share: MPI started once, and a scratch directory on tmpfs.
#include <optional>
#include <string>

#include "wetcd/parallel/communicator.hpp"

namespace wetcd::fuzz {

void start_mpi();                              // from LLVMFuzzerInitialize
const parallel::Communicator& world();
const std::string& scratch();                  // /dev/shm/wetcd-fuzz-PID (or TMPDIR), made once
// With WETCD_FUZZ_VERBOSE set, prints what the reader said (to look at an input: ./fuzz_X FILE).
void report(const std::optional<std::string>& refusal);

}  // namespace wetcd::fuzz
