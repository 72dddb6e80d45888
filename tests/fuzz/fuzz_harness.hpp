#pragma once
// What each fuzz target does with one input, shared by the libFuzzer targets (tests/fuzz/fuzz_*.cpp)
// and the regression test of the normal build (tests/unit/fuzz/test_fuzz_regressions.cpp), which
// feeds every saved input of tests/fuzz/regressions/ to the same function.
// Each function returns the InputError's message when the reader refused the input, an empty
// optional when it accepted it; anything else (another exception, a crash) is a finding.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "wetcd/parallel/communicator.hpp"

namespace wetcd::fuzz {

using Refusal = std::optional<std::string>;

// YAML text through parse_scene.
Refusal feed_scene(const std::uint8_t* data, std::size_t size);
// One --set assignment per line, applied to a small valid scene.
Refusal feed_set(const std::uint8_t* data, std::size_t size);
// The bytes as a particles.file, written under `scratch` (a directory).
Refusal feed_particles(const std::uint8_t* data, std::size_t size, const std::string& scratch);
// First byte even: the rest is the HDF5 file itself (libFuzzer truncates it and flips its bits).
// First byte odd: the rest drives a writer that builds a checkpoint of the layout with datasets
// left out, of the wrong rank, columns, rows or element type, attributes missing or of the wrong
// type, and values out of range. The file is written under `scratch` and read by read_state_file.
Refusal feed_checkpoint(const std::uint8_t* data, std::size_t size, const std::string& scratch,
                        const parallel::Communicator& comm);

}  // namespace wetcd::fuzz
