#include "wetcd/parallel/mpi_scope.hpp"

#include <mpi.h>

#include "wetcd/parallel/communicator.hpp"

namespace wetcd::parallel {

MpiScope::MpiScope() {
  if (!Communicator::mpi_ready()) {
    MPI_Init(nullptr, nullptr);
    mine_ = true;
  }
}

MpiScope::~MpiScope() {
  if (mine_) MPI_Finalize();
}

}  // namespace wetcd::parallel
