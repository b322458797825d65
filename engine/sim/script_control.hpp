// SimulationControl as the game loop implements it: queries read the loop's state; actions check
// what is asked, number it as an event and queue it as a command (commands.hpp) for the events
// stage. The script holds this object and nothing else of the run.
#pragma once

#include "engine/sim/simulation.hpp"

namespace rvs::engine {

class GameLoop;

class ScriptControl final : public SimulationControl {
 public:
  explicit ScriptControl(GameLoop& loop) : loop_(loop) {}

  double time() const override;
  Eigen::Vector3d drone_position() const override;
  Eigen::Vector3d drone_velocity() const override;
  double clearance() const override;

  int throw_ball(const ThrowSpec& spec, const std::string& name) override;
  ThrowPreview preview_throw(const ThrowSpec& spec) const override;
  int push(const ForceDisturbance& force, const std::string& name) override;
  int spin(const Eigen::Vector3d& body_delta_omega, const std::string& name) override;
  int torque(const TorqueDisturbance& torque, const std::string& name) override;
  int dropout(int index, double duration, const std::string& name) override;
  int wind(const Eigen::Vector3d& world_force, double duration, const std::string& name) override;
  int imu_freeze(double duration, const std::string& name) override;
  int depth_holes(const DepthHoles& holes, double duration, const std::string& name) override;

 private:
  BallSpec launched(const ThrowSpec& th) const;  // the ball as it leaves the hand now

  GameLoop& loop_;
};

}  // namespace rvs::engine
