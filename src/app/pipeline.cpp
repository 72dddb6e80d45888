#include "wetcd/app/pipeline.hpp"

#include <chrono>

#include <petscsys.h>

namespace wetcd {

void Pipeline::add(std::unique_ptr<Stage> stage) {
  Entry e;
  PetscBool up = PETSC_FALSE;
  PetscInitialized(&up);
  if (up) {
    PetscLogStage id;
    PetscLogStageRegister(stage->name().c_str(), &id);
    e.petsc_stage = id;
  }
  e.stage = std::move(stage);
  entries_.push_back(std::move(e));
}

void Pipeline::insert_after(const std::string& name, std::unique_ptr<Stage> stage) {
  add(std::move(stage));
  Entry e = std::move(entries_.back());
  entries_.pop_back();
  auto at = entries_.begin();
  while (at != entries_.end() && at->stage->name() != name) ++at;
  entries_.insert(at == entries_.end() ? at : at + 1, std::move(e));
}

bool Pipeline::has(const std::string& name) const {
  for (const auto& e : entries_)
    if (e.stage->name() == name) return true;
  return false;
}

void Pipeline::run(SimulationState& state) {
  for (auto& e : entries_) {
    if (e.petsc_stage >= 0) PetscLogStagePush(e.petsc_stage);
    const auto t0 = std::chrono::steady_clock::now();
    e.stage->run(state);
    e.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (e.petsc_stage >= 0) PetscLogStagePop();
  }
}

std::vector<std::string> Pipeline::stage_names() const {
  std::vector<std::string> names;
  for (const auto& e : entries_) names.push_back(e.stage->name());
  return names;
}

std::vector<std::pair<std::string, double>> Pipeline::timings() const {
  std::vector<std::pair<std::string, double>> t;
  for (const auto& e : entries_) t.emplace_back(e.stage->name(), e.seconds);
  return t;
}

}  // namespace wetcd
