// The third-person view: ChaseView renders a VideoState from any camera pose; ChaseCamera is the
// episode video's camera, which follows the drone and turns toward an incoming ball; BallTrail
// draws where each thrown ball has just been.
#pragma once

#include <Eigen/Geometry>
#include <deque>
#include <opencv2/core.hpp>
#include <utility>
#include <vector>

#include "engine/geometry/triangle_mesh.hpp"
#include "engine/render/rgbd_renderer.hpp"
#include "engine/sim/video_state.hpp"
#include "interface/rgbd_frame.hpp"

namespace rvs::engine {

/// Camera pose (OpenCV optical: z forward, x right, y down) at `from` looking at `at` in the NED
/// world, with the image's "down" toward the ground.
Eigen::Isometry3d look_at(const Eigen::Vector3d& from, const Eigen::Vector3d& at);

/// The pixel of world point p seen by a pinhole camera k at world_T_camera; false when p is not
/// in front of the camera (closer than 5 cm along its axis).
bool project(const CameraIntrinsics& k, const Eigen::Isometry3d& world_T_camera, const Eigen::Vector3d& p,
             Eigen::Vector2d* pixel);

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

/// Where the chase camera sits relative to the drone, and how fast it follows.
struct ChaseCameraSettings {
  double distance = 2.4;        ///< m from the drone's centre: the drone ~120 px across in a 45° view
  double azimuth_deg = 25.0;    ///< to the right of straight behind the drone's heading
  double elevation_deg = 15.0;  ///< above the drone
  /// s of simulated time: the low-pass that keeps the drone's small shakes out of the camera but
  /// still turns toward a ball within its ~0.7 s flight.
  double time_constant = 0.3;
  double ball_range = 8.0;      ///< m: a ball nearer the drone than this (and beyond it) is framed too
  double ball_share = 0.45;     ///< of the angle between drone and ball that the aim turns toward the ball
};

/// The episode video's third-person camera: behind, right of and above the drone at `distance`,
/// looking at the drone; while a ball comes in from beyond the drone, the aim turns part of the way
/// toward it so both stay in the picture. Position and aim point are low-passed in simulated time
/// (a frame's dt may be short in slow motion); the first update snaps to the target pose.
class ChaseCamera {
 public:
  ChaseCamera(const CameraIntrinsics& k, const ChaseCameraSettings& settings = {});
  /// The pose for state s (call once per frame, t increasing).
  const Eigen::Isometry3d& update(const VideoState& s);
  const Eigen::Isometry3d& world_T_camera() const { return world_T_camera_; }
  const ChaseCameraSettings& settings() const { return settings_; }

  /// Where the camera would go and look for s without smoothing.
  Eigen::Vector3d desired_position(const VideoState& s) const;
  Eigen::Vector3d desired_aim(const VideoState& s, const Eigen::Vector3d& camera) const;

 private:
  const VideoBall* incoming_ball(const VideoState& s, const Eigen::Vector3d& camera) const;

  ChaseCameraSettings settings_;
  double max_turn_rad_;  // the aim's largest turn away from the drone (keeps the drone in view)
  bool started_ = false;
  double t_ = 0.0;
  Eigen::Vector3d position_ = Eigen::Vector3d::Zero(), aim_ = Eigen::Vector3d::Zero();
  Eigen::Isometry3d world_T_camera_ = Eigen::Isometry3d::Identity();
};

/// The last `window` seconds of each thrown ball's centre, drawn as a fading polyline (newest
/// opaque, oldest faint) so a viewer sees where the ball came from and how fast.
class BallTrail {
 public:
  static constexpr double kWindow = 0.5;  ///< s
  /// BGR; magenta: unlike the ball's yellow-green, the sky's pale blue, the grey floor and the
  /// drone's red propellers and orange legs.
  static const cv::Scalar kColour;

  /// Adds each ball of s at s.t and forgets samples older than kWindow (and balls gone).
  void add(const VideoState& s);
  /// Draws the trails into bgr as seen by k at world_T_camera; each ends at its ball's silhouette.
  void draw(cv::Mat bgr, const CameraIntrinsics& k, const Eigen::Isometry3d& world_T_camera) const;

  struct Sample {
    double t;
    Eigen::Vector3d p;
  };
  struct Trail {
    int id;
    double radius;
    std::deque<Sample> samples;  // oldest first
  };
  const std::vector<Trail>& trails() const { return trails_; }

 private:
  std::vector<Trail> trails_;
  double t_ = 0.0;
};

}  // namespace rvs::engine
