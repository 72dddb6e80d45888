#pragma once
// Snapshots and checkpoints: one HDF5 file holding a StateRecord in the layout of CONTRACT.md
// ("HDF5 snapshot and checkpoint layout"), plus the root attributes scene_hash, scene_name,
// kind ("snapshot" / "checkpoint") and complete.
#include <cstdint>
#include <string>
#include <type_traits>

#include "wetcd/io/state_record.hpp"
#include "wetcd/parallel/communicator.hpp"

namespace wetcd::io {

// Collective over comm. Each rank passes its own rows; the file holds them concatenated in rank
// order (so rank r must hold the ids that follow those of ranks < r). Root attributes are taken
// from rank 0. The file is written to path + ".tmp" and renamed onto path only once it is
// complete (io/atomic_file.hpp), so a killed job never leaves a half-written file under the
// final name.
// Throws std::invalid_argument (on every rank) when a rank's record has inconsistent sizes, and
// wetcd::RuntimeFailure when the file cannot be written.
void write_state_file(const std::string& path, const StateRecord& s,
                      const parallel::Communicator& comm, bool checkpoint);

// What each rank reads of a state file.
enum class StateRows {
  Whole,   // every rank reads every row of every dataset
  // Rank r of P reads its block (io::block_rows) of each table of /particles, /contacts,
  // /wall_contacts and /bridges, collectively (one hyperslab a rank), and every row of the rest
  // (attributes, walls, decomposition, clusters, pores); StateRecord::spread is then true. The
  // caller routes the rows to their owners (app/initial_state.hpp, distribute_spread).
  Blocks,
};

// Collective. Throws wetcd::InputError (on every rank) naming the file and what is wrong: a
// temporary (PATH.tmp, io/atomic_file.hpp), missing, not HDF5, truncated, incomplete, missing or
// mis-shaped datasets.
StateRecord read_state_file(const std::string& path, const parallel::Communicator& comm,
                            StateRows rows = StateRows::Whole);

// The bytes of the datasets write_state_file writes for this record, summed over the ranks
// (collective): what the room checked before a write is made of, plus HDF5's metadata.
std::uint64_t state_file_data_bytes(const StateRecord& s, const parallel::Communicator& comm);


}  // namespace wetcd::io
