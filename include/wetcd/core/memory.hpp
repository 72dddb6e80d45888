#pragma once
// How much memory a scene needs against how much the machine has, so that a scene too large for
// it is refused with exit 1 and an estimate before anything is allocated, instead of being killed
// by the kernel's out-of-memory killer half way through its set-up.
#include <cstdint>
#include <optional>
#include <string>

namespace wetcd {

// Bytes a process may still allocate without swapping: MemAvailable of /proc/meminfo, else
// sysconf's available physical pages; nullopt where neither is known.
std::optional<double> available_memory_bytes();

// A lower bound of the peak resident bytes per grain of one rank: a loose dry packing measured
// 1.12 kB per grain (peak RSS of 5000 and 40000 generated grains, docs/VALIDATION.md, issue 17);
// contacts and liquid add more. Every rank holds all grains while the initial state is built, so
// this is per rank, whatever the rank count.
constexpr double kBytesPerGrain = 1000;

// Empty when `grains` grains fit into the available memory (or it is unknown), else a message
// with the estimate and the memory available (without the key: the caller names it).
// `model_bytes_per_grain`: what the liquid model `model` adds per grain (model_registry.hpp).
std::string memory_problem(double grains, double model_bytes_per_grain = 0, const std::string& model = "");

}  // namespace wetcd
