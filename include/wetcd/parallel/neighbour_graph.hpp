#pragma once
// The ranks a rank exchanges ghosts with: the owners of the bins next to its own bins (the 3x3x3
// block of each of its bins). The bin adjacency is symmetric, so a partner in one direction is a
// partner in the other, and every rank derives its list from the bin ownership alone (the same
// on every rank) without communication. The list, in ascending rank order, is an MPI distributed
// graph (MPI_Dist_graph_create_adjacent, no reordering), and the ghost exchanges go through
// MPI_Neighbor_alltoall(v) on it: per-rank cost by the partners, not by the rank count. The
// records arrive per partner in ascending rank order, as an all-to-all over all ranks delivers
// them, so the two routings give bitwise the same results.
//
// Routing::AllToAll keeps every other rank as a partner and routes through MPI_Alltoall(v) over
// the whole communicator (scene key parallel.exchange: all_to_all): the reference the neighbour
// routing is tested against, and the fallback for a migration to a rank that is not a partner.
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <vector>

#include <mpi.h>

#include "wetcd/parallel/communicator.hpp"
#include "wetcd/parallel/decomposition.hpp"

namespace wetcd::parallel {

// Integer counters of what a rank sent: one message per partner addressed by an exchange (an
// all-to-all addresses every other rank), bytes of payload (counts exchanged first included).
struct Traffic {
  std::uint64_t messages = 0, bytes = 0;
};

class NeighbourGraph {
 public:
  enum class Routing { Neighbour, AllToAll };
  explicit NeighbourGraph(const Communicator& comm) : comm_(comm) {}
  ~NeighbourGraph();
  NeighbourGraph(const NeighbourGraph&) = delete;
  NeighbourGraph& operator=(const NeighbourGraph&) = delete;

  void set_routing(Routing r) { routing_ = r; }
  Routing routing() const { return routing_; }
  // The partners under `d`'s present bin ownership; collective (creates the graph communicator).
  void build(const Decomposition& d);
  bool built_for(const Decomposition& d) const { return built_ && revision_ == d.revision(); }
  // The partners, ascending; a partner's position in this list is its slot.
  const std::vector<int>& partners() const { return partners_; }
  std::size_t size() const { return partners_.size(); }
  // The slot of `rank`, -1 where it is no partner.
  int slot(int rank) const { return slot_[std::size_t(rank)]; }

  // Records to every partner in one array (slot 0's first), counts known on both sides; no
  // allocation once the buffers have grown. Collective over the partners.
  template <class T>
  void exchange_flat(const std::vector<T>& send, const std::vector<std::size_t>& send_counts, std::vector<T>& recv,
                     const std::vector<std::size_t>& recv_counts, Traffic& traffic) {
    static_assert(std::is_trivially_copyable_v<T>);
    std::size_t total = 0;
    for (std::size_t c : recv_counts) total += c;
    recv.resize(total);
    exchange_flat_bytes(send.data(), send_counts, recv.data(), recv_counts, sizeof(T), traffic);
  }
  // send[s] to partner s; returns recv[s] from partner s. The counts go first (one integer per
  // partner). Collective over the partners.
  template <class T>
  std::vector<std::vector<T>> exchange(const std::vector<std::vector<T>>& send, Traffic& traffic) {
    static_assert(std::is_trivially_copyable_v<T>);
    const std::size_t n = partners_.size();
    std::vector<std::size_t> send_counts(n), recv_counts(n);
    std::vector<T> flat;
    for (std::size_t s = 0; s < n; ++s) {
      send_counts[s] = send[s].size();
      flat.insert(flat.end(), send[s].begin(), send[s].end());
    }
    exchange_counts(send_counts, recv_counts, traffic);
    std::vector<T> in;
    exchange_flat(flat, send_counts, in, recv_counts, traffic);
    std::vector<std::vector<T>> recv(n);
    std::size_t at = 0;
    for (std::size_t s = 0; s < n; ++s) {
      recv[s].assign(in.begin() + std::ptrdiff_t(at), in.begin() + std::ptrdiff_t(at + recv_counts[s]));
      at += recv_counts[s];
    }
    return recv;
  }

 private:
  void free_graph();
  void exchange_counts(const std::vector<std::size_t>& send_counts, std::vector<std::size_t>& recv_counts,
                       Traffic& traffic);
  void exchange_flat_bytes(const void* send, const std::vector<std::size_t>& send_counts, void* recv,
                           const std::vector<std::size_t>& recv_counts, std::size_t record, Traffic& traffic);
  const Communicator& comm_;
  Routing routing_ = Routing::Neighbour;
  MPI_Comm graph_ = MPI_COMM_NULL;  // owned: freed on rebuild and destruction
  bool built_ = false;
  std::uint64_t revision_ = 0;
  std::vector<int> partners_, slot_;
  std::vector<int> sc_, rc_, sd_, rd_;  // MPI counts and displacements, reused
};

}  // namespace wetcd::parallel
