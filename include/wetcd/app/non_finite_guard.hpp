#pragma once
// Catches a non-finite value (NaN or infinity) in the step's state right after the stage that
// made it: the run then stops with a message that names the quantity, the grain or pair (global
// ids), the step and the stage, instead of failing later on a value derived from it.
//
// The check is a vectorisable pass over each array (0 * x stays 0 unless x is not finite); only
// when a pass finds something is the first offender looked up. One reduction per stage.
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "wetcd/app/state.hpp"
#include "wetcd/parallel/communicator.hpp"

namespace wetcd {

// The index of the first value that is NaN or infinite; values.size() when all are finite.
std::size_t first_non_finite(std::span<const double> values);

// A quantity outside SimulationState that a stage owns (for example the pore liquid): `find`
// returns "" or a description of the first non-finite value, e.g. "pressure of pore cell 12".
using ExtraFiniteCheck = std::function<std::string()>;

class NonFiniteGuard {
 public:
  explicit NonFiniteGuard(const parallel::Communicator& comm) : comm_(comm) {}
  void add(ExtraFiniteCheck check) { extra_.push_back(std::move(check)); }
  // Collective. Throws RuntimeFailure naming what is not finite after `stage` of step s.step + 1.
  void check(const SimulationState& s, const std::string& stage) const;
  // This rank's first non-finite value, or "" (not collective).
  std::string find(const SimulationState& s) const;

 private:
  const parallel::Communicator& comm_;
  std::vector<ExtraFiniteCheck> extra_;
};

}  // namespace wetcd
