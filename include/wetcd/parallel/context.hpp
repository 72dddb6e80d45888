#pragma once
// What the stages of a step share across ranks: the communicator, the decomposition and the
// ghost layer. On one rank every exchange is a no-op.
#include <cstdint>

#include "wetcd/parallel/communicator.hpp"
#include "wetcd/parallel/decomposition.hpp"
#include "wetcd/parallel/ghost_layer.hpp"

namespace wetcd::parallel {

struct Context {
  Context(MPI_Comm c, const Domain& domain, double bin_edge) : comm(c), decomposition(domain, bin_edge, comm), ghosts(comm) {}
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  Communicator comm;
  Decomposition decomposition;
  GhostLayer ghosts;
  double imbalance_threshold = 1.2;  // repartition when max load / mean load exceeds it
  std::uint64_t rebalance_every = 50;  // steps between imbalance checks
  double last_imbalance = 1.0;
};

}  // namespace wetcd::parallel
