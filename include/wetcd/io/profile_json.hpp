#pragma once
// DIR/profile.json: where the run spent its time, written once at the end of the run.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace wetcd::io {

// Writes {"ranks": R, "steps": S, "contact_updates": C, "stages": {"name": seconds, ...}} with
// stages in the given order. Not collective: the caller sums over ranks and calls it on one.
// Non-finite seconds are written as null (JSON has no NaN). Written to path + ".tmp" and
// renamed. Throws wetcd::RuntimeFailure when the file cannot be written.
// `counters` (e.g. bytes and messages sent between ranks) follow as further top-level integers,
// `per_rank` (e.g. bytes each rank read from a checkpoint) as arrays of integers in rank order.
void write_profile_json(const std::string& path, int ranks, std::uint64_t steps,
                        std::uint64_t contact_updates,
                        const std::vector<std::pair<std::string, double>>& stages,
                        const std::vector<std::pair<std::string, std::uint64_t>>& counters = {},
                        const std::vector<std::pair<std::string, std::vector<std::uint64_t>>>& per_rank = {});

}  // namespace wetcd::io
