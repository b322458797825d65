// Image-moment IBVS with a cascaded attitude loop (see ibvs.hpp).
#include "control/ibvs.hpp"

#include <algorithm>
#include <cmath>

namespace rvs {
namespace {

// The principal axis has period π: the error to the goal's, wrapped into (−π/2, π/2].
double wrap_half_turn(double a) {
  while (a > M_PI / 2) a -= M_PI;
  while (a <= -M_PI / 2) a += M_PI;
  return a;
}

}  // namespace

std::string IbvsSettings::validate() const {
  if (!(k_position > 0 && k_velocity > 0 && k_yaw >= 0 && k_attitude > 0)) {
    return "ibvs gains: k_position, k_velocity and k_attitude must be positive, k_yaw non-negative";
  }
  if (!(max_tilt > 0 && max_tilt < 1.5)) return "ibvs max_tilt must be in (0, 1.5) rad";
  if (min_points < 3 || min_points > kMaxTargets) return "ibvs min_points must be 3 or 4";
  if ((u_min.array() > u_max.array()).any()) return "ibvs bounds: u_min must not exceed u_max";
  return {};
}

Mat3 virtual_R_body(const Vec3& body_gravity) {
  const Vec3 down = body_gravity.normalized();
  // The heading: the body x axis made level (the y axis if the drone points straight up or down).
  Vec3 forward = Vec3::UnitX() - Vec3::UnitX().dot(down) * down;
  if (forward.norm() < 1e-3) forward = Vec3::UnitY() - Vec3::UnitY().dot(down) * down;
  forward.normalize();
  const Vec3 right = down.cross(forward);
  Mat3 R;
  R.row(0) = right.transpose();      // image x: right
  R.row(1) = -forward.transpose();   // image y: backward, so the image top is forward
  R.row(2) = down.transpose();       // optical axis: gravity
  return R;
}

ImageMoments image_moments(const std::array<Vec3, kMaxTargets>& camera_points, int count, const Mat3& body_R_camera,
                           const Vec3& body_gravity, double area_goal, double depth_goal) {
  ImageMoments m;
  const Mat3 virtual_R_camera = virtual_R_body(body_gravity) * body_R_camera;
  std::array<Eigen::Vector2d, kMaxTargets> xy;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (int k = 0; k < count && k < kMaxTargets; ++k) {
    const Vec3 ray = virtual_R_camera * camera_points[k];  // only the direction: an image point
    if (!(ray.z() > 1e-3 * ray.norm())) return m;         // behind the virtual image plane
    xy[m.points] = ray.head<2>() / ray.z();
    centroid += xy[m.points++];
  }
  if (m.points < 3) return m;
  centroid /= m.points;
  double mu20 = 0.0, mu02 = 0.0, mu11 = 0.0;
  for (int k = 0; k < m.points; ++k) {
    const Eigen::Vector2d d = xy[k] - centroid;
    mu20 += d.x() * d.x();
    mu02 += d.y() * d.y();
    mu11 += d.x() * d.y();
  }
  m.area = mu20 + mu02;
  if (!(m.area > 0.0) || !std::isfinite(m.area)) return m;
  const double a_n = depth_goal * std::sqrt(area_goal / m.area);
  m.s = Vec3(a_n * centroid.x(), a_n * centroid.y(), a_n);
  m.alpha = 0.5 * std::atan2(2.0 * mu11, mu20 - mu02);
  m.valid = m.s.allFinite() && std::isfinite(m.alpha);
  return m;
}

IbvsController::IbvsController(const IbvsSettings& settings) : settings_(settings) {}

void IbvsController::set_goal(const std::array<Vec3, kMaxTargets>& camera_points, int count, const Mat3& body_R_camera,
                              double gravity) {
  body_R_camera_ = body_R_camera;
  const Vec3 level = Vec3(0.0, 0.0, gravity);
  // Z*: the targets' mean depth below the level virtual camera at the goal.
  const Mat3 virtual_R_camera = virtual_R_body(level) * body_R_camera;
  depth_goal_ = 0.0;
  for (int k = 0; k < count; ++k) depth_goal_ += (virtual_R_camera * camera_points[k]).z() / count;
  const ImageMoments raw = image_moments(camera_points, count, body_R_camera, level, 1.0, 1.0);
  goal_ = image_moments(camera_points, count, body_R_camera, level, raw.area, depth_goal_);
}

IbvsController::Result IbvsController::command(const std::array<Vec3, kMaxTargets>& camera_points, int count,
                                               const Vec3& body_gravity, const Vec3& body_velocity) const {
  Result r;
  const Mat3 V_R_B = virtual_R_body(body_gravity);
  const Vec3 virtual_v = V_R_B * body_velocity;
  Vec3 acceleration = -settings_.k_velocity * virtual_v;  // without features: hold still
  double yaw_rate = 0.0;
  if (goal_.valid && count >= settings_.min_points) {
    r.features = image_moments(camera_points, count, body_R_camera_, body_gravity, goal_.area, depth_goal_);
  }
  if (r.features.valid) {
    r.servoing = true;
    // ṡ = −v − ψ̇ e3 × s: the centroid moves against the camera, so the camera follows the error.
    r.feature_error = r.features.s - goal_.s;
    r.alpha_error = wrap_half_turn(r.features.alpha - goal_.alpha);
    acceleration += settings_.k_position * r.feature_error;
    yaw_rate = settings_.k_yaw * r.alpha_error;  // α̇ = −ψ̇ for a downward virtual camera
  }
  r.command = cascade(acceleration, yaw_rate, V_R_B, body_gravity);
  return r;
}

// The cascade: the demanded acceleration a (V) needs the thrust a_T b3 = g e3 − a; its direction
// (tilt-limited) is the attitude goal, reached by ω = k_attitude (b3 × b3_d); the yaw rate is about
// gravity. The thrust is the demand's component along the current thrust axis.
Vec4 IbvsController::cascade(const Vec3& virtual_acceleration, double yaw_rate, const Mat3& V_R_B,
                             const Vec3& body_gravity) const {
  const double g = body_gravity.norm();
  Vec3 f = Vec3(0.0, 0.0, g) - virtual_acceleration;
  f.z() = std::max(f.z(), 0.2 * g);
  const double horizontal = f.head<2>().norm(), limit = f.z() * std::tan(settings_.max_tilt);
  if (horizontal > limit) f.head<2>() *= limit / horizontal;
  const Vec3 b3_desired = f.normalized();
  const Vec3 b3 = V_R_B.col(2);  // the body z axis in V
  const Vec3 body_rate = V_R_B.transpose() * (settings_.k_attitude * b3.cross(b3_desired)) +
                         yaw_rate * body_gravity.normalized();
  Vec4 u;
  u << body_rate, std::max(0.0, f.dot(b3));
  return u.cwiseMax(settings_.u_min).cwiseMin(settings_.u_max);
}

}  // namespace rvs
