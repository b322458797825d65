// Stage 2, sense: the camera captures at its rate (rendered, or the oracle) and delivers after its
// latency; frame drops and depth holes are applied here.
#include "engine/sim/game_loop.hpp"

#include <chrono>
#include <cmath>
#include <opencv2/core/utility.hpp>

namespace rvs::engine {

// The rendered camera: the ball model is uploaded once; scene_ is refilled each frame.
void GameLoop::setup_camera() {
  // The loop and the camera thread keep this machine's cores busy; OpenCV's own pool (TBB) would
  // split each conversion and threshold of perception across cores that are not free, and its
  // workers spin while they wait. Same results, less CPU.
  cv::setNumThreads(1);
  camera_ = std::make_unique<RgbdCamera>(spec_.camera, body_T_camera(spec_.onboard), rng_.fork());
  ball_asset_ = load_asset(resolve("assets/ball/manifest.json")).model;
  scene_.items.reserve(spec_.targets.size() + 8);
  const auto frames = static_cast<std::size_t>(spec_.duration * spec_.camera.rate_hz) + 4;
  render_ms_.reserve(frames);
  perception_ms_.reserve(frames);
}

// Perception at the camera rate: capture now, deliver after the latency (DESIGN §6).
void GameLoop::sense_stage(double t) {
  const bool frame_due = frame_clock_due() && !frame_lost();
  if (!camera_) {
    if (frame_due) oracle_.capture(t, world_.quadrotor_state().world_T_body, objects_not_hidden_by_depth_holes());
    TargetMeasurements z;
    while (oracle_.deliver(t, &z)) onboard_->on_measurements(z);
    return;
  }
  if (frame_due) {
    fill_scene();
    camera_->capture(t, world_.quadrotor_state().world_T_body, &scene_, active_depth_holes());
  }
  while (const RgbdFrame* frame = camera_->deliver(t)) {
    render_ms_.push_back(camera_->last_render_ms());
    const auto start = std::chrono::steady_clock::now();
    onboard_->on_rgbd_frame(*frame);
    perception_ms_.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    if (video_ || keep_frames_) keep_for_video(*frame);
  }
}

// Frame k at the tick nearest k / rate_hz (from tick 0): the rate's own average, whatever the tick.
bool GameLoop::frame_clock_due() {
  if (tick_ < next_frame_tick_) return false;
  ++frames_due_;
  next_frame_tick_ = std::llround(static_cast<double>(frames_due_) / (spec_.camera.rate_hz * kPhysicsDt));
  return true;
}

// A frame drop (CameraSpec::frame_drop): the frame due now never reaches the flight computer.
bool GameLoop::frame_lost() {
  if (!(spec_.camera.frame_drop > 0.0)) return false;
  const bool lost = drop_rng_.uniform(0.0, 1.0) < spec_.camera.frame_drop;
  frames_dropped_ += lost;
  return lost;
}

DepthHoles GameLoop::active_depth_holes() {
  if (!depth_holes_active()) return {};
  ++faults_.depth_hole_frames;
  return holes_;
}

// Oracle perception has no depth image: a hole over an object loses it, with the probability
// that a block is missing.
const std::vector<OracleObject>& GameLoop::objects_not_hidden_by_depth_holes() {
  visible_objects();
  if (!depth_holes_active()) return objects_;
  ++faults_.depth_hole_frames;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    if (!(hole_rng_.uniform() < holes_.fraction)) objects_[kept++] = objects_[i];
  }
  objects_.resize(kept);
  return objects_;
}

// What the onboard camera can see: the targets (unless hidden by a dropout) and the thrown balls.
// The drone's own airframe is behind the camera and not drawn.
void GameLoop::fill_scene() {
  scene_.items.clear();
  for (std::size_t i = 0; i < spec_.targets.size(); ++i) {
    if (target_hidden(static_cast<int>(i), time())) continue;
    SceneItem item;
    item.model = ball_model(spec_.targets[i].radius);
    item.world_T_item.translation() = spec_.targets[i].world_p;
    scene_.items.push_back(item);
  }
  for (int id : thrown_) {
    BallState b;
    if (!world_.ball_state(id, &b)) continue;
    SceneItem item;
    item.model = ball_model(ball_radius_.at(id));
    item.world_T_item = b.world_T_ball;
    scene_.items.push_back(item);
  }
}

// The ball mesh scaled to a radius, uploaded the first time that radius is drawn.
int GameLoop::ball_model(double radius) {
  for (const auto& [r, handle] : ball_models_)
    if (r == radius) return handle;
  ball_models_.emplace_back(radius, camera_->add_model(ball_asset_.scaled_to_radius(radius)));
  return ball_models_.back().second;
}

const std::vector<OracleObject>& GameLoop::visible_objects() {
  objects_.clear();
  for (std::size_t i = 0; i < spec_.targets.size(); ++i) {
    if (!target_hidden(static_cast<int>(i), time())) objects_.push_back({static_cast<int>(i), spec_.targets[i].world_p});
  }
  if (!thrown_.empty()) {
    BallState b;
    if (world_.ball_state(thrown_.back(), &b)) objects_.push_back({kObstacleId, b.world_T_ball.translation()});
  }
  return objects_;
}

/// Whether target `index` is hidden from the camera at time t (a dropout).
bool GameLoop::target_hidden(int index, double t) const {
  return index >= 0 && static_cast<std::size_t>(index) < hidden_until_.size() && t < hidden_until_[index];
}

}  // namespace rvs::engine
