// The image-based visual-servoing baseline the paper compares against (Sec. IV-A, ref. [6]: Zhang,
// Shi and Sheng, IEEE/ASME TMech 26(2), 2021, after the virtual-camera IBVS of ref. [5]).
//
// Features: image moments of the target points on a *virtual* image plane — a camera at the real
// camera's centre whose optical axis is gravity and whose image axes follow the heading — so that
// roll and pitch leave the features unchanged. The variant implemented is the classic decoupled set
// for a downward camera over coplanar ground targets:
//   x_g, y_g centroid; μ_ij central moments; a = μ20 + μ02;
//   a_n = Z* √(a*/a),  x_n = a_n x_g,  y_n = a_n y_g,  α = ½ atan2(2 μ11, μ20 − μ02),
// chosen because (x_n, y_n, a_n) is then exactly the targets' centroid in the virtual frame (m), so
// its derivative is minus the velocity (plus a yaw term) and the servo law is a linear PD on metres;
// α follows the yaw alone. (α needs an anisotropic layout: a square's moments have no axis.)
//
// Control: an acceleration-level servo law (the virtual control of refs. [6], [7], [9]) with a yaw
// rate demand from α, then the cascade the paper names as IBVS's handicap: the demanded acceleration
// becomes a thrust direction, and an attitude loop of bandwidth k_attitude turns the tilt error into
// body rates. The commands are clamped to the iMPC's bounds, so the comparison is fair.
#pragma once

#include <array>
#include <string>

#include "interface/onboard_io.hpp"
#include "interface/onboard_settings.hpp"
#include "interface/eigen_types.hpp"

namespace rvs {

/// The moment features of one view on the virtual image plane.
struct ImageMoments {
  bool valid = false;
  Vec3 s = Vec3::Zero();  ///< (x_n, y_n, a_n) in the virtual frame V (m, at the goal's depth scale)
  double alpha = 0.0;     ///< rad, orientation of the points' principal axis
  double area = 0.0;      ///< a = μ20 + μ02 (normalised image units²)
  int points = 0;
};

/// The virtual camera V: z along gravity, x to the right of the heading, y backward (a level
/// downward camera whose image top is forward). body_gravity is gravity in B (any length).
Mat3 virtual_R_body(const Vec3& body_gravity);

/// Moments of the points (camera frame C, only their rays are used) on the virtual image plane.
/// area_goal and depth_goal define a_n (use area itself and the depth for the goal view).
ImageMoments image_moments(const std::array<Vec3, kMaxTargets>& camera_points, int count, const Mat3& body_R_camera,
                           const Vec3& body_gravity, double area_goal, double depth_goal);

class IbvsController {
 public:
  explicit IbvsController(const IbvsSettings& settings);

  /// The goal view: the targets' positions in C at the goal pose, level. Computes s*, α*, a*, Z*.
  void set_goal(const std::array<Vec3, kMaxTargets>& camera_points, int count, const Mat3& body_R_camera, double gravity);
  bool has_goal() const { return goal_.valid; }

  struct Result {
    Vec4 command = Vec4::Zero();  ///< (ω, a_T), inside the bounds
    ImageMoments features;
    Vec3 feature_error = Vec3::Zero();  ///< s − s* (m, V)
    double alpha_error = 0.0;           ///< rad
    bool servoing = false;              ///< false: too few points, velocity damping only
  };

  /// One control step from the latest target points (C), the estimated gravity and velocity (B).
  Result command(const std::array<Vec3, kMaxTargets>& camera_points, int count, const Vec3& body_gravity,
                 const Vec3& body_velocity) const;

  const ImageMoments& goal() const { return goal_; }

 private:
  Vec4 cascade(const Vec3& virtual_acceleration, double yaw_rate, const Mat3& V_R_B, const Vec3& body_gravity) const;

  IbvsSettings settings_;
  Mat3 body_R_camera_ = Mat3::Identity();
  ImageMoments goal_;
  double depth_goal_ = 1.0;
};

}  // namespace rvs
