// The onboard camera sensor: frames leave after the latency, stamped with their capture time, in
// order; they show the scene from the drone's pose through the extrinsic; impossible specs are
// refused with the parameter named.
#include "engine/sensors/rgbd_camera.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "engine/assets/asset_manifest.hpp"
#include "perception/perception.hpp"

namespace rvs::engine {
namespace {

Eigen::Isometry3d default_body_T_camera() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << 0, 0, 1, 1, 0, 0, 0, 1, 0;  // camera z → body x, camera x → body y
  T.translation() = Eigen::Vector3d(0.10, 0.0, 0.0);
  return T;
}

struct CameraFixture : ::testing::Test {
  CameraSpec spec;
  std::unique_ptr<RgbdCamera> camera;
  SceneSnapshot scene;
  void SetUp() override {
    camera = std::make_unique<RgbdCamera>(spec, default_body_T_camera(), Random(5));
    const int ball = camera->add_model(load_asset(std::string(RVS_SOURCE_DIR) + "/assets/ball/manifest.json").model);
    SceneItem item;
    item.model = ball;
    item.world_T_item.translation() = Eigen::Vector3d(2.0, 0.5, -1.5);  // 2 m ahead, 0.5 m right
    scene.items.push_back(item);
  }
};

TEST_F(CameraFixture, DeliversAfterTheLatencyStampedWithCaptureTime) {
  Eigen::Isometry3d world_T_body = Eigen::Isometry3d::Identity();
  world_T_body.translation() = Eigen::Vector3d(0, 0, -1.5);
  camera->capture(0.0, world_T_body, &scene);
  EXPECT_EQ(camera->deliver(0.0), nullptr);
  EXPECT_EQ(camera->deliver(spec.latency - 0.001), nullptr);
  camera->capture(1.0 / spec.rate_hz, world_T_body, &scene);  // the next frame while one is in flight
  const RgbdFrame* f = camera->deliver(spec.latency);
  ASSERT_NE(f, nullptr);
  EXPECT_DOUBLE_EQ(f->t_capture, 0.0);
  EXPECT_EQ(f->bgr.cols, spec.width);
  EXPECT_EQ(f->depth.rows, spec.height);
  EXPECT_EQ(f->bgr.type(), CV_8UC3);
  EXPECT_EQ(f->depth.type(), CV_32F);
  EXPECT_EQ(camera->deliver(spec.latency), nullptr) << "one frame per capture";
  const RgbdFrame* g = camera->deliver(1.0 / spec.rate_hz + spec.latency);
  ASSERT_NE(g, nullptr);
  EXPECT_DOUBLE_EQ(g->t_capture, 1.0 / spec.rate_hz);
}

TEST_F(CameraFixture, SeesTheBallWhereTheExtrinsicPutsIt) {
  Eigen::Isometry3d world_T_body = Eigen::Isometry3d::Identity();
  world_T_body.translation() = Eigen::Vector3d(0, 0, -1.5);
  camera->capture(0.0, world_T_body, &scene);
  const RgbdFrame* f = camera->deliver(1.0);
  ASSERT_NE(f, nullptr);
  // In C the ball is at (0.5, 0, 1.9): right of centre, on the middle row.
  const CameraIntrinsics& K = camera->intrinsics();
  const int u = static_cast<int>(std::lround(K.fx * 0.5 / 1.9 + K.cx)), v = static_cast<int>(std::lround(K.cy));
  const cv::Vec3b c = f->bgr.at<cv::Vec3b>(v, u);
  EXPECT_GT(c[1], 150) << "green channel of the tennis ball";
  EXPECT_LT(c[0], 100) << "little blue";
  const float z = f->depth.at<float>(v, u);
  EXPECT_NEAR(z, 1.9 - 0.0335, 0.03) << "front surface, with D455 noise (σ ≈ 7 mm at 1.9 m)";
  EXPECT_EQ(f->depth.at<float>(v, 5), 0.0f) << "nothing within 6 m at the left edge but the backdrop";
}

// The closing note's accuracy table, end to end on rendered pixels: a target ball at 0.5–6 m across
// the image, rendered with D455 depth noise, found by the onboard detector. Error of the ball
// centre in the camera frame.
TEST_F(CameraFixture, PerceptionAccuracyOnRenderedFrames) {
  perception::BlobDetector detector;
  std::vector<perception::Blob> blobs;
  const Eigen::Isometry3d world_T_body = Eigen::Isometry3d::Identity();  // camera at (0.1, 0, 0)
  const Eigen::Isometry3d camera_T_world = (world_T_body * default_body_T_camera()).inverse();
  std::printf("distance_m  rms_error_mm  max_error_mm  model_sigma_mm\n");
  double t = 0.0;
  for (double d : {0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0}) {
    double sum2 = 0.0, worst = 0.0;
    const int n = 12;
    for (int i = 0; i < n; ++i) {
      // Spread across the image: up to 60 % of the half-width and half-height.
      const double ax = 0.6 * std::tan(43.5 * M_PI / 180) * (i % 4 - 1.5) / 1.5;
      const double ay = 0.6 * std::tan(28.0 * M_PI / 180) * (i / 4 - 1.0);
      const Eigen::Vector3d camera_p = Eigen::Vector3d(ax, ay, 1.0).normalized() * d;
      scene.items[0].world_T_item.translation() = camera_T_world.inverse() * camera_p;
      camera->capture(t, world_T_body, &scene);
      const RgbdFrame* f = camera->deliver(t + 1.0);
      ASSERT_NE(f, nullptr);
      t += 2.0;
      detector.detect(*f, &blobs);
      ASSERT_EQ(blobs.size(), 1u) << "ball at " << camera_p.transpose();
      ASSERT_TRUE(blobs[0].has_depth);
      const double e = (blobs[0].camera_p - camera_p).norm();
      sum2 += e * e;
      worst = std::max(worst, e);
    }
    const double rms = std::sqrt(sum2 / n);
    const double sigma = d * d * spec.disparity_sigma / (camera->intrinsics().fx * spec.baseline);
    std::printf("%10.1f  %12.1f  %12.1f  %14.1f\n", d, 1e3 * rms, 1e3 * worst, 1e3 * sigma);
    // The median over the ball's disc beats the per-pixel noise; what is left at range is the
    // ball's size from a blob a few pixels across (2.5 px radius at 6 m).
    EXPECT_LT(rms, 0.005 + sigma) << "at " << d << " m";
  }
}

TEST(RgbdCamera, RefusesImpossibleSpecsNamingTheParameter) {
  CameraSpec spec;
  spec.width = 0;
  try {
    RgbdCamera camera(spec, default_body_T_camera(), Random(1));
    ADD_FAILURE() << "accepted a 0 px wide image";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("image size"), std::string::npos) << e.what();
  }
  spec = CameraSpec{};
  spec.hfov_deg = 200.0;
  EXPECT_THROW(RgbdCamera(spec, default_body_T_camera(), Random(1)), std::invalid_argument);
}

}  // namespace
}  // namespace rvs::engine
