#include "wetcd/parallel/neighbour_graph.hpp"

#include <algorithm>

namespace wetcd::parallel {

NeighbourGraph::~NeighbourGraph() { free_graph(); }

void NeighbourGraph::free_graph() {
  // Not after MPI_Finalize (a Context that outlives the MPI scope): the graph is gone with MPI.
  if (graph_ != MPI_COMM_NULL && Communicator::mpi_ready()) MPI_Comm_free(&graph_);
  graph_ = MPI_COMM_NULL;
}

void NeighbourGraph::build(const Decomposition& d) {
  const int P = comm_.size(), me = comm_.rank();
  partners_.clear();
  if (routing_ == Routing::AllToAll) {
    for (int r = 0; r < P; ++r)
      if (r != me) partners_.push_back(r);
  } else {
    // Every rank holds the whole ownership: its partners need no communication.
    std::vector<char> partner(std::size_t(P), 0);
    const BinGrid& grid = d.grid();
    for (std::uint32_t b = 0; b < grid.bins(); ++b) {
      if (d.owner(b) != me) continue;
      for (std::uint32_t q : grid.neighbours(b)) partner[std::size_t(d.owner(q))] = 1;
    }
    for (int r = 0; r < P; ++r)
      if (partner[std::size_t(r)] && r != me) partners_.push_back(r);
  }
  slot_.assign(std::size_t(P), -1);
  for (std::size_t s = 0; s < partners_.size(); ++s) slot_[std::size_t(partners_[s])] = int(s);
  free_graph();
  if (routing_ == Routing::Neighbour && P > 1) {
    // The same list as sources and destinations (the adjacency is symmetric); reorder = 0 keeps
    // the ranks, so the partners' order is ascending rank order.
    const int n = int(partners_.size());
    MPI_Dist_graph_create_adjacent(comm_.comm(), n, partners_.data(), MPI_UNWEIGHTED, n, partners_.data(),
                                   MPI_UNWEIGHTED, MPI_INFO_NULL, 0, &graph_);
  }
  built_ = true;
  revision_ = d.revision();
}

void NeighbourGraph::exchange_counts(const std::vector<std::size_t>& send_counts,
                                     std::vector<std::size_t>& recv_counts, Traffic& traffic) {
  const std::size_t n = partners_.size();
  recv_counts.assign(n, 0);
  traffic.messages += n;
  traffic.bytes += n * sizeof(int);
  if (routing_ == Routing::AllToAll) {
    const int P = comm_.size();
    std::vector<int> out(std::size_t(P), 0), in(std::size_t(P), 0);
    for (std::size_t s = 0; s < n; ++s) out[std::size_t(partners_[s])] = int(send_counts[s]);
    MPI_Alltoall(out.data(), 1, MPI_INT, in.data(), 1, MPI_INT, comm_.comm());
    for (std::size_t s = 0; s < n; ++s) recv_counts[s] = std::size_t(in[std::size_t(partners_[s])]);
    return;
  }
  if (graph_ == MPI_COMM_NULL) return;
  std::vector<int> out(n + 1, 0), in(n + 1, 0);  // + 1: never a null buffer for a rank without partners
  for (std::size_t s = 0; s < n; ++s) out[s] = int(send_counts[s]);
  MPI_Neighbor_alltoall(out.data(), 1, MPI_INT, in.data(), 1, MPI_INT, graph_);
  for (std::size_t s = 0; s < n; ++s) recv_counts[s] = std::size_t(in[s]);
}

void NeighbourGraph::exchange_flat_bytes(const void* send, const std::vector<std::size_t>& send_counts, void* recv,
                                         const std::vector<std::size_t>& recv_counts, std::size_t record,
                                         Traffic& traffic) {
  const std::size_t n = partners_.size();
  traffic.messages += n;
  for (std::size_t s = 0; s < n; ++s) traffic.bytes += send_counts[s] * record;
  // A zero-length exchange needs no valid buffer, but MPI may still read the pointer.
  static char none = 0;
  const void* out = send ? send : &none;
  void* in = recv ? recv : &none;
  if (routing_ == Routing::AllToAll) {
    // Over all ranks, in rank order: this rank's own block is empty.
    const int P = comm_.size();
    sc_.assign(std::size_t(P), 0), rc_.assign(std::size_t(P), 0);
    sd_.assign(std::size_t(P), 0), rd_.assign(std::size_t(P), 0);
    for (std::size_t s = 0; s < n; ++s) {
      sc_[std::size_t(partners_[s])] = int(send_counts[s] * record);
      rc_[std::size_t(partners_[s])] = int(recv_counts[s] * record);
    }
    int so = 0, ro = 0;
    for (int r = 0; r < P; ++r) {
      sd_[std::size_t(r)] = so, rd_[std::size_t(r)] = ro;
      so += sc_[std::size_t(r)], ro += rc_[std::size_t(r)];
    }
    MPI_Alltoallv(out, sc_.data(), sd_.data(), MPI_BYTE, in, rc_.data(), rd_.data(), MPI_BYTE, comm_.comm());
    return;
  }
  if (graph_ == MPI_COMM_NULL) return;
  sc_.assign(n + 1, 0), rc_.assign(n + 1, 0), sd_.assign(n + 1, 0), rd_.assign(n + 1, 0);
  int so = 0, ro = 0;
  for (std::size_t s = 0; s < n; ++s) {
    sc_[s] = int(send_counts[s] * record), rc_[s] = int(recv_counts[s] * record);
    sd_[s] = so, rd_[s] = ro;
    so += sc_[s], ro += rc_[s];
  }
  MPI_Neighbor_alltoallv(out, sc_.data(), sd_.data(), MPI_BYTE, in, rc_.data(), rd_.data(), MPI_BYTE, graph_);
}

}  // namespace wetcd::parallel
