// Stage 4, actuate: a new command (at the control rate) reaches the flight controller; its rate
// loop, mixer and motors turn the command into forces on the airframe for this tick.
#include "engine/sim/game_loop.hpp"

namespace rvs::engine {

void GameLoop::actuate_stage() {
  if (command_due_) plant_.set_command(pending_command_);
  plant_.step(&world_);
}

}  // namespace rvs::engine
