// One frame of the episode video: the third-person panel (chase camera, ball trails) on the left,
// a divider, the onboard panel on the right and the status line under both. Kept apart from the
// H.264 writer so that a frame can be drawn and inspected without writing a file.
#pragma once

#include <algorithm>
#include <opencv2/core.hpp>
#include <vector>

#include "engine/sim/chase_view.hpp"
#include "engine/sim/video_hud.hpp"
#include "engine/sim/video_state.hpp"

namespace rvs::engine {

class EpisodeFrame {
 public:
  static constexpr int kDividerWidth = 4;  ///< px
  static constexpr int kHudHeight = 32;    ///< px, the status line's strip
  static constexpr double kChaseHfovDeg = 45.0;
  /// BGR, light: it stands out against both panels' dark and pale parts.
  static const cv::Scalar kDividerColour;
  static const cv::Scalar kBackground;

  /// Throws RenderError when no EGL platform works.
  EpisodeFrame(int chase_width, int chase_height, const CameraIntrinsics& onboard, const Model& drone,
               const Model& ball);

  /// Draws the frame of s (frames in increasing t: the camera and the trails keep history). The
  /// returned canvas is reused by the next call. onboard_bgr may be empty (oracle perception).
  const cv::Mat& draw(const VideoState& s, const cv::Mat& onboard_bgr, const std::vector<VideoDetection>& detections);

  cv::Size size() const { return canvas_.size(); }
  cv::Rect chase_rect() const { return {0, 0, chase_width_, chase_height_}; }
  cv::Rect divider_rect() const { return {chase_width_, 0, kDividerWidth, panel_height()}; }
  cv::Rect onboard_rect() const { return {chase_width_ + kDividerWidth, 0, onboard_.width, onboard_.height}; }
  /// The chase camera of the last frame, and its intrinsics.
  const Eigen::Isometry3d& world_T_chase() const { return camera_.world_T_camera(); }
  const CameraIntrinsics& chase_intrinsics() const { return chase_view_.intrinsics(); }
  /// Every text the last frame drew, with where (canvas pixels).
  const HudLog& texts() const { return texts_; }
  const BallTrail& trail() const { return trail_; }

 private:
  int panel_height() const { return std::max(chase_height_, onboard_.height); }

  int chase_width_, chase_height_;
  CameraIntrinsics onboard_;
  ChaseView chase_view_;
  ChaseCamera camera_;
  BallTrail trail_;
  cv::Mat chase_, canvas_;
  HudLog texts_;
};

}  // namespace rvs::engine
