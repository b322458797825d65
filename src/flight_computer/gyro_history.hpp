// The last few hundred milliseconds of bias-corrected gyro samples, for the camera's rotation
// between two frames: the tracker predicts where each target moved in the image from it.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <utility>

#include "interface/eigen_types.hpp"

namespace rvs {

class GyroHistory {
 public:
  /// A sample at time t (s): the body rate (rad/s, B) with the bias removed.
  void add(double t, const Vec3& body_rate);
  /// The camera's motion between two capture times (camera_now_T_camera_before), from the gyro
  /// alone: in 25 ms the drone translates centimetres, while its rotation at up to 7 rad/s is what
  /// moves the image. Integrated sample by sample (zero-order hold) and moved into the camera frame
  /// through the extrinsic (body_R_camera, body_p_camera).
  Eigen::Isometry3d camera_motion(double t_before, double t_now, const Mat3& body_R_camera,
                                  const Vec3& body_p_camera) const;

 private:
  static constexpr int kLength = 128;  // 0.32 s at 400 Hz: several frame periods
  std::array<std::pair<double, Vec3>, kLength> samples_{};
  int count_ = 0, next_ = 0;
};

}  // namespace rvs
