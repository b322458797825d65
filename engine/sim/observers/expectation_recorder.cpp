// Observer: what the expectations are evaluated on (engine/sim/expectations.hpp) — the errors from
// the goal on, the altitude — and each throw's counterfactual and dodge.
#include "engine/sim/game_loop.hpp"

#include <algorithm>
#include <cmath>

namespace rvs::engine {

UndisturbedFlight GameLoop::counterfactual(const BallSpec& ball, double t, const Eigen::Isometry3d& world_T_drone) const {
  constexpr double kLongestFlight = 4.0;  // s
  ThrowInstant th;
  th.t = t;
  th.ball = ball;
  th.world_T_drone = world_T_drone;
  const Eigen::Isometry3d camera_T_world = oracle_.camera_T_world(world_T_drone);
  return undisturbed_flight(th, asset_.model, spec_.targets, std::min(kLongestFlight, spec_.duration - t),
                            [&](const Eigen::Vector3d& world_p) { return oracle_.visible(camera_T_world * world_p); });
}

/// Every throw with its counterfactual: the miss had the drone stayed at its pose of the throw
/// instant.
std::vector<ThrowRecord> GameLoop::throw_records() const {
  std::vector<ThrowRecord> out;
  for (const ThrowInstant& th : throws_) {
    ThrowRecord r;
    r.event = th.event;
    r.name = th.name;
    r.t = th.t;
    r.speed_mps = th.ball.world_v.norm();
    const UndisturbedFlight flight = counterfactual(th.ball, th.t, th.world_T_drone);
    r.undisturbed_miss_m = flight.miss_m;
    r.in_view_closing_s = flight.in_view_closing_s;
    measure_dodge(th, &r);
    r.first_seen_t = th.first_seen_t;
    r.first_seen_distance_m = th.first_seen_distance_m;
    r.tracked_t = th.tracked_t;
    r.tracked_distance_m = th.tracked_distance_m;
    r.in_view_t = th.in_view_t;
    const Eigen::Vector3d c = oracle_.camera_T_world(th.world_T_drone) * th.ball.world_p;
    r.launch_azimuth_deg = std::atan2(c.x(), c.z()) * 180.0 / M_PI;
    r.launch_elevation_deg = std::atan2(-c.y(), std::hypot(c.x(), c.z())) * 180.0 / M_PI;
    out.push_back(r);
  }
  return out;
}

// The peak displacement from the throw-instant position in the window after the throw.
void GameLoop::measure_dodge(const ThrowInstant& th, ThrowRecord* r) const {
  const Eigen::Vector3d p0 = th.world_T_drone.translation();
  for (std::size_t i = 0; i < record_.world_position.size(); ++i) {
    const double t = record_.position_error[i].first;
    if (t < th.t || t > th.t + ThrowRecord::kDodgeWindow) continue;
    const Eigen::Vector3d d = record_.world_position[i] - p0;
    if (d.norm() > r->dodge_world_m.norm()) r->dodge_world_m = d;
  }
  r->dodge_body_m = th.world_T_drone.linear().transpose() * r->dodge_world_m;
  static const char* kDirections[3][2] = {{"forward", "backward"}, {"right", "left"}, {"down", "up"}};
  Eigen::Index axis = 0;
  r->dodge_body_m.cwiseAbs().maxCoeff(&axis);
  r->dodge_direction = r->dodge_world_m.norm() > 0.0 ? kDirections[axis][r->dodge_body_m[axis] < 0.0] : "none";
}

// Per tick: when the latest throw's ball first entered the camera's view, and when the onboard side
// first saw and first tracked it.
void GameLoop::track_sightings() {
  if (throws_.empty()) return;
  ThrowInstant& th = throws_.back();
  if (th.in_view_t < 0.0) {
    BallState b;
    if (world_.ball_state(th.ball_id, &b) &&
        oracle_.visible(oracle_.camera_T_world(world_.quadrotor_state().world_T_body) * b.world_T_ball.translation())) {
      th.in_view_t = time();
    }
  }
  if (th.first_seen_t >= 0.0 && th.tracked_t >= 0.0) return;
  const OnboardView& st = onboard_->view();
  bool seen = false;
  for (int i = 0; i < st.last_observations.count; ++i) seen = seen || st.last_observations.observations[i].id == kObstacleId;
  const bool tracked = st.obstacle_tracked;
  if (!seen && !tracked) return;
  BallState b;
  if (!world_.ball_state(th.ball_id, &b)) return;
  const double distance = (b.world_T_ball.translation() - world_.quadrotor_state().world_T_body.translation()).norm();
  if (seen && th.first_seen_t < 0.0) th.first_seen_t = time(), th.first_seen_distance_m = distance;
  if (tracked && th.tracked_t < 0.0) th.tracked_t = time(), th.tracked_distance_m = distance;
}

// Per tick: the altitude and the goal instant; at the telemetry rate, the errors from the goal on.
void GameLoop::track_errors() {
  record_.min_altitude = std::min(record_.min_altitude, -world_.quadrotor_state().world_T_body.translation().z());
  if (record_.goal_time < 0.0 && onboard_->view().goal_set) record_.goal_time = time();
  if (tick_ % telemetry_every_ != 0) return;
  const double e = true_position_error();
  max_error_ = std::max(max_error_, e);
  if (record_.goal_time < 0.0 || record_.position_error.size() == record_.position_error.capacity()) return;
  record_.position_error.emplace_back(time(), e);
  record_.direction_error.push_back(true_direction_error());
  const QuadrotorState q = world_.quadrotor_state();
  record_.world_position.push_back(q.world_T_body.translation());
  record_.speed.push_back(q.world_v.norm());
}

}  // namespace rvs::engine
