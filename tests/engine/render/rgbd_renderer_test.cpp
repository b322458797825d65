// Real EGL frames checked against independent models: the tennis ball where cv::projectPoints puts
// it and at the ray–sphere depth of its front surface, the ground plane's analytic depth, the
// range gate, colours, the noise model, and which EGL platform was chosen.
#include "engine/render/rgbd_renderer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <string>
#include <thread>
#include <vector>

#include "engine/assets/asset_manifest.hpp"
#include "engine/sensors/depth_noise.hpp"
#include "engine/sim/scenario_spec.hpp"

namespace rvs::engine {
namespace {

const Eigen::Vector3f kBallColour(0.78f, 0.88f, 0.18f);  // assets/ball/manifest.json

// Optical frame of a camera at world_p looking north, level (DESIGN §3: camera z → world x).
Eigen::Isometry3d camera_looking_north(const Eigen::Vector3d& world_p) {
  Eigen::Isometry3d world_T_camera = Eigen::Isometry3d::Identity();
  world_T_camera.linear() << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  world_T_camera.translation() = world_p;
  return world_T_camera;
}

cv::Point2d project_points(const CameraIntrinsics& k, const Eigen::Vector3d& camera_p) {
  const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  std::vector<cv::Point2d> out;
  cv::projectPoints(std::vector<cv::Point3d>{{camera_p.x(), camera_p.y(), camera_p.z()}}, cv::Vec3d(0, 0, 0),
                    cv::Vec3d(0, 0, 0), K, cv::noArray(), out);
  return out[0];
}

// Depth (along the optical axis) where the ray of pixel (u, v) first meets the sphere (c, r);
// 0 if it misses. *cos_incidence: cosine between the ray and the surface normal there.
double ray_sphere_depth(const CameraIntrinsics& k, double u, double v, const Eigen::Vector3d& c, double r,
                        double* cos_incidence = nullptr) {
  const Eigen::Vector3d d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);  // z component 1: t is depth
  const double a = d.squaredNorm(), b = d.dot(c), disc = b * b - a * (c.squaredNorm() - r * r);
  if (disc < 0.0) return 0.0;
  const double t = (b - std::sqrt(disc)) / a;
  if (cos_incidence) *cos_incidence = (t * d - c).normalized().dot(d.normalized());  // outward normal · ray
  return t;
}

struct BallPixels {
  int count = 0;
  cv::Point2d centroid;
};

BallPixels pixels_with_depth(const cv::Mat& depth) {
  BallPixels b;
  double su = 0, sv = 0;
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u)
      if (depth.at<float>(v, u) > 0.f) {
        ++b.count;
        su += u;
        sv += v;
      }
  if (b.count) b.centroid = cv::Point2d(su / b.count, sv / b.count);
  return b;
}

cv::Vec3b bgr_of(const Eigen::Vector3f& rgb) {
  auto byte = [](float c) { return static_cast<uchar>(std::lround(c * 255.f)); };
  return cv::Vec3b(byte(rgb.z()), byte(rgb.y()), byte(rgb.x()));
}

int colour_distance(const cv::Vec3b& a, const cv::Vec3b& b) {
  int d = 0;
  for (int i = 0; i < 3; ++i) d = std::max(d, std::abs(int(a[i]) - int(b[i])));
  return d;
}

// One renderer (one EGL context, one shader compile) for the whole suite.
class RgbdRendererTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    RendererSettings s;
    s.intrinsics = CameraSpec{}.intrinsics();
    renderer_ = new RgbdRenderer(s);
    ball_model_ = new Model(load_asset(std::string(RVS_SOURCE_DIR) + "/assets/ball/manifest.json").model);
    ball_ = renderer_->add_model(*ball_model_);
    radius_ = 0.0;
    for (const auto& p : ball_model_->parts)
      for (const auto& v : p.vertices) radius_ = std::max(radius_, v.norm());
  }
  static void TearDownTestSuite() {
    delete renderer_;
    delete ball_model_;
  }

  const CameraIntrinsics& k() const { return renderer_->settings().intrinsics; }

  // The ball alone (no ground, no backdrop), camera at the world origin: camera frame = world.
  void render_ball(const Eigen::Vector3d& camera_p, cv::Mat* bgr, cv::Mat* depth,
                   Eigen::Vector3f colour = Eigen::Vector3f::Constant(-1.f)) {
    SceneSnapshot scene;
    scene.ground = scene.backdrop = false;
    SceneItem item;
    item.model = ball_;
    item.world_T_item.translation() = camera_p;
    item.colour = colour;
    scene.items.push_back(item);
    renderer_->render(scene, bgr, depth);
  }

  static RgbdRenderer* renderer_;
  static Model* ball_model_;
  static int ball_;
  static double radius_;
};
RgbdRenderer* RgbdRendererTest::renderer_ = nullptr;
Model* RgbdRendererTest::ball_model_ = nullptr;
int RgbdRendererTest::ball_ = -1;
double RgbdRendererTest::radius_ = 0.0;

// Ball centres (camera frame, m) across the image and 0.5–6 m. Close balls stay near the optical
// axis: off axis a sphere's image is an ellipse whose centre lies outward of the projected centre
// by ≈ f tanθ sec²θ (r/d)² (3 px at 0.5 m and 40°), which is perspective, not a renderer error.
const std::vector<Eigen::Vector3d> kBallPoses = {
    {0.0, 0.0, 0.5},    {0.1, -0.05, 0.6},  {-0.15, 0.08, 0.8}, {0.3, 0.15, 1.0},   {-0.8, -0.3, 2.0},
    {1.5, 0.6, 2.5},    {-2.5, -1.0, 3.5},  {2.8, 1.5, 4.5},    {-3.5, 1.6, 5.5},   {0.4, -0.9, 6.0},
    {0.02, 0.01, 1.25}, {-1.9, 1.05, 3.0},
};

TEST_F(RgbdRendererTest, BallCentroidIsWhereProjectPointsPutsItsCentre) {
  cv::Mat bgr, depth;
  for (const Eigen::Vector3d& c : kBallPoses) {
    render_ball(c, &bgr, &depth);
    const BallPixels ball = pixels_with_depth(depth);
    const cv::Point2d expected = project_points(k(), c);
    ASSERT_GT(ball.count, 10) << "ball at " << c.transpose();
    EXPECT_LE(cv::norm(ball.centroid - expected), 1.0)
        << "ball at " << c.transpose() << ": centroid " << ball.centroid << " vs projectPoints " << expected;
    // The disc covers the sphere's solid angle π (r/d)² over a pixel's, cos³θ / f², off axis by θ.
    const double cos_theta = c.z() / c.norm();
    const double expected_area = M_PI * std::pow(k().fx * radius_ / c.norm(), 2) / std::pow(cos_theta, 3);
    EXPECT_NEAR(ball.count, expected_area, 0.1 * expected_area + 6.0) << "ball at " << c.transpose();
  }
}

TEST_F(RgbdRendererTest, BallDepthIsItsFrontSurfaceToAMillimetre) {
  cv::Mat bgr, depth;
  for (const Eigen::Vector3d& c : kBallPoses) {
    render_ball(c, &bgr, &depth);
    const cv::Point2d centre = project_points(k(), c);
    const int u0 = static_cast<int>(std::lround(centre.x)), v0 = static_cast<int>(std::lround(centre.y));
    const double front = ray_sphere_depth(k(), u0, v0, c, radius_);
    EXPECT_NEAR(depth.at<float>(v0, u0), front, 1e-3) << "ball at " << c.transpose();
    // ≈ distance − radius, scaled onto the optical axis.
    EXPECT_NEAR(front, (c.norm() - radius_) * c.z() / c.norm(), 2e-3);
    // Every pixel whose ray meets the sphere squarely (away from the faceted rim).
    int checked = 0;
    for (int v = 0; v < depth.rows; ++v)
      for (int u = 0; u < depth.cols; ++u) {
        double cos_incidence = 0.0;
        const double z = ray_sphere_depth(k(), u, v, c, radius_, &cos_incidence);
        if (z == 0.0 || cos_incidence > -0.5) continue;
        ++checked;
        ASSERT_NEAR(depth.at<float>(v, u), z, 1e-3) << "pixel " << u << "," << v << ", ball at " << c.transpose();
      }
    EXPECT_GT(checked, 0);
  }
}

TEST_F(RgbdRendererTest, NoisyBallDepthStaysWithinThreeSigmaOfTheNoiseModel) {
  DepthNoiseSpec spec;
  spec.focal_px = k().fx;
  DepthNoise noise(spec, Random(5));
  cv::Mat bgr, clean, depth;
  int inside = 0, total = 0;
  double sum_normalised = 0.0, sum_squared = 0.0;
  for (const Eigen::Vector3d& c : {Eigen::Vector3d(0.1, 0.0, 0.8), Eigen::Vector3d(-0.3, 0.2, 1.5),
                                   Eigen::Vector3d(0.5, -0.2, 3.0), Eigen::Vector3d(-0.6, 0.3, 5.0)}) {
    render_ball(c, &bgr, &clean);
    for (int frame = 0; frame < 5; ++frame) {
      clean.copyTo(depth);
      noise.apply(&depth);
      for (int v = 0; v < depth.rows; ++v)
        for (int u = 0; u < depth.cols; ++u) {
          double cos_incidence = 0.0;
          const double z = ray_sphere_depth(k(), u, v, c, radius_, &cos_incidence);
          if (z == 0.0 || cos_incidence > -0.5) continue;
          const double sigma = noise.sigma(z);
          // Against the sphere, allowing for the facets of the mesh (< 0.3 mm, see above).
          ++total;
          inside += std::abs(depth.at<float>(v, u) - z) <= 3.0 * sigma + 3e-4;
          // Against the noise-free frame: the noise itself, in units of the model's σ.
          const double r = (depth.at<float>(v, u) - clean.at<float>(v, u)) / sigma;
          sum_normalised += r;
          sum_squared += r * r;
        }
    }
  }
  ASSERT_GT(total, 3000);
  EXPECT_GT(static_cast<double>(inside) / total, 0.99) << "a Gaussian has 99.7 % within 3σ";
  EXPECT_NEAR(sum_normalised / total, 0.0, 3.0 / std::sqrt(total)) << "biased depth";
  EXPECT_NEAR(std::sqrt(sum_squared / total), 1.0, 0.05) << "noise not as large as the model says";
}

TEST_F(RgbdRendererTest, DepthOutsideTheRangeIsZeroButTheBallStillShows) {
  cv::Mat bgr, depth;
  for (const Eigen::Vector3d& c : {Eigen::Vector3d(0, 0, 0.25), Eigen::Vector3d(0, 0, 6.5), Eigen::Vector3d(0.5, 0, 9.0)}) {
    render_ball(c, &bgr, &depth);
    EXPECT_EQ(cv::countNonZero(depth), 0) << "ball at " << c.transpose();
    const cv::Point2d centre = project_points(k(), c);
    const cv::Vec3b seen = bgr.at<cv::Vec3b>(static_cast<int>(std::lround(centre.y)), static_cast<int>(std::lround(centre.x)));
    EXPECT_LE(colour_distance(seen, bgr_of(kBallColour)), 6) << "ball at " << c.transpose() << ": " << seen;
  }
}

TEST_F(RgbdRendererTest, BallShowsItsOwnColourFacingTheCameraAndAnItemColourWhenGiven) {
  cv::Mat bgr, depth;
  const Eigen::Vector3d c(0.0, 0.0, 1.5);
  const cv::Point2d centre = project_points(k(), c);
  const int u0 = static_cast<int>(std::lround(centre.x)), v0 = static_cast<int>(std::lround(centre.y));
  render_ball(c, &bgr, &depth);
  EXPECT_LE(colour_distance(bgr.at<cv::Vec3b>(v0, u0), bgr_of(kBallColour)), 4) << bgr.at<cv::Vec3b>(v0, u0);
  // The rim is shaded darker, the outside is black (no ground, no backdrop).
  int rim = u0;
  while (depth.at<float>(v0, rim - 1) > 0.f) --rim;
  EXPECT_NEAR(u0 - rim, k().fx * radius_ / c.z(), 1.0);
  EXPECT_LT(bgr.at<cv::Vec3b>(v0, rim)[1], bgr.at<cv::Vec3b>(v0, u0)[1] - 30);
  EXPECT_EQ(bgr.at<cv::Vec3b>(v0, rim - 2), cv::Vec3b(0, 0, 0));
  render_ball(c, &bgr, &depth, Eigen::Vector3f(0.9f, 0.1f, 0.2f));
  EXPECT_LE(colour_distance(bgr.at<cv::Vec3b>(v0, u0), bgr_of(Eigen::Vector3f(0.9f, 0.1f, 0.2f))), 4);
}

TEST_F(RgbdRendererTest, ModelPartsRenderInTheirOwnColours) {
  // Two square plates facing the camera, left red, right blue, 2 m ahead.
  Model plates;
  plates.name = "plates";
  for (int side : {-1, 1}) {
    TriangleMesh part;
    part.name = side < 0 ? "left" : "right";
    part.colour = side < 0 ? Eigen::Vector3f(0.8f, 0.1f, 0.1f) : Eigen::Vector3f(0.1f, 0.2f, 0.9f);
    const double x0 = side < 0 ? -0.3 : 0.1, x1 = x0 + 0.2;
    part.vertices = {{x0, -0.1, 0}, {x1, -0.1, 0}, {x1, 0.1, 0}, {x0, 0.1, 0}};
    // Counter-clockwise seen from the camera at −z (x right, y down).
    part.triangles = {{0, 2, 1}, {0, 3, 2}};
    plates.parts.push_back(part);
  }
  const int handle = renderer_->add_model(plates);
  SceneSnapshot scene;
  scene.ground = scene.backdrop = false;
  SceneItem item;
  item.model = handle;
  item.world_T_item.translation() = Eigen::Vector3d(0, 0, 2.0);
  scene.items.push_back(item);
  cv::Mat bgr, depth;
  renderer_->render(scene, &bgr, &depth);
  for (int side : {-1, 1}) {
    const Eigen::Vector3d p(side < 0 ? -0.2 : 0.2, 0.0, 2.0);
    const cv::Point2d px = project_points(k(), p);
    const cv::Vec3b seen = bgr.at<cv::Vec3b>(static_cast<int>(px.y), static_cast<int>(px.x));
    EXPECT_LE(colour_distance(seen, bgr_of(plates.parts[side < 0 ? 0 : 1].colour)), 4) << seen;
    EXPECT_NEAR(depth.at<float>(static_cast<int>(px.y), static_cast<int>(px.x)), 2.0f, 1e-4f);
  }
}

TEST_F(RgbdRendererTest, BallCentredJustOutsideTheImageStillShowsItsEdge) {
  // Frustum culling must not drop a ball whose centre is off the image but whose side is on it.
  cv::Mat bgr, depth;
  const double z = 1.0, r_px = k().fx * radius_ / z;
  for (int side : {-1, 1}) {
    const double u = side < 0 ? -0.5 - 0.5 * r_px : k().width - 0.5 + 0.5 * r_px;
    render_ball(Eigen::Vector3d((u - k().cx) / k().fx * z, 0.0, z), &bgr, &depth);
    const int edge = side < 0 ? 0 : k().width - 1;
    EXPECT_GT(depth.at<float>(static_cast<int>(k().cy), edge), 0.f) << "side " << side;
  }
  // Behind the camera: nothing.
  render_ball(Eigen::Vector3d(0, 0, -1.0), &bgr, &depth);
  EXPECT_EQ(cv::countNonZero(depth), 0);
}

TEST_F(RgbdRendererTest, NearerBallHidesAFartherOne) {
  SceneSnapshot scene;
  scene.ground = scene.backdrop = false;
  for (double z : {3.0, 1.0}) {  // the far one first: the depth test, not the order, decides
    SceneItem item;
    item.model = ball_;
    item.world_T_item.translation() = Eigen::Vector3d(0, 0, z);
    scene.items.push_back(item);
  }
  cv::Mat bgr, depth;
  renderer_->render(scene, &bgr, &depth);
  const cv::Point2d c = project_points(k(), Eigen::Vector3d(0, 0, 1));
  EXPECT_NEAR(depth.at<float>(static_cast<int>(std::lround(c.y)), static_cast<int>(std::lround(c.x))), 1.0 - radius_, 1e-3);
}

TEST_F(RgbdRendererTest, GroundAndBackdropAppearWhereExpected) {
  const RendererSettings& s = renderer_->settings();
  const double height = 1.5;
  SceneSnapshot scene;
  scene.world_T_camera = camera_looking_north(Eigen::Vector3d(0.3, -0.2, -height));
  cv::Mat bgr, depth;
  renderer_->render(scene, &bgr, &depth);
  const cv::Vec3b sky = bgr_of(s.backdrop_colour);
  const cv::Vec3b checker[2] = {bgr_of(s.ground_colour_a), bgr_of(s.ground_colour_b)};
  int ground_checked = 0;
  for (int v = 0; v < depth.rows; v += 7) {
    for (int u = 0; u < depth.cols; u += 11) {
      const cv::Vec3b seen = bgr.at<cv::Vec3b>(v, u);
      const float d = depth.at<float>(v, u);
      if (std::abs(v - k().cy) <= 2) continue;  // the horizon itself
      if (v < k().cy) {  // above the horizon: the backdrop, beyond any depth range
        EXPECT_LE(colour_distance(seen, sky), 1) << "pixel " << u << "," << v << ": " << seen;
        EXPECT_EQ(d, 0.f);
        continue;
      }
      const double z = height * k().fy / (v - k().cy);  // ground depth along the optical axis
      if (z > 0.9 * s.ground_extent) continue;          // where the ground ends
      const double north = 0.3 + z, east = -0.2 + z * (u - k().cx) / k().fx;
      const double fn = north - std::floor(north), fe = east - std::floor(east);
      if (std::min({fn, 1 - fn, fe, 1 - fe}) < 0.05 * z) continue;  // too close to a checker edge
      const int parity = static_cast<int>(std::floor(north) + std::floor(east)) & 1;
      EXPECT_LE(colour_distance(seen, checker[parity]), 1) << "pixel " << u << "," << v << ": " << seen;
      if (z >= s.min_range && z <= s.max_range) {
        EXPECT_NEAR(d, z, 1e-3 + 1e-4 * z) << "pixel " << u << "," << v;
        ++ground_checked;
      } else {
        EXPECT_EQ(d, 0.f) << "pixel " << u << "," << v << " at " << z << " m";
      }
    }
  }
  EXPECT_GT(ground_checked, 100);

  // Looking straight up: all sky.
  scene.world_T_camera.linear() << 0, 1, 0, 1, 0, 0, 0, 0, -1;  // camera z → world −z (up)
  ASSERT_NEAR(scene.world_T_camera.linear().determinant(), 1.0, 1e-12);
  renderer_->render(scene, &bgr, &depth);
  EXPECT_LE(colour_distance(bgr.at<cv::Vec3b>(0, 0), sky), 1);
  EXPECT_LE(colour_distance(bgr.at<cv::Vec3b>(k().height / 2, k().width / 2), sky), 1);
  EXPECT_EQ(cv::countNonZero(depth), 0);

  // Neither: black, no depth.
  scene.world_T_camera = camera_looking_north(Eigen::Vector3d(0, 0, -height));
  scene.ground = scene.backdrop = false;
  renderer_->render(scene, &bgr, &depth);
  cv::Mat grey;
  cv::extractChannel(bgr, grey, 1);
  EXPECT_EQ(cv::countNonZero(grey), 0);
  EXPECT_EQ(cv::countNonZero(depth), 0);
}

TEST_F(RgbdRendererTest, SameSceneGivesIdenticalFramesAndReusesTheBuffers) {
  cv::Mat bgr, depth;
  render_ball(Eigen::Vector3d(0.2, 0.1, 2.0), &bgr, &depth);
  const uchar* bgr_data = bgr.data;
  const uchar* depth_data = depth.data;
  const cv::Mat first_bgr = bgr.clone(), first_depth = depth.clone();
  render_ball(Eigen::Vector3d(0.2, 0.1, 2.0), &bgr, &depth);
  EXPECT_EQ(bgr.data, bgr_data);
  EXPECT_EQ(depth.data, depth_data);
  EXPECT_EQ(cv::norm(bgr, first_bgr, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(depth, first_depth, cv::NORM_INF), 0.0);
  EXPECT_EQ(bgr.type(), CV_8UC3);
  EXPECT_EQ(depth.type(), CV_32F);
  EXPECT_EQ(bgr.size(), cv::Size(k().width, k().height));
}

TEST_F(RgbdRendererTest, RendersFromAnotherThreadAfterReleaseContext) {
  cv::Mat bgr, depth, main_depth;
  render_ball(Eigen::Vector3d(0, 0, 2.0), &bgr, &main_depth);
  renderer_->release_context();
  std::string error;
  std::thread worker([&] {
    try {
      render_ball(Eigen::Vector3d(0, 0, 2.0), &bgr, &depth);
      renderer_->release_context();
    } catch (const RenderError& e) {
      error = e.what();
    }
  });
  worker.join();
  EXPECT_EQ(error, "");
  EXPECT_EQ(cv::norm(depth, main_depth, cv::NORM_INF), 0.0);
  render_ball(Eigen::Vector3d(0, 0, 2.0), &bgr, &depth);  // and back on this thread
  EXPECT_EQ(cv::norm(depth, main_depth, cv::NORM_INF), 0.0);
}

TEST_F(RgbdRendererTest, UnknownModelHandleIsAnError) {
  SceneSnapshot scene;
  SceneItem item;
  item.model = 99;
  scene.items.push_back(item);
  cv::Mat bgr, depth;
  EXPECT_THROW(renderer_->render(scene, &bgr, &depth), RenderError);
}

// kAuto takes the device platform where a GPU driver works, else surfaceless; kDevice fails on a
// machine without one, naming the device platform and why.
TEST(RgbdRendererPlatform, AutoPicksTheDeviceWhereItWorksElseSurfaceless) {
  RendererSettings s;
  s.intrinsics = CameraIntrinsics::from_hfov(64, 48, 87.0);
  s.platform = RenderPlatform::kDevice;
  std::unique_ptr<RgbdRenderer> device;
  std::string device_error;
  try {
    device = std::make_unique<RgbdRenderer>(s);
  } catch (const RenderError& e) {
    device_error = e.what();
  }
  s.platform = RenderPlatform::kAuto;
  const RgbdRenderer automatic(s);
  if (device) {
    EXPECT_EQ(device->platform_description().rfind("EGL device", 0), 0u) << device->platform_description();
    EXPECT_EQ(automatic.platform_description().rfind("EGL device", 0), 0u) << automatic.platform_description();
  } else {
    EXPECT_NE(device_error.find("EGL device platform (EGL_EXT_platform_device)"), std::string::npos) << device_error;
    EXPECT_EQ(device_error.find("EGL surfaceless platform"), std::string::npos) << "kDevice must not try surfaceless";
    EXPECT_EQ(automatic.platform_description().rfind("EGL surfaceless (", 0), 0u) << automatic.platform_description();
  }
}

TEST(RgbdRendererPlatform, SurfacelessNamesItselfAndTheDriver) {
  RendererSettings s;
  s.intrinsics = CameraIntrinsics::from_hfov(64, 48, 87.0);
  s.platform = RenderPlatform::kSurfaceless;
  const RgbdRenderer r(s);
  EXPECT_EQ(r.platform_description().rfind("EGL surfaceless (", 0), 0u) << r.platform_description();
  EXPECT_NE(r.platform_description().find("OpenGL "), std::string::npos) << r.platform_description();
}

// With no EGL vendor library at all (GLVND finds none), kAuto fails naming both platforms and
// why. Run in a fresh process: GLVND reads its vendor list once, at the first EGL call.
TEST(RgbdRendererPlatform, WithoutAnyEglDriverTheErrorNamesEveryPlatformTried) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        setenv("__EGL_VENDOR_LIBRARY_FILENAMES", "/nonexistent/rvs_no_such_vendor.json", 1);
        RendererSettings s;
        s.intrinsics = CameraIntrinsics::from_hfov(64, 48, 87.0);
        try {
          RgbdRenderer r(s);
        } catch (const RenderError& e) {
          std::fprintf(stderr, "%s\n", e.what());
          std::exit(3);
        }
        std::exit(0);
      },
      ::testing::ExitedWithCode(3), "EGL device platform \\(EGL_EXT_platform_device\\).*\n.*EGL surfaceless platform");
}

TEST(RgbdRendererPlatform, BadSettingsAreErrors) {
  RendererSettings s;
  EXPECT_THROW(RgbdRenderer{s}, RenderError);  // no intrinsics
  s.intrinsics = CameraIntrinsics::from_hfov(64, 48, 87.0);
  s.min_range = 2.0;
  s.max_range = 1.0;
  EXPECT_THROW(RgbdRenderer{s}, RenderError);
  s = RendererSettings{};
  s.intrinsics = CameraIntrinsics::from_hfov(64, 48, 87.0);
  s.checker_size = 0.0;
  EXPECT_THROW(RgbdRenderer{s}, RenderError);
}

}  // namespace
}  // namespace rvs::engine
