// libFuzzer target: read_state_file on a mutated checkpoint (the raw file, or one built from a
// plan the input drives; fuzz_harness.hpp).
#include <cstdint>

#include "fuzz_harness.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  wetcd::fuzz::start_mpi();  // read_state_file opens the file through MPI-IO
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  wetcd::fuzz::report(wetcd::fuzz::feed_checkpoint(data, size, wetcd::fuzz::scratch(), wetcd::fuzz::world()));
  return 0;
}
