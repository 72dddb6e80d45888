#include "wetcd/parallel/chained_sum.hpp"

#include <mpi.h>

namespace wetcd::parallel {

namespace {
constexpr int kChainTag = 7301;  // (only these messages travel point to point on this communicator)
}

void receive_running_sums(const Communicator& comm, std::span<double> values) {
  if (comm.rank() == 0 || values.empty()) return;
  MPI_Recv(values.data(), int(values.size()), MPI_DOUBLE, comm.rank() - 1, kChainTag, comm.comm(), MPI_STATUS_IGNORE);
}

void pass_running_sums(const Communicator& comm, std::span<double> values) {
  if (comm.size() == 1 || values.empty()) return;
  if (comm.rank() + 1 < comm.size())
    MPI_Send(values.data(), int(values.size()), MPI_DOUBLE, comm.rank() + 1, kChainTag, comm.comm());
  MPI_Bcast(values.data(), int(values.size()), MPI_DOUBLE, comm.size() - 1, comm.comm());
}

}  // namespace wetcd::parallel
