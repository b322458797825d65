// The GL projection of the pinhole camera: a point lands on exactly the pixel that OpenCV's
// cv::projectPoints gives it, and the framebuffer rows come out in image (top-down) order.
#pragma once

#include <Eigen/Core>

#include "interface/rgbd_frame.hpp"

namespace rvs::engine {

/// Clip-from-camera matrix for intrinsics k and the depth range [near, far] (m, along the optical
/// axis). A camera point p (OpenCV optical frame) reaches GL window coordinates
/// (u + ½, v + ½), where (u, v) = (fx x/z + cx, fy y/z + cy) is its OpenCV pixel: GL samples pixel
/// centres at half-integers, OpenCV puts them at integers. Window y grows with image v, so the
/// image appears upside down to GL (front faces wind clockwise) and glReadPixels' bottom-up rows
/// are image rows top-down. w_clip = z, so 1 / gl_FragCoord.w is the metric depth.
Eigen::Matrix4d clip_from_camera(const CameraIntrinsics& k, double near, double far);

}  // namespace rvs::engine
