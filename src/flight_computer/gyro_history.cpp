#include "flight_computer/gyro_history.hpp"

#include <algorithm>

#include "manifold/so3.hpp"

namespace rvs {

void GyroHistory::add(double t, const Vec3& body_rate) {
  samples_[next_] = {t, body_rate};
  next_ = (next_ + 1) % kLength;
  count_ = std::min(count_ + 1, kLength);
}

Eigen::Isometry3d GyroHistory::camera_motion(double t_before, double t_now, const Mat3& body_R_camera,
                                             const Vec3& body_p_camera) const {
  Mat3 R = Mat3::Identity();  // body_before_R_body_now
  double t_prev = -1.0;
  for (int k = 0; k < count_; ++k) {  // oldest first
    const auto& [t, w] = samples_[(next_ - count_ + k + kLength) % kLength];
    if (t_prev >= 0.0) {
      const double a = std::max(t_prev, t_before), b = std::min(t, t_now);
      if (b > a) R = R * so3::Exp(Vec3(w * (b - a)));
    }
    t_prev = t;
  }
  Eigen::Isometry3d body_T_camera = Eigen::Isometry3d::Identity();
  body_T_camera.linear() = body_R_camera;
  body_T_camera.translation() = body_p_camera;
  Eigen::Isometry3d body_now_T_body_before = Eigen::Isometry3d::Identity();
  body_now_T_body_before.linear() = R.transpose();
  return body_T_camera.inverse() * body_now_T_body_before * body_T_camera;
}

}  // namespace rvs
