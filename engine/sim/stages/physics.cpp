// Stage 5, physics: Bullet steps the world by one tick; the IMU samples the new state at its own
// rate and hands the sample to the flight computer.
#include "engine/sim/game_loop.hpp"

namespace rvs::engine {

void GameLoop::physics_stage() {
  world_.step();
  ++tick_;
  ImuSample sample;
  if (imu_.step(imu_truth(), &sample)) onboard_->on_imu(sample);
}

}  // namespace rvs::engine
