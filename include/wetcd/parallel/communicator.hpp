#pragma once
// The one place where wetcd talks MPI for its physics: reductions in a fixed order (so that
// a run on P ranks is bitwise reproducible) and personalised all-to-all exchanges of plain
// records. Kernels never see this class; stages call it between kernel calls.
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include <mpi.h>

namespace wetcd::parallel {

class Communicator {
 public:
  explicit Communicator(MPI_Comm comm);
  MPI_Comm comm() const { return comm_; }
  int rank() const { return rank_; }
  int size() const { return size_; }

  // Element-wise sums over ranks, added in rank order 0..P-1 on every rank.
  void sum(std::span<double> values) const;
  double sum(double v) const;
  std::uint64_t sum(std::uint64_t v) const;
  double max(double v) const;
  std::uint64_t max(std::uint64_t v) const;
  bool any(bool v) const;
  bool all(bool v) const { return !any(!v); }
  // Sum over the ranks below this one (0 on rank 0).
  std::uint64_t exclusive_sum(std::uint64_t v) const;
  void barrier() const;
  // A barrier whose waiting ranks sleep (a millisecond between polls) instead of spinning as
  // MPI_Barrier does: for a long wait on one rank's serial work, so that the waiting ranks leave
  // the node's cores to others.
  void sleeping_barrier() const;
  // Concatenation in rank order of every rank's `local` (counts[r] values from rank r, at
  // displacements[r] of `all`); no allocation.
  void all_gather(std::span<const double> local, std::span<double> all, const std::vector<int>& counts,
                  const std::vector<int>& displacements) const;
  // Every rank's `local` value, in rank order, into `all` (size() entries); no allocation.
  void all_gather(int local, std::span<int> all) const;

  // Rank 0's values to every rank.
  template <class T>
  void broadcast(T* data, std::size_t count) const {
    static_assert(std::is_trivially_copyable_v<T>);
    broadcast_bytes(data, count * sizeof(T));
  }
  void broadcast(std::string& s) const;
  // The non-empty `mine` of the lowest rank that has one (empty when no rank has), on every rank.
  std::string first_non_empty(const std::string& mine) const;

  // Sends send[r] to rank r and returns what every rank sent here, recv[r] from rank r.
  template <class T>
  std::vector<std::vector<T>> exchange(const std::vector<std::vector<T>>& send) const {
    return exchange(send, std::vector<std::size_t>{});
  }

  // The same when the receiver knows how many records each rank sends (ghost refreshes):
  // one collective call instead of two.
  template <class T>
  std::vector<std::vector<T>> exchange(const std::vector<std::vector<T>>& send,
                                       const std::vector<std::size_t>& expected) const {
    static_assert(std::is_trivially_copyable_v<T>);
    std::vector<std::vector<char>> bytes(size_);
    for (int r = 0; r < size_; ++r) {
      bytes[r].resize(send[r].size() * sizeof(T));
      if (!bytes[r].empty()) std::memcpy(bytes[r].data(), send[r].data(), bytes[r].size());
    }
    std::vector<int> expected_bytes;
    for (std::size_t count : expected) expected_bytes.push_back(int(count * sizeof(T)));
    const auto in = exchange_bytes(bytes, expected_bytes);
    std::vector<std::vector<T>> recv(size_);
    for (int r = 0; r < size_; ++r) {
      recv[r].resize(in[r].size() / sizeof(T));
      if (!in[r].empty()) std::memcpy(recv[r].data(), in[r].data(), in[r].size());
    }
    return recv;
  }

  // The fast path for exchanges repeated with the same counts (once per NLGS sweep): records
  // for all ranks in one array (rank 0's first), counts known on both sides, no copies.
  template <class T>
  void exchange_flat(const std::vector<T>& send, const std::vector<std::size_t>& send_counts, std::vector<T>& recv,
                     const std::vector<std::size_t>& recv_counts) const {
    static_assert(std::is_trivially_copyable_v<T>);
    std::size_t total = 0;
    for (std::size_t c : recv_counts) total += c;
    recv.resize(total);
    exchange_flat_bytes(send.data(), send_counts, recv.data(), recv_counts, sizeof(T));
  }

  // Every rank gets the concatenation of all ranks' vectors, in rank order.
  template <class T>
  std::vector<T> all_gather(const std::vector<T>& local) const {
    std::vector<std::vector<T>> send(size_, local);
    std::vector<T> all;
    for (const auto& part : exchange(send)) all.insert(all.end(), part.begin(), part.end());
    return all;
  }

  // ---- for the pore network and the pressure system (issue 12) ------------------------------
  // Concatenation in rank order of every rank's `local` records (one all-gather of the counts,
  // one of the records; up to 2^31 - 1 records in all, of any size). `offsets`, when given, gets
  // size() + 1 entries: rank r's records are [offsets[r], offsets[r + 1]) of the result.
  template <class T>
  std::vector<T> all_gather_records(const std::vector<T>& local, std::vector<std::size_t>* offsets = nullptr) const {
    static_assert(std::is_trivially_copyable_v<T>);
    std::vector<int> counts(size_);
    all_gather(int(local.size()), counts);
    std::vector<std::size_t> starts(size_ + 1, 0);
    for (int r = 0; r < size_; ++r) starts[r + 1] = starts[r] + std::size_t(counts[r]);
    std::vector<T> all(starts[size_]);
    all_gather_records_bytes(local.data(), sizeof(T), counts, starts, all.data());
    if (offsets) offsets->swap(starts);
    return all;
  }
  // The lowest rank whose `v` is true, size() when none is (one reduction).
  int lowest_rank(bool v) const;
  // `root`'s `s` to every rank.
  void broadcast(std::string& s, int root) const;
  // Element-wise maxima over ranks (exact in any order).
  void max(std::span<double> values) const;
  // MPI is initialised and not yet finalised (a Communicator can be made and used).
  static bool mpi_ready();
  // This process alone (MPI must be initialised): files every rank opens by itself, such as the
  // bridge table.
  static Communicator self();

 private:
  // expected_bytes empty: the counts are exchanged first.
  void broadcast_bytes(void* data, std::size_t bytes, int root = 0) const;
  void exchange_flat_bytes(const void* send, const std::vector<std::size_t>& send_counts, void* recv,
                           const std::vector<std::size_t>& recv_counts, std::size_t record) const;
  std::vector<std::vector<char>> exchange_bytes(const std::vector<std::vector<char>>& send,
                                                const std::vector<int>& expected_bytes) const;
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;

  // ---- for the pore network and the pressure system (issue 12) ------------------------------
  // counts[r] records of `record` bytes from rank r to all + starts[r] records.
  void all_gather_records_bytes(const void* local, std::size_t record, const std::vector<int>& counts,
                                const std::vector<std::size_t>& starts, void* all) const;
};

}  // namespace wetcd::parallel
