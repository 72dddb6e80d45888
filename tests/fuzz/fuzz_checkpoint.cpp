// libFuzzer target: read_state_file on a mutated checkpoint (the raw file, or one built from a
// plan the input drives; fuzz_harness.hpp).
#include <cstdint>
#include <cstdlib>

#include "fuzz_harness.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  wetcd::fuzz::start_mpi();  // read_state_file opens the file through MPI-IO
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // WETCD_FUZZ_PLANS_ONLY (the short run of scripts/fuzz.sh): only the files the plan writer
  // builds through HDF5 itself. Raw mutated bytes reach HDF5 1.10's own over-reads within a few
  // hundred executions (docs/ECOSYSTEM.md), which would fail the short run by chance.
  static const bool plans_only = std::getenv("WETCD_FUZZ_PLANS_ONLY") != nullptr;
  if (plans_only && !(size > 0 && data[0] % 2 == 1)) return 0;
  wetcd::fuzz::report(wetcd::fuzz::feed_checkpoint(data, size, wetcd::fuzz::scratch(), wetcd::fuzz::world()));
  return 0;
}
