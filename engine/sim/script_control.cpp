#include "engine/sim/script_control.hpp"

#include <algorithm>

#include "engine/sim/ballistics.hpp"
#include "engine/sim/game_loop.hpp"

namespace rvs::engine {

double ScriptControl::time() const { return loop_.time(); }
Eigen::Vector3d ScriptControl::drone_position() const { return loop_.drone_position(); }
Eigen::Vector3d ScriptControl::drone_velocity() const { return loop_.drone_velocity(); }
double ScriptControl::clearance() const { return loop_.clearance(); }

BallSpec ScriptControl::launched(const ThrowSpec& th) const {
  BallSpec ball = th.ball;
  ball.world_p = th.world_from;
  ball.world_v = th.at_drone ? aim_throw(th.world_from, drone_position(), th.speed, flight_of(ball)) : th.world_velocity;
  return ball;
}

int ScriptControl::throw_ball(const ThrowSpec& th, const std::string& name) {
  return loop_.schedule("throw", name, time(), ThrowCommand{launched(th)});
}

ThrowPreview ScriptControl::preview_throw(const ThrowSpec& th) const {
  const UndisturbedFlight flight = loop_.counterfactual(launched(th), loop_.time(), loop_.drone_pose());
  return {flight.miss_m, flight.in_view_closing_s};
}

int ScriptControl::push(const ForceDisturbance& force, const std::string& name) {
  return loop_.schedule("push", name, time() + force.duration, ForceCommand{force});
}

int ScriptControl::spin(const Eigen::Vector3d& body_delta_omega, const std::string& name) {
  return loop_.schedule("spin", name, time(), SpinCommand{body_delta_omega});
}

int ScriptControl::torque(const TorqueDisturbance& torque, const std::string& name) {
  return loop_.schedule("torque", name, time() + torque.duration, TorqueCommand{torque});
}

// Ends when the target shows again: "recovered within T of the dropout" counts from there.
int ScriptControl::dropout(int index, double duration, const std::string& name) {
  return loop_.schedule("dropout", name, time() + duration, DropoutCommand{index, time() + duration});
}

int ScriptControl::wind(const Eigen::Vector3d& world_force, double duration, const std::string& name) {
  const double left = loop_.duration() - time();
  ForceDisturbance f;
  f.force = world_force;
  f.frame = Frame::kWorld;
  f.duration = duration > 0.0 ? duration : left + 1.0;  // steady: past the end of the run
  return loop_.schedule("wind", name, time() + std::min(f.duration, left), ForceCommand{f});
}

int ScriptControl::imu_freeze(double duration, const std::string& name) {
  return loop_.schedule("imu_freeze", name, time() + duration, ImuFreezeCommand{time() + duration});
}

int ScriptControl::depth_holes(const DepthHoles& holes, double duration, const std::string& name) {
  return loop_.schedule("depth_holes", name, time() + duration, DepthHolesCommand{holes, time() + duration});
}

}  // namespace rvs::engine
