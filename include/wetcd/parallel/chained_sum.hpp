#pragma once
// Sums that must come out bitwise as one loop over all rows in order, while the rows are spread
// over the ranks in that order (rank r's rows follow rank r - 1's: a state file read in blocks,
// io::StateRows::Blocks). Floating-point addition is not associative, so partial sums added
// in rank order would differ in the last bits from the loop over all rows; instead each rank
// continues the running sums of the rank before it. P - 1 messages in a chain and one
// broadcast: for the set-up, not for steps.
#include <span>

#include "wetcd/parallel/communicator.hpp"

namespace wetcd::parallel {

// The halves of chained_sum: from rank - 1 (nothing on rank 0); to rank + 1, then the last
// rank's values to every rank.
void receive_running_sums(const Communicator& comm, std::span<double> values);
void pass_running_sums(const Communicator& comm, std::span<double> values);

// `values` holds the sums' starting values on rank 0 (ignored on the others). add(values) adds
// this rank's terms, in its rows' order, to the running sums; every rank gets the totals.
template <class Add>
void chained_sum(const Communicator& comm, std::span<double> values, Add add) {
  receive_running_sums(comm, values);
  add(values);
  pass_running_sums(comm, values);
}

}  // namespace wetcd::parallel
