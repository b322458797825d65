// Observer: the episode video and the operator window's view of the tick.
#include "engine/sim/game_loop.hpp"

namespace rvs::engine {

// The last onboard image and what perception made of it, for the video.
void GameLoop::keep_for_video(const RgbdFrame& frame) {
  frame.bgr.copyTo(video_onboard_);
  video_detections_.clear();
  const OnboardView& v = onboard_->view();
  for (int k = 0; k < v.detection_count; ++k) {
    const OnboardDetection& o = v.detections[k];
    VideoDetection d;
    d.pixel = o.pixel;
    d.radius_px = o.radius_px;
    d.has_depth = o.has_depth;
    d.id = o.id;
    video_detections_.push_back(d);
  }
}

/// What the episode video and the operator window draw now (true poses, onboard status).
VideoState GameLoop::view_state() const {
  VideoState v;
  v.t = time();
  v.world_T_body = world_.quadrotor_state().world_T_body;
  for (const auto& t : spec_.targets) v.targets.emplace_back(t.world_p, t.radius);
  for (int id : thrown_) {
    BallState b;
    if (world_.ball_state(id, &b)) v.balls.push_back({id, b.world_T_ball, ball_radius_.at(id)});
  }
  v.clearance = clearance();
  v.position_error = true_position_error();
  const OnboardView& st = onboard_->view();
  const std::string law = spec_.onboard.control_law == ControlLaw::kIbvs
                              ? " IBVS (moments + attitude cascade)"
                              : " iMPC N=" + std::to_string(spec_.onboard.task_mpc().horizon);
  v.controller = std::string(to_string(spec_.onboard.task)) + law + (st.goal_set ? "" : " (acquiring targets)");
  v.goal_set = st.goal_set;
  v.obstacle_tracked = st.obstacle_tracked;
  v.avoidance_engaged = st.avoidance_engaged;
  v.approaching_goal = st.approaching_goal;
  v.onboard_mode = to_string(st.mode);
  v.obstacle_distance = st.estimate.p_obs.norm();
  v.safe_distance = spec_.onboard.task == Task::kAvoid ? spec_.onboard.avoid_mpc.safe_distance : 0.0;
  return v;
}

// Starts the episode video (RunOptions::video); its camera follows the drone (ChaseCamera).
void GameLoop::enable_video(const VideoSpec& spec) {
  const Model ball = load_asset(resolve("assets/ball/manifest.json")).model;
  video_ = std::make_unique<EpisodeVideo>(spec, spec_.camera.intrinsics(), asset_.model, ball);
}

}  // namespace rvs::engine
