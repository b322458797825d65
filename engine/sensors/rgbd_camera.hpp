// The onboard RGB-D camera (Intel D455): renders what the camera sees at the capture time through
// the EGL renderer, adds stereo-like depth noise, and delivers the frame after the camera latency,
// stamped with its capture time — as a driver hands frames to the flight computer.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "engine/core/random.hpp"
#include "engine/render/rgbd_renderer.hpp"
#include "engine/sensors/depth_noise.hpp"
#include "engine/sim/scenario_spec.hpp"
#include "interface/rgbd_frame.hpp"

namespace rvs::engine {

class RgbdCamera {
 public:
  /// Throws RenderError when no EGL platform works, std::invalid_argument for impossible specs.
  RgbdCamera(const CameraSpec& spec, const Eigen::Isometry3d& body_T_camera, Random rng,
             RenderPlatform platform = RenderPlatform::kAuto);

  /// Uploads a model to the renderer; the handle goes into SceneItem::model.
  int add_model(const Model& model) { return renderer_.add_model(model); }

  /// Captures a frame at time t from the drone pose: scene->world_T_camera is set here, the items
  /// are the caller's. The frame waits `latency` before deliver() hands it out.
  void capture(double t, const Eigen::Isometry3d& world_T_body, SceneSnapshot* scene);

  /// The oldest captured frame whose delivery time has come, or null. Valid until the next capture.
  const RgbdFrame* deliver(double t);

  std::string platform_description() const { return renderer_.platform_description(); }
  const CameraIntrinsics& intrinsics() const { return intrinsics_; }
  double last_render_ms() const { return last_render_ms_; }

 private:
  CameraSpec spec_;
  CameraIntrinsics intrinsics_;
  Eigen::Isometry3d body_T_camera_;
  RgbdRenderer renderer_;
  DepthNoise noise_;
  // Frames in flight: at most ⌈latency · rate⌉ + 1; their pixel buffers are allocated once.
  std::vector<RgbdFrame> queue_;
  int head_ = 0, size_ = 0;
  bool delivered_pending_ = false;  // the head was handed out and is released on the next call
  double last_render_ms_ = 0.0;
};

}  // namespace rvs::engine
