// Stage 1, events: the spec's own events and the script's, and the actions they take on the world.
#include "engine/sim/game_loop.hpp"

#include <stdexcept>

#include "engine/sim/ballistics.hpp"

namespace rvs::engine {

int GameLoop::imu_freeze(double duration, const std::string& name) {
  imu_frozen_until_ = std::max(imu_frozen_until_, time() + duration);
  imu_.freeze_until(imu_frozen_until_);
  return record_event("imu_freeze", name, time() + duration);
}

int GameLoop::depth_holes(const DepthHoles& holes, double duration, const std::string& name) {
  holes_ = holes;
  holes_until_ = time() + duration;
  return record_event("depth_holes", name, time() + duration);
}

// The spec's own events, then the script's (which may fire more through SimulationControl).
void GameLoop::events_stage(double t) {
  auto due = [&](double te) { return std::llround(te / kPhysicsDt) == tick_; };
  for (const auto& th : spec_.throws) {
    if (due(th.t)) throw_ball(th, "");
  }
  for (const auto& p : spec_.pushes) {
    if (due(p.t)) push(p.force, "");
  }
  for (const auto& s : spec_.spins) {
    if (due(s.t)) spin(s.body_delta_omega, "");
  }
  if (script_) script_->on_tick(t, *this);
}

int GameLoop::record_event(const char* kind, const std::string& name, double t_end) {
  const double t = time();
  events_.push_back({static_cast<int>(events_.size()) + 1, kind, name, t, t_end});
  record_.last_event_end = std::max(record_.last_event_end, t_end);
  return events_.back().index;
}

int GameLoop::throw_ball(const ThrowSpec& th, const std::string& name) {
  BallSpec ball = th.ball;
  ball.world_p = th.world_from;
  if (th.at_drone) {
    ball.world_v = aim_throw(th.world_from, drone_position(), th.speed, flight_of(ball));
  } else {
    ball.world_v = th.world_velocity;
  }
  const int id = world_.spawn_ball(ball);
  collision_.add_ball(id, ball.radius);
  thrown_.push_back(id);
  thrown_touching_.push_back(0);
  ball_radius_[id] = ball.radius;
  if (video_) video_->slow_down_from(time());
  const int event = record_event("throw", name, time());
  throws_.push_back({event, name, time(), ball, world_.quadrotor_state().world_T_body, id});
  return event;
}

int GameLoop::push(const ForceDisturbance& force, const std::string& name) {
  if (!world_.apply_force(force)) throw std::invalid_argument(too_many_disturbances());
  return record_event("push", name, time() + force.duration);
}

int GameLoop::spin(const Eigen::Vector3d& body_delta_omega, const std::string& name) {
  world_.apply_rate_impulse(body_delta_omega);
  return record_event("spin", name, time());
}

int GameLoop::torque(const TorqueDisturbance& torque, const std::string& name) {
  if (!world_.apply_torque(torque)) throw std::invalid_argument(too_many_disturbances());
  return record_event("torque", name, time() + torque.duration);
}

int GameLoop::dropout(int index, double duration, const std::string& name) {
  hidden_until_.resize(spec_.targets.size(), 0.0);
  for (std::size_t i = 0; i < hidden_until_.size(); ++i) {
    if (index < 0 || static_cast<std::size_t>(index) == i) hidden_until_[i] = std::max(hidden_until_[i], time() + duration);
  }
  // Ends when the target shows again: "recovered within T of the dropout" counts from there.
  return record_event("dropout", name, time() + duration);
}

int GameLoop::wind(const Eigen::Vector3d& world_force, double duration, const std::string& name) {
  ForceDisturbance f;
  f.force = world_force;
  f.frame = Frame::kWorld;
  f.duration = duration > 0.0 ? duration : spec_.duration - time() + 1.0;  // steady: past the end
  if (!world_.apply_force(f)) throw std::invalid_argument(too_many_disturbances());
  return record_event("wind", name, time() + std::min(f.duration, spec_.duration - time()));
}

std::string GameLoop::too_many_disturbances() {
  return "more than " + std::to_string(PhysicsWorld::kMaxDisturbances) +
         " pushes/torques/winds at once: let some end first";
}

}  // namespace rvs::engine
