// Stage 6, collide: FCL sweeps every ball against the drone's mesh between two ticks; a contact
// Bullet resolved is recorded too.
#include "engine/sim/game_loop.hpp"

#include <algorithm>

namespace rvs::engine {

void GameLoop::collide_stage(double t) {
  const Eigen::Isometry3d pose = world_.quadrotor_state().world_T_body;
  ball_motions();
  collision_.step(t, time(), prev_pose_, pose, motions_);
  track_physics_contacts(time(), pose);
  prev_pose_ = pose;
}

std::string GameLoop::object_name(int collision_id) const {
  if (collision_id >= kTargetCollisionId) return "target " + std::to_string(collision_id - kTargetCollisionId + 1);
  for (const ThrowInstant& th : throws_) {
    if (th.ball_id != collision_id) continue;
    const std::string event = "event " + std::to_string(th.event);
    return th.name.empty() ? "ball of " + event : "ball '" + th.name + "' (" + event + ")";
  }
  return "ball " + std::to_string(collision_id);
}

int GameLoop::throw_event_of(int collision_id) const {
  for (const ThrowInstant& th : throws_) {
    if (th.ball_id == collision_id) return th.event;
  }
  return 0;
}

void GameLoop::ball_motions() {
  motions_.clear();
  for (std::size_t i = 0; i < spec_.targets.size(); ++i) {
    const int id = kTargetCollisionId + static_cast<int>(i);
    motions_.push_back({id, spec_.targets[i].world_p, spec_.targets[i].world_p});
  }
  for (int id : thrown_) {
    BallState b;
    if (!world_.ball_state(id, &b)) continue;
    const Eigen::Vector3d p = b.world_T_ball.translation();
    auto it = last_ball_p_.find(id);
    const Eigen::Vector3d prev = it == last_ball_p_.end() ? p : it->second;
    motions_.push_back({id, prev, p});
    last_ball_p_[id] = p;
  }
}

// Bullet resolves a contact from a few millimetres away (its collision margins), so a ball can
// bounce off the drone while the mesh check still measures a small positive clearance. Such a
// touch moved the drone: it is a collision too. Each episode is recorded once, as it begins.
void GameLoop::track_physics_contacts(double t, const Eigen::Isometry3d& world_T_body) {
  for (std::size_t i = 0; i < thrown_.size(); ++i) {
    const bool touching = world_.ball_touches_quadrotor(thrown_[i]);
    if (touching && !thrown_touching_[i] && physics_contacts_.size() < physics_contacts_.capacity()) {
      BallState b;
      world_.ball_state(thrown_[i], &b);
      const Eigen::Vector3d to_ball = b.world_T_ball.translation() - world_T_body.translation();
      const double r = ball_radius_.at(thrown_[i]);
      const Eigen::Vector3d contact = world_T_body.translation() + to_ball * std::max(0.0, 1.0 - r / std::max(to_ball.norm(), r));
      physics_contacts_.push_back({t, thrown_[i], contact, collision_.ball(thrown_[i]).clearance});
    }
    thrown_touching_[i] = touching;
  }
}

}  // namespace rvs::engine
