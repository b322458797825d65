// Ball detection in one RGB-D frame (paper Sec. IV-C): colour thresholding, OpenCV's
// SimpleBlobDetector for round blobs, a robust depth from the blob's inner disc, and back-projection
// to the ball's centre in the camera frame C. Knows nothing of identities (see target_tracker.hpp).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <vector>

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

/// Tennis-ball yellow-green by default. Hue in OpenCV's 0–180 scale.
struct BlobDetectorSettings {
  int hue_min = 25, hue_max = 45;  ///< the ball's (0.78, 0.88, 0.18) is hue 34; shading keeps hue
  int saturation_min = 90;         ///< 0–255; greys and the backdrop fall below
  int value_min = 40;              ///< 0–255; the ball's shadowed side still passes
  double min_radius_px = 1.5;      ///< a 6.7 cm ball at 6 m is 2.5 px at f = 447 px
  double min_circularity = 0.6;    ///< 4π area / perimeter²; merged or cut blobs fall below
  double min_convexity = 0.8;
  /// A blob whose disc reaches this close to the image border is cut off: its centre and size are
  /// biased, so it yields no measurement.
  double border_margin_px = 1.0;
  /// Depth is taken from this fraction of the radius around the centre, away from the rim where
  /// depth pixels may belong to the background.
  double inner_disc = 0.6;
  int min_depth_pixels = 3;
  /// The depth pixels of one ball lie within a ball radius of each other; a spread (interquartile
  /// range) wider than this many radii means two surfaces (a ball in front of another): no depth.
  double max_depth_spread_radii = 1.5;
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
