// SO(3) maps. The Taylor branches keep full double precision below 1e-4 rad, where the closed
// forms lose digits to cancellation (1 - cos θ, θ - sin θ).
#include "manifold/so3.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace rvs::so3 {
namespace {
constexpr double kSmallAngle = 1e-4;
}

Mat3 Exp(const Vec3& w) {
  const double theta2 = w.squaredNorm();
  const Mat3 W = hat(w);
  double a;  // sin θ / θ
  double b;  // (1 - cos θ) / θ²
  if (theta2 < kSmallAngle * kSmallAngle) {
    a = 1.0 - theta2 / 6.0;
    b = 0.5 - theta2 / 24.0;
  } else {
    const double theta = std::sqrt(theta2);
    a = std::sin(theta) / theta;
    b = (1.0 - std::cos(theta)) / theta2;
  }
  return Mat3::Identity() + a * W + b * W * W;
}

Vec3 Log(const Mat3& R) {
  // Through the unit quaternion: Eigen's matrix->quaternion conversion is stable everywhere,
  // including θ -> π, where the trace formula loses the axis.
  Eigen::Quaterniond q(R);
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  const Vec3 qv = q.vec();
  const double s = qv.norm();  // sin(θ/2)
  if (s < kSmallAngle) {
    // θ ≈ 2 s, w ≈ 2 qv / w (first-order accurate to O(θ³)).
    return (2.0 / q.w()) * (1.0 - s * s / (3.0 * q.w() * q.w())) * qv;
  }
  const double theta = 2.0 * std::atan2(s, q.w());
  return (theta / s) * qv;
}

Mat3 right_jacobian(const Vec3& w) {
  const double theta2 = w.squaredNorm();
  const Mat3 W = hat(w);
  double a;  // (1 - cos θ) / θ²
  double b;  // (θ - sin θ) / θ³
  if (theta2 < kSmallAngle * kSmallAngle) {
    a = 0.5 - theta2 / 24.0;
    b = 1.0 / 6.0 - theta2 / 120.0;
  } else {
    const double theta = std::sqrt(theta2);
    a = (1.0 - std::cos(theta)) / theta2;
    b = (theta - std::sin(theta)) / (theta2 * theta);
  }
  return Mat3::Identity() - a * W + b * W * W;
}

}  // namespace rvs::so3
