// The GL projection against OpenCV's pinhole model: same pixel to 1e-6 px for points all over the
// image, with an off-centre principal point so that a sign or half-pixel slip shows.
#include "engine/render/pinhole_projection.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <vector>

#include "engine/core/random.hpp"

namespace rvs::engine {
namespace {

// GL window coordinates of camera point p under clip_from_camera, minus GL's half-pixel centres.
Eigen::Vector2d gl_pixel(const Eigen::Matrix4d& clip, const CameraIntrinsics& k, const Eigen::Vector3d& p) {
  const Eigen::Vector4d c = clip * p.homogeneous();
  const Eigen::Vector2d ndc = c.head<2>() / c.w();
  return Eigen::Vector2d((ndc.x() + 1.0) * 0.5 * k.width - 0.5, (ndc.y() + 1.0) * 0.5 * k.height - 0.5);
}

Eigen::Vector2d opencv_pixel(const CameraIntrinsics& k, const Eigen::Vector3d& p) {
  const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  std::vector<cv::Point2d> out;
  cv::projectPoints(std::vector<cv::Point3d>{{p.x(), p.y(), p.z()}}, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K,
                    cv::noArray(), out);
  return Eigen::Vector2d(out[0].x, out[0].y);
}

TEST(PinholeProjection, LandsOnTheSamePixelAsProjectPoints) {
  CameraIntrinsics k = CameraIntrinsics::from_hfov(848, 480, 87.0);
  k.cx += 7.3;  // off-centre, different focal lengths: every term of the matrix matters
  k.cy -= 4.1;
  k.fy *= 1.02;
  const Eigen::Matrix4d clip = clip_from_camera(k, 0.05, 100.0);
  Random rng(11);
  for (int i = 0; i < 200; ++i) {
    const double z = rng.uniform(0.3, 20.0);
    const Eigen::Vector3d p(rng.uniform(-1.0, 1.0) * z, rng.uniform(-0.6, 0.6) * z, z);
    const Eigen::Vector2d expected = opencv_pixel(k, p), got = gl_pixel(clip, k, p);
    EXPECT_NEAR(got.x(), expected.x(), 1e-6) << "point " << p.transpose();
    EXPECT_NEAR(got.y(), expected.y(), 1e-6) << "point " << p.transpose();
  }
}

TEST(PinholeProjection, ClipWIsDepthAndNearFarMapToTheDepthRange) {
  const CameraIntrinsics k = CameraIntrinsics::from_hfov(640, 480, 87.0);
  const Eigen::Matrix4d clip = clip_from_camera(k, 0.05, 100.0);
  for (double z : {0.05, 1.0, 100.0}) {
    const Eigen::Vector4d c = clip * Eigen::Vector4d(0.2, -0.1, z, 1.0);
    EXPECT_DOUBLE_EQ(c.w(), z);
    if (z == 0.05) {
      EXPECT_NEAR(c.z() / c.w(), -1.0, 1e-12);
    }
    if (z == 100.0) {
      EXPECT_NEAR(c.z() / c.w(), 1.0, 1e-12);
    }
  }
}

TEST(PinholeProjection, ImageTopIsWindowRowZero) {
  // glReadPixels returns window row 0 first, so image row 0 (the top, y < 0) must be there.
  const CameraIntrinsics k = CameraIntrinsics::from_hfov(640, 480, 87.0);
  const Eigen::Matrix4d clip = clip_from_camera(k, 0.05, 100.0);
  const Eigen::Vector3d top_left(-k.cx / k.fx, -k.cy / k.fy, 1.0);  // projects to pixel (0, 0)
  const Eigen::Vector2d w = gl_pixel(clip, k, top_left);
  EXPECT_NEAR(w.x(), 0.0, 1e-9);
  EXPECT_NEAR(w.y(), 0.0, 1e-9);
}

}  // namespace
}  // namespace rvs::engine
