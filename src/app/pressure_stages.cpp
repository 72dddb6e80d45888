#include "wetcd/app/pressure_stages.hpp"

#include "wetcd/core/errors.hpp"

namespace wetcd {

void PoreLiquidUpdate::run(SimulationState& s) {
  saved_state_ = model_->state();
  saved_content_ = model_->content();
  saved_pressure_ = model_->pressure();
  const double inflow = model_->reservoir_inflow();
  try {
    model_->step(s.dt);
  } catch (const RuntimeFailure&) {
    model_->restore(saved_state_, saved_content_, saved_pressure_, inflow);
    throw;
  }
}

}  // namespace wetcd
