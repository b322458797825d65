// The operator's episode video (episode.mp4, H.264): side by side a third-person view of the scene
// rendered with the same EGL renderer, and the onboard colour image with the detected balls, their
// identities and the safe-distance state; a HUD line under both. Optional slow motion around each
// throw. Written as the run goes; it never feeds back into the simulation.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "engine/geometry/triangle_mesh.hpp"
#include "engine/render/rgbd_renderer.hpp"
#include "interface/onboard_io.hpp"
#include "interface/rgbd_frame.hpp"

namespace rvs::engine {

struct VideoSpec {
  bool enabled = false;
  std::string path;               ///< e.g. runs/latest/episode.mp4
  double fps = 25.0;              ///< playback frame rate
  /// K ≥ 1: from each throw until `slowmo_window` s later, frames are taken K times as often in
  /// simulated time, so that stretch plays K times slower.
  double slowmo = 1.0;
  double slowmo_window = 1.5;     ///< s
  int chase_width = 640, chase_height = 480;  ///< px, the third-person view
};

/// One video frame's worth of state, all from the game loop (true poses, onboard status).
struct VideoState {
  double t = 0.0;
  Eigen::Isometry3d world_T_body = Eigen::Isometry3d::Identity();
  std::vector<std::pair<Eigen::Vector3d, double>> targets;       ///< centre (W), radius
  std::vector<std::pair<Eigen::Isometry3d, double>> balls;       ///< pose (W), radius
  double clearance = 0.0;        ///< m, true
  double position_error = 0.0;   ///< m, true
  std::string controller;        ///< e.g. "avoid iMPC N=15"
  bool obstacle_tracked = false;
  double obstacle_distance = 0.0;  ///< m, the estimate ‖p̂_obs‖
  double safe_distance = 0.0;      ///< m, d of Eq. (23); 0: no avoidance
  bool slow = false;               ///< inside a slow-motion stretch (set by EpisodeVideo)
};

/// A detected ball in the onboard image and what the tracker named it.
struct VideoDetection {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  double radius_px = 0.0;
  int id = -1;  ///< the tracker's id: 0 … kMaxTargets-1 targets (0, 1: i, j); kObstacleId; -1 not identified
  bool has_depth = false;
};

/// Camera pose (OpenCV optical: z forward, x right, y down) at `from` looking at `at` in the NED
/// world, with the image's "down" toward the ground.
Eigen::Isometry3d look_at(const Eigen::Vector3d& from, const Eigen::Vector3d& at);

/// The third-person view of a VideoState (the drone, the targets, the thrown balls) from any camera
/// pose, drawn offscreen with the EGL renderer. The episode video and the operator window
/// (tools/view) both draw with it. Not copyable; one thread at a time (see RgbdRenderer).
class ChaseView {
 public:
  /// Throws RenderError when no EGL platform works.
  ChaseView(int width, int height, double hfov_deg, const Model& drone, const Model& ball);
  /// Renders `s` seen from world_T_camera into bgr (CV_8UC3, its buffer reused).
  void render(const VideoState& s, const Eigen::Isometry3d& world_T_camera, cv::Mat* bgr);
  const CameraIntrinsics& intrinsics() const { return renderer_.settings().intrinsics; }
  /// Detaches the renderer's GL context from this thread (before another context is made current).
  void release_context() { renderer_.release_context(); }

 private:
  int ball_model(double radius);

  RgbdRenderer renderer_;
  int drone_model_ = -1;
  Model ball_;
  std::vector<std::pair<double, int>> ball_models_;  // radius (m) → renderer handle
  SceneSnapshot scene_;
};

/// Draws the onboard image into `panel` (its size) with the detections circled and named and the
/// safe-distance state; a note instead when bgr is empty (oracle perception).
void draw_onboard_panel(cv::Mat panel, const cv::Mat& bgr, const std::vector<VideoDetection>& detections,
                        const VideoState& s);

class EpisodeVideo {
 public:
  /// Opens the renderer and the H.264 writer. Throws RenderError (no EGL) or std::runtime_error
  /// naming the file when the video cannot be written.
  EpisodeVideo(const VideoSpec& spec, const CameraIntrinsics& onboard, const Model& drone, const Model& ball,
               const Eigen::Vector3d& world_look_from, const Eigen::Vector3d& world_look_at);
  ~EpisodeVideo();
  EpisodeVideo(const EpisodeVideo&) = delete;
  EpisodeVideo& operator=(const EpisodeVideo&) = delete;

  /// Starts a slow-motion stretch at t (a throw).
  void slow_down_from(double t);
  /// Whether a frame is due at simulated time t.
  bool due(double t) const { return t + 1e-9 >= next_t_; }
  /// Renders and writes one frame. onboard_bgr may be empty (oracle perception).
  void write(VideoState state, const cv::Mat& onboard_bgr, const std::vector<VideoDetection>& detections);
  /// Finishes the file (also done by the destructor).
  void close();

  int frames() const { return frames_; }
  const std::string& path() const { return spec_.path; }

 private:
  void draw_hud(const VideoState& s);

  struct Writer;
  VideoSpec spec_;
  CameraIntrinsics onboard_;
  ChaseView chase_view_;
  Eigen::Isometry3d world_T_chase_;
  cv::Mat chase_, canvas_;
  std::unique_ptr<Writer> writer_;
  std::vector<std::pair<double, double>> slow_;  // [t0, t1) stretches
  double next_t_ = 0.0;
  int frames_ = 0;
};

}  // namespace rvs::engine
