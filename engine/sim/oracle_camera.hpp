// Oracle perception: what an ideal detector would report from ground truth, with D455-like noise
// (σ_z = z² s/(f b) along the optical axis, centroid noise across it), limited to the field of
// view and depth range, and delivered after a capture-to-delivery latency. Until the EGL camera
// exists this is the onboard stack's only view of the targets.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "engine/core/random.hpp"
#include "engine/sim/scenario_spec.hpp"
#include "interface/onboard_io.hpp"

namespace rvs::engine {

/// One object the camera may see: its id for the onboard tracker (targets 0 … kMaxTargets-1; kObstacleId).
struct OracleObject {
  int id = -1;
  Eigen::Vector3d world_p = Eigen::Vector3d::Zero();
};

class OracleCamera {
 public:
  OracleCamera(const CameraSpec& spec, const Eigen::Isometry3d& body_T_camera, Random rng);

  /// Captures a frame at time t of the objects, seen from the drone pose.
  void capture(double t, const Eigen::Isometry3d& world_T_body, const std::vector<OracleObject>& objects);
  /// The oldest captured frame whose delivery time has come, if any.
  bool deliver(double t, TargetMeasurements* out);

  /// Whether a camera-frame point is inside the field of view and depth range.
  bool visible(const Eigen::Vector3d& camera_p) const;
  double focal_px() const { return focal_px_; }
  /// The camera frame's pose in the world inverted, for the drone at world_T_body: a world point
  /// times it is the point as the camera sees it (the argument of visible()).
  Eigen::Isometry3d camera_T_world(const Eigen::Isometry3d& world_T_body) const { return (world_T_body * body_T_camera_).inverse(); }
  double period() const { return 1.0 / spec_.rate_hz; }

 private:
  static constexpr int kQueue = 16;
  CameraSpec spec_;
  CameraIntrinsics K_;
  Eigen::Isometry3d body_T_camera_;
  Random rng_;
  double focal_px_;
  std::array<TargetMeasurements, kQueue> queue_{};
  int head_ = 0, size_ = 0;
};

}  // namespace rvs::engine
