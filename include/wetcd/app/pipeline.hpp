#pragma once
// A time step is an ordered list of stages that the scene assembles; each stage times itself
// (and is a PETSc log stage, so that -log_view shows the same split).
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "wetcd/app/state.hpp"

namespace wetcd {

class Stage {
 public:
  virtual ~Stage() = default;
  virtual std::string name() const = 0;
  virtual void run(SimulationState& state) = 0;
};

class Pipeline {
 public:
  void add(std::unique_ptr<Stage> stage);
  // Puts `stage` right after the stage called `name` (which must exist).
  void insert_after(const std::string& name, std::unique_ptr<Stage> stage);
  bool has(const std::string& name) const;
  void run(SimulationState& state);
  // The same, calling after_stage(state, stage name) after each stage (the non-finite guard);
  // its time is reported as the entry "finite_check" of timings().
  void run(SimulationState& state, const std::function<void(const SimulationState&, const std::string&)>& after_stage);
  std::vector<std::string> stage_names() const;
  // Seconds spent in each stage so far, in pipeline order.
  std::vector<std::pair<std::string, double>> timings() const;

 private:
  struct Entry {
    std::unique_ptr<Stage> stage;
    double seconds = 0;
    int petsc_stage = -1;
  };
  std::vector<Entry> entries_;
  double check_seconds_ = 0;
};

}  // namespace wetcd
