// The operator window's 3D view camera: the episode video's chase camera (engine ChaseCamera:
// behind, right of and above the drone, following its heading, low-passed in simulated time) with
// the operator's orbit and zoom as an offset from it, so a right drag looks from another side and
// the view still follows the drone; the offset's reset is the chase view again.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "engine/sim/chase_view.hpp"

namespace rvs::view {

/// The operator's change to the chase view: a swing about the drone and a zoom.
struct ViewOffset {
  double yaw = 0.0;    ///< rad, about the world's down axis through the drone
  double pitch = 0.0;  ///< rad, added to the camera's elevation above the drone
  double zoom = 1.0;   ///< × the chase distance

  /// A right drag by (dx, dy) px: sideways swings, up and down raises or lowers the camera.
  void orbit(double dx_px, double dy_px) {
    yaw -= 0.008 * dx_px;
    pitch = std::clamp(pitch + 0.008 * dy_px, -1.6, 1.6);
  }
  /// Wheel clicks: forward comes closer.
  void zoom_by(double wheel) { zoom = std::clamp(zoom * std::pow(0.9, wheel), 0.4, 10.0); }
  bool is_chase() const { return yaw == 0.0 && pitch == 0.0 && zoom == 1.0; }
};

/// The chase camera's pose moved by the offset: its position swung by `yaw` about the vertical
/// through the drone, its elevation raised by `pitch` (kept between just below the drone's height
/// and almost overhead, where look_at's "down" still exists) and its distance scaled by `zoom`; it
/// keeps looking where the chase camera looks, swung likewise (at the drone, or between the drone
/// and an incoming ball). No offset: the chase pose itself.
inline Eigen::Isometry3d offset_view(const Eigen::Isometry3d& world_T_chase, const Eigen::Vector3d& drone, const ViewOffset& o) {
  if (o.is_chase()) return world_T_chase;
  const Eigen::Vector3d camera = world_T_chase.translation(), axis = world_T_chase.linear().col(2);
  const Eigen::Vector3d aim = camera + axis * (drone - camera).dot(axis);  // the aim at the drone's depth
  const Eigen::Vector3d v = camera - drone;
  const double r = v.norm();
  const double yaw = std::atan2(v.y(), v.x()) + o.yaw;
  const double elevation = std::clamp(std::asin(std::clamp(-v.z() / r, -1.0, 1.0)) + o.pitch, -0.15, 1.45);
  const Eigen::Vector3d direction(std::cos(elevation) * std::cos(yaw), std::cos(elevation) * std::sin(yaw), -std::sin(elevation));
  const Eigen::Vector3d swung_aim = drone + Eigen::AngleAxisd(o.yaw, Eigen::Vector3d::UnitZ()) * (aim - drone);
  return engine::look_at(drone + o.zoom * r * direction, swung_aim);
}

}  // namespace rvs::view
