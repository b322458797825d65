// Stage 1, events: the spec's own events and the script's become commands (numbered in the order
// they were asked for), then the commands are applied to the world, in that order.
#include "engine/sim/game_loop.hpp"

#include <algorithm>
#include <cassert>
#include <stdexcept>

namespace rvs::engine {

void GameLoop::events_stage(double t) {
  auto due = [&](double te) { return std::llround(te / kPhysicsDt) == tick_; };
  for (const auto& th : spec_.throws) {
    if (due(th.t)) control_.throw_ball(th, "");
  }
  for (const auto& p : spec_.pushes) {
    if (due(p.t)) control_.push(p.force, "");
  }
  for (const auto& s : spec_.spins) {
    if (due(s.t)) control_.spin(s.body_delta_omega, "");
  }
  if (script_) script_->on_tick(t, control_);
  apply_commands();
}

int GameLoop::schedule(const char* kind, const std::string& name, double t_end, Command command) {
  if (const auto* f = std::get_if<ForceCommand>(&command); f && world_.takes_a_slot(f->force.duration)) {
    if (world_.active_forces() + pending_forces_ >= PhysicsWorld::kMaxDisturbances) throw std::invalid_argument(too_many_disturbances());
    ++pending_forces_;
  }
  if (const auto* q = std::get_if<TorqueCommand>(&command); q && world_.takes_a_slot(q->torque.duration)) {
    if (world_.active_torques() + pending_torques_ >= PhysicsWorld::kMaxDisturbances) throw std::invalid_argument(too_many_disturbances());
    ++pending_torques_;
  }
  const int event = static_cast<int>(events_.size()) + 1;
  events_.push_back({event, kind, name, time(), t_end});
  record_.last_event_end = std::max(record_.last_event_end, t_end);
  pending_.push_back({event, name, std::move(command)});
  return event;
}

void GameLoop::apply_commands() {
  for (const QueuedCommand& q : pending_) {
    std::visit([&](const auto& c) { apply(q, c); }, q.command);
  }
  pending_.clear();
  pending_forces_ = pending_torques_ = 0;
}

void GameLoop::apply(const QueuedCommand& q, const ThrowCommand& c) {
  const int id = world_.spawn_ball(c.ball);
  collision_.add_ball(id, c.ball.radius);
  thrown_.push_back(id);
  thrown_touching_.push_back(0);
  ball_radius_[id] = c.ball.radius;
  if (video_) video_->slow_down_from(time());
  throws_.push_back({q.event, q.name, time(), c.ball, world_.quadrotor_state().world_T_body, id});
}

void GameLoop::apply(const QueuedCommand&, const ForceCommand& c) {
  [[maybe_unused]] const bool started = world_.apply_force(c.force);
  assert(started && "schedule() keeps a slot for every force it queues");
}

void GameLoop::apply(const QueuedCommand&, const TorqueCommand& c) {
  [[maybe_unused]] const bool started = world_.apply_torque(c.torque);
  assert(started && "schedule() keeps a slot for every torque it queues");
}

void GameLoop::apply(const QueuedCommand&, const SpinCommand& c) { world_.apply_rate_impulse(c.body_delta_omega); }

void GameLoop::apply(const QueuedCommand&, const DropoutCommand& c) {
  for (std::size_t i = 0; i < hidden_until_.size(); ++i) {
    if (c.index < 0 || static_cast<std::size_t>(c.index) == i) hidden_until_[i] = std::max(hidden_until_[i], c.t_end);
  }
}

void GameLoop::apply(const QueuedCommand&, const ImuFreezeCommand& c) {
  imu_frozen_until_ = std::max(imu_frozen_until_, c.t_end);
  imu_.freeze_until(imu_frozen_until_);
}

void GameLoop::apply(const QueuedCommand&, const DepthHolesCommand& c) {
  holes_ = c.holes;
  holes_until_ = c.t_end;
}

std::string GameLoop::too_many_disturbances() {
  return "more than " + std::to_string(PhysicsWorld::kMaxDisturbances) +
         " pushes/torques/winds at once: let some end first";
}

}  // namespace rvs::engine
