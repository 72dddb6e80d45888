#include "wetcd/parallel/communicator.hpp"

#include <algorithm>
#include <chrono>
#include <thread>
#include <limits>

#include "wetcd/core/errors.hpp"

namespace wetcd::parallel {

Communicator::Communicator(MPI_Comm comm) : comm_(comm) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
}

void Communicator::sum(std::span<double> values) const {
  if (size_ == 1) return;
  const int n = int(values.size());
  std::vector<double> all(std::size_t(n) * size_);
  MPI_Allgather(values.data(), n, MPI_DOUBLE, all.data(), n, MPI_DOUBLE, comm_);
  for (int k = 0; k < n; ++k) {
    double s = 0;
    for (int r = 0; r < size_; ++r) s += all[std::size_t(r) * n + k];
    values[k] = s;
  }
}

double Communicator::sum(double v) const {
  sum(std::span<double>(&v, 1));
  return v;
}

std::uint64_t Communicator::sum(std::uint64_t v) const {
  if (size_ == 1) return v;
  std::uint64_t out = 0;
  MPI_Allreduce(&v, &out, 1, MPI_UINT64_T, MPI_SUM, comm_);
  return out;
}

double Communicator::max(double v) const {
  if (size_ == 1) return v;
  double out = 0;
  MPI_Allreduce(&v, &out, 1, MPI_DOUBLE, MPI_MAX, comm_);
  return out;
}

std::uint64_t Communicator::max(std::uint64_t v) const {
  if (size_ == 1) return v;
  std::uint64_t out = 0;
  MPI_Allreduce(&v, &out, 1, MPI_UINT64_T, MPI_MAX, comm_);
  return out;
}

std::uint64_t Communicator::exclusive_sum(std::uint64_t v) const {
  std::uint64_t out = 0;
  MPI_Exscan(&v, &out, 1, MPI_UINT64_T, MPI_SUM, comm_);
  return rank_ == 0 ? 0 : out;  // MPI_Exscan leaves rank 0's result undefined
}

void Communicator::barrier() const { MPI_Barrier(comm_); }

void Communicator::sleeping_barrier() const {
  if (size_ <= 1) return;
  MPI_Request request;
  MPI_Ibarrier(comm_, &request);
  for (int done = 0;;) {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

void Communicator::broadcast_bytes(void* data, std::size_t bytes, int root) const {
  if (size_ <= 1) return;
  // MPI counts are int: 1 GiB pieces, so that a buffer of any size goes whole.
  constexpr std::size_t kPiece = std::size_t(1) << 30;
  auto* bytes_at = static_cast<unsigned char*>(data);
  for (std::size_t done = 0; done < bytes; done += kPiece)
    MPI_Bcast(bytes_at + done, int(std::min(kPiece, bytes - done)), MPI_BYTE, root, comm_);
}

void Communicator::exchange_flat_bytes(const void* send, const std::vector<std::size_t>& send_counts, void* recv,
                                       const std::vector<std::size_t>& recv_counts, std::size_t record) const {
  std::vector<int> sc(size_), rc(size_), sd(size_), rd(size_);
  int so = 0, ro = 0;
  for (int r = 0; r < size_; ++r) {
    sc[r] = int(send_counts[r] * record);
    rc[r] = int(recv_counts[r] * record);
    sd[r] = so;
    rd[r] = ro;
    so += sc[r];
    ro += rc[r];
  }
  MPI_Alltoallv(send, sc.data(), sd.data(), MPI_BYTE, recv, rc.data(), rd.data(), MPI_BYTE, comm_);
}

void Communicator::broadcast(std::string& s) const {
  std::uint64_t size = s.size();
  broadcast(&size, 1);
  s.resize(size);
  broadcast(s.data(), size);
}

std::string Communicator::first_non_empty(const std::string& mine) const {
  if (size_ == 1) return mine;
  if (!any(!mine.empty())) return {};  // the common case: one small reduction, no allocation
  std::vector<int> has(size_);
  all_gather(mine.empty() ? 0 : 1, has);
  int root = 0;
  while (root < size_ && has[root] == 0) ++root;
  if (root == size_) return {};
  std::string s = mine;
  std::uint64_t size = s.size();
  broadcast_bytes(&size, sizeof size, root);
  s.resize(size);
  broadcast_bytes(s.data(), size, root);
  return s;
}

bool Communicator::any(bool v) const {
  if (size_ == 1) return v;
  int in = v ? 1 : 0, out = 0;
  MPI_Allreduce(&in, &out, 1, MPI_INT, MPI_LOR, comm_);
  return out != 0;
}

std::vector<std::vector<char>> Communicator::exchange_bytes(const std::vector<std::vector<char>>& send,
                                                          const std::vector<int>& expected_bytes) const {
  std::vector<int> send_counts(size_), recv_counts(size_), send_displs(size_), recv_displs(size_);
  for (int r = 0; r < size_; ++r) send_counts[r] = int(send[r].size());
  if (expected_bytes.empty()) MPI_Alltoall(send_counts.data(), 1, MPI_INT, recv_counts.data(), 1, MPI_INT, comm_);
  else recv_counts = expected_bytes;
  int total_send = 0, total_recv = 0;
  for (int r = 0; r < size_; ++r) {
    send_displs[r] = total_send;
    recv_displs[r] = total_recv;
    total_send += send_counts[r];
    total_recv += recv_counts[r];
  }
  std::vector<char> out(std::max(total_send, 1)), in(std::max(total_recv, 1));
  for (int r = 0; r < size_; ++r) std::copy(send[r].begin(), send[r].end(), out.begin() + send_displs[r]);
  MPI_Alltoallv(out.data(), send_counts.data(), send_displs.data(), MPI_CHAR, in.data(), recv_counts.data(),
                recv_displs.data(), MPI_CHAR, comm_);
  std::vector<std::vector<char>> recv(size_);
  for (int r = 0; r < size_; ++r)
    recv[r].assign(in.begin() + recv_displs[r], in.begin() + recv_displs[r] + recv_counts[r]);
  return recv;
}

void Communicator::all_gather(std::span<const double> local, std::span<double> all, const std::vector<int>& counts,
                              const std::vector<int>& displacements) const {
  MPI_Allgatherv(local.data(), int(local.size()), MPI_DOUBLE, all.data(), counts.data(), displacements.data(),
                 MPI_DOUBLE, comm_);
}

void Communicator::all_gather(int local, std::span<int> all) const {
  MPI_Allgather(&local, 1, MPI_INT, all.data(), 1, MPI_INT, comm_);
}

// ---- for the pore network and the pressure system (issue 12) --------------------------------

void Communicator::all_gather_records_bytes(const void* local, std::size_t record, const std::vector<int>& counts,
                                            const std::vector<std::size_t>& starts, void* all) const {
  const std::size_t total = starts[size_];
  if (total > std::size_t(std::numeric_limits<int>::max()))
    throw RuntimeFailure("Communicator::all_gather_records: more than 2^31 - 1 records");
  if (size_ == 1) {
    if (total > 0) std::memcpy(all, local, total * record);
    return;
  }
  // One MPI element per record: the counts and displacements stay ints for 2^31 - 1 records of
  // any size, not 2^31 - 1 bytes.
  MPI_Datatype type;
  MPI_Type_contiguous(int(record), MPI_BYTE, &type);
  MPI_Type_commit(&type);
  std::vector<int> displacements(size_);
  for (int r = 0; r < size_; ++r) displacements[r] = int(starts[r]);
  MPI_Allgatherv(local, counts[rank_], type, all, counts.data(), displacements.data(), type, comm_);
  MPI_Type_free(&type);
}

int Communicator::lowest_rank(bool v) const {
  if (size_ == 1) return v ? 0 : size_;
  int mine = v ? rank_ : size_, lowest = size_;
  MPI_Allreduce(&mine, &lowest, 1, MPI_INT, MPI_MIN, comm_);
  return lowest;
}

void Communicator::broadcast(std::string& s, int root) const {
  std::uint64_t size = s.size();
  broadcast_bytes(&size, sizeof size, root);
  s.resize(size);
  broadcast_bytes(s.data(), size, root);
}

void Communicator::max(std::span<double> values) const {
  if (size_ == 1 || values.empty()) return;
  MPI_Allreduce(MPI_IN_PLACE, values.data(), int(values.size()), MPI_DOUBLE, MPI_MAX, comm_);
}

bool Communicator::mpi_ready() {
  int initialized = 0, finalized = 0;
  MPI_Initialized(&initialized);
  MPI_Finalized(&finalized);
  return initialized && !finalized;
}

Communicator Communicator::self() { return Communicator(MPI_COMM_SELF); }

}  // namespace wetcd::parallel
