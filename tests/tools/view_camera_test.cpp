// The operator window's camera: the episode video's chase pose, and the operator's orbit and zoom
// as an offset from it that keeps the drone in view.
#include "view_camera.hpp"

#include <gtest/gtest.h>

namespace rvs::view {
namespace {

const Eigen::Vector3d kDrone(1.0, 2.0, -1.5);

// Behind (-x), right and above the drone, as the chase camera places itself.
Eigen::Isometry3d chase_pose() { return engine::look_at(kDrone + Eigen::Vector3d(-2.2, 0.8, -0.6), kDrone); }

// The drone's direction from the camera against the camera's optical axis (rad).
double off_axis(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d to_drone = (kDrone - T.translation()).normalized(), axis = T.linear().col(2);
  return std::atan2(to_drone.cross(axis).norm(), to_drone.dot(axis));  // acos loses digits near 0
}

double elevation(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d v = T.translation() - kDrone;
  return std::asin(-v.z() / v.norm());
}

TEST(ViewCamera, WithoutAnOffsetItIsTheChaseView) {
  const ViewOffset none;
  EXPECT_TRUE(none.is_chase());
  EXPECT_TRUE(offset_view(chase_pose(), kDrone, none).isApprox(chase_pose(), 1e-15));
}

TEST(ViewCamera, AnOrbitSwingsAboutTheDroneAndKeepsLookingAtIt) {
  ViewOffset half_turn;
  half_turn.yaw = M_PI;
  const Eigen::Isometry3d T = offset_view(chase_pose(), kDrone, half_turn);
  const Eigen::Vector3d chase = chase_pose().translation() - kDrone, swung = T.translation() - kDrone;
  EXPECT_NEAR(swung.norm(), chase.norm(), 1e-12) << "the same distance";
  EXPECT_NEAR(swung.z(), chase.z(), 1e-12) << "the same height";
  EXPECT_TRUE(swung.head<2>().isApprox(-chase.head<2>(), 1e-12)) << "the other side: in front of the drone";
  EXPECT_NEAR(off_axis(T), 0.0, 1e-9);

  ViewOffset up;
  up.orbit(0.0, 100.0);  // a drag downwards by 100 px raises the camera
  const Eigen::Isometry3d raised = offset_view(chase_pose(), kDrone, up);
  EXPECT_GT(elevation(raised), elevation(chase_pose()) + 0.5);
  EXPECT_NEAR(off_axis(raised), 0.0, 1e-9);
  up.orbit(0.0, 1000.0);
  const Eigen::Isometry3d top = offset_view(chase_pose(), kDrone, up);
  EXPECT_LE(elevation(top), 1.45 + 1e-12) << "never straight overhead";
  EXPECT_GT((top.translation() - kDrone).head<2>().dot((chase_pose().translation() - kDrone).head<2>()), 0.0)
      << "nor over the top to the other side";
}

TEST(ViewCamera, TheWheelZoomsTowardsTheDrone) {
  ViewOffset o;
  o.zoom_by(-6.6);  // out: 0.9^-6.6 ≈ 2
  const Eigen::Isometry3d T = offset_view(chase_pose(), kDrone, o);
  EXPECT_NEAR((T.translation() - kDrone).norm(), o.zoom * (chase_pose().translation() - kDrone).norm(), 1e-12);
  EXPECT_GT(o.zoom, 1.9);
  EXPECT_FALSE(o.is_chase());
  o = {};  // the C key / Chase view button
  EXPECT_TRUE(o.is_chase());
}

}  // namespace
}  // namespace rvs::view
