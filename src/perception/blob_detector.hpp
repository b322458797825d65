// Ball detection in one RGB-D frame (paper Sec. IV-C): colour thresholding, OpenCV's
// SimpleBlobDetector for round blobs, a robust depth from the blob's inner disc, and back-projection
// to the ball's centre in the camera frame C. Knows nothing of identities (see target_tracker.hpp).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <vector>

#include "interface/onboard_settings.hpp"
#include "interface/rgbd_frame.hpp"

namespace rvs::perception {

/// One ball seen in a frame.
struct Blob {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();     ///< blob centre (px, OpenCV convention)
  double radius_px = 0.0;                              ///< apparent radius (px)
  bool has_depth = false;                              ///< enough consistent depth in the disc
  double surface_depth = 0.0;                          ///< median front-surface depth in the disc (m)
  double radius_m = 0.0;                               ///< ball radius implied by size and depth (m)
  Eigen::Vector3d camera_p = Eigen::Vector3d::Zero();  ///< ball centre in C (m); valid if has_depth
  int depth_pixels = 0;                                ///< valid depth pixels used
};

/// The ball-colour mask (CV_8U, 255 where hue ∈ [hue_min, hue_max], saturation ≥ saturation_min and
/// value ≥ value_min), exactly as cv::cvtColor(…, COLOR_BGR2HSV) followed by cv::inRange gives it,
/// in one pass with no HSV image: a pixel that fails on value or saturation needs no hue.
void ball_colour_mask(const cv::Mat& bgr, const BlobDetectorSettings& settings, cv::Mat* mask);

class BlobDetector {
 public:
  explicit BlobDetector(const BlobDetectorSettings& settings = {});

  /// Detects balls in the frame. *out is cleared and refilled (its capacity is reused).
  void detect(const RgbdFrame& frame, std::vector<Blob>* out);

  /// The colour mask of the last frame (CV_8U, 255 = ball colour), for overlays and tests.
  const cv::Mat& mask() const { return mask_; }
  const BlobDetectorSettings& settings() const { return settings_; }

 private:
  bool measure_depth(const cv::Mat& depth, const CameraIntrinsics& K, Blob* blob);

  BlobDetectorSettings settings_;
  cv::Ptr<cv::SimpleBlobDetector> detector_;
  cv::Mat mask_;
  std::vector<cv::KeyPoint> keypoints_;
  std::vector<float> depths_;
};

}  // namespace rvs::perception
