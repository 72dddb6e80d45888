// libFuzzer target: the bytes as a particles.file (x y z r [vx vy vz] per line) of a scene.
#include <cstdint>

#include "fuzz_harness.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  wetcd::fuzz::start_mpi();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  wetcd::fuzz::report(wetcd::fuzz::feed_particles(data, size, wetcd::fuzz::scratch()));
  return 0;
}
