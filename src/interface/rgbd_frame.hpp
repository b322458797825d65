// The camera half of the flight-computer interface (DESIGN §5): what the engine's RGB-D camera
// delivers to the onboard perception. Pixels are OpenCV's; the camera frame C is OpenCV optical
// (x right, y down, z forward).
#pragma once

#include <cmath>
#include <opencv2/core.hpp>

namespace rvs {

/// Pinhole intrinsics with square pixels. The principal point is the image centre in OpenCV's
/// pixel convention (pixel centres at integer coordinates): c = (size - 1) / 2.
struct CameraIntrinsics {
  int width = 0, height = 0;  ///< px
  double fx = 0.0, fy = 0.0;  ///< px
  double cx = 0.0, cy = 0.0;  ///< px

  /// Square pixels, horizontal field of view hfov_deg across the full image width.
  static CameraIntrinsics from_hfov(int width, int height, double hfov_deg) {
    CameraIntrinsics k;
    k.width = width;
    k.height = height;
    k.fx = k.fy = 0.5 * width / std::tan(0.5 * hfov_deg * M_PI / 180.0);
    k.cx = 0.5 * (width - 1);
    k.cy = 0.5 * (height - 1);
    return k;
  }
  double hfov_deg() const { return 2.0 * std::atan(0.5 * width / fx) * 180.0 / M_PI; }
  double vfov_deg() const { return 2.0 * std::atan(0.5 * height / fy) * 180.0 / M_PI; }
  bool valid() const { return width > 0 && height > 0 && fx > 0.0 && fy > 0.0; }
};

/// One RGB-D frame as a D455 driver would hand it over: colour and depth registered to the same
/// intrinsics, stamped with the capture time (delivery comes later, after the camera latency).
struct RgbdFrame {
  double t_capture = 0.0;  ///< s
  cv::Mat bgr;             ///< CV_8UC3
  cv::Mat depth;           ///< CV_32F, metres along the optical axis; 0 = no depth
  CameraIntrinsics intrinsics;
};

}  // namespace rvs
