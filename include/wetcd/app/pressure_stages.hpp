#pragma once
// The stage of the pressure-controlled liquid model (chapter Sec. 3.4): after the dry step, the
// pore network's liquid advances by one time step (PressureImbibition). On a runtime failure the
// liquid state of the step's start is put back, so the checkpoint written then is consistent.
#include <memory>

#include "wetcd/app/pipeline.hpp"
#include "wetcd/pores/imbibition.hpp"

namespace wetcd {

class PoreLiquidUpdate : public Stage {
 public:
  explicit PoreLiquidUpdate(std::shared_ptr<pores::PressureImbibition> model) : model_(std::move(model)) {}
  std::string name() const override { return "pore_liquid"; }
  void run(SimulationState& s) override;

 private:
  std::shared_ptr<pores::PressureImbibition> model_;
  // the step's start, reused every step
  std::vector<pores::PoreState> saved_state_;
  std::vector<double> saved_content_, saved_pressure_;
};

}  // namespace wetcd
