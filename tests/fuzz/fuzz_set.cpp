// libFuzzer target: --set assignments, one per line, applied to a small scene.
#include <cstdint>

#include "fuzz_harness.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  wetcd::fuzz::start_mpi();  // the pendular keys may open the bridge table through parallel HDF5
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  wetcd::fuzz::report(wetcd::fuzz::feed_set(data, size));  // a refusal (InputError) is the expected outcome
  return 0;
}
