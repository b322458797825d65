// Analytic RGB-D frames of balls for the perception tests: each pixel's ray intersected with the
// spheres (exact front-surface depth), Lambert-shaded ball colour, a flat background. Independent
// of the EGL renderer, so perception is tested against geometry, not against our own rendering.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/core/random.hpp"
#include "interface/rgbd_frame.hpp"

namespace rvs::testing {

struct SphereSpec {
  Eigen::Vector3d camera_p = Eigen::Vector3d(0, 0, 2);  ///< centre in C (m)
  double radius = 0.0335;                                ///< m
  cv::Vec3b bgr = cv::Vec3b(46, 224, 199);               ///< tennis-ball yellow-green, lit
};

struct FrameOptions {
  double background_depth = 0.0;  ///< depth of background pixels (0: none, like the sky)
  double depth_sigma_at_1m = 0.0; ///< σ(z) = this · z² (stereo-like), per pixel
  double speckle = 0.0;           ///< fraction of depth pixels set to 0
  std::uint64_t seed = 1;
};

inline RgbdFrame render_spheres(const CameraIntrinsics& K, const std::vector<SphereSpec>& spheres, double t = 0.0,
                                const FrameOptions& options = {}) {
  RgbdFrame f;
  f.t_capture = t;
  f.intrinsics = K;
  f.bgr = cv::Mat(K.height, K.width, CV_8UC3, cv::Scalar(120, 90, 70));  // muted blue-grey
  f.depth = cv::Mat(K.height, K.width, CV_32F, cv::Scalar(options.background_depth));
  std::vector<float> nearest(static_cast<std::size_t>(K.width) * K.height, 1e9f);
  const Eigen::Vector3d light = Eigen::Vector3d(-0.3, -1.0, -0.6).normalized();  // from above-left, toward the camera
  for (const SphereSpec& s : spheres) {
    const Eigen::Vector3d& c = s.camera_p;
    if (c.z() <= s.radius) continue;
    // Pixel bounding box of the silhouette (generous).
    const double reach = s.radius / (c.z() - s.radius);
    const int u0 = std::max(0, static_cast<int>((c.x() / c.z() - 2 * reach) * K.fx + K.cx) - 2);
    const int u1 = std::min(K.width - 1, static_cast<int>((c.x() / c.z() + 2 * reach) * K.fx + K.cx) + 2);
    const int v0 = std::max(0, static_cast<int>((c.y() / c.z() - 2 * reach) * K.fy + K.cy) - 2);
    const int v1 = std::min(K.height - 1, static_cast<int>((c.y() / c.z() + 2 * reach) * K.fy + K.cy) + 2);
    for (int v = v0; v <= v1; ++v) {
      for (int u = u0; u <= u1; ++u) {
        const Eigen::Vector3d ray((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
        // |t ray - c|² = R²  →  a t² - 2 b t + (|c|² - R²) = 0
        const double a = ray.squaredNorm(), b = ray.dot(c), cc = c.squaredNorm() - s.radius * s.radius;
        const double disc = b * b - a * cc;
        if (disc < 0.0) continue;
        const double tz = (b - std::sqrt(disc)) / a;  // z of the hit point (ray has z = 1)
        float& near = nearest[static_cast<std::size_t>(v) * K.width + u];
        if (tz >= near) continue;
        near = static_cast<float>(tz);
        const Eigen::Vector3d n = (tz * ray - c) / s.radius;
        const double shade = 0.45 + 0.55 * std::max(0.0, -n.dot(light));
        f.bgr.at<cv::Vec3b>(v, u) = cv::Vec3b(static_cast<uchar>(s.bgr[0] * shade), static_cast<uchar>(s.bgr[1] * shade),
                                              static_cast<uchar>(s.bgr[2] * shade));
        f.depth.at<float>(v, u) = static_cast<float>(tz);
      }
    }
  }
  if (options.depth_sigma_at_1m > 0.0 || options.speckle > 0.0) {
    engine::Random rng(options.seed);
    for (int v = 0; v < K.height; ++v) {
      for (int u = 0; u < K.width; ++u) {
        float& z = f.depth.at<float>(v, u);
        if (!(z > 0.0f)) continue;
        if (options.speckle > 0.0 && rng.uniform(0.0, 1.0) < options.speckle) {
          z = 0.0f;
          continue;
        }
        if (options.depth_sigma_at_1m > 0.0) z += static_cast<float>(options.depth_sigma_at_1m * z * z * rng.normal());
      }
    }
  }
  return f;
}

}  // namespace rvs::testing
