// Perception against analytic frames (tests/support/sphere_frames.hpp): where a ball is found,
// how well its centre is recovered from the front-surface depth, what is refused (cut, hidden,
// no depth), and how identities survive motion, occlusion and a third ball.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "perception/perception.hpp"
#include "support/random_samples.hpp"
#include "support/sphere_frames.hpp"

namespace rvs::perception {
namespace {

using testing::FrameOptions;
using testing::render_spheres;
using testing::SphereSpec;

const CameraIntrinsics kD455 = CameraIntrinsics::from_hfov(848, 480, 87.0);

std::vector<Blob> detect(const RgbdFrame& f) {
  BlobDetector d;
  std::vector<Blob> blobs;
  d.detect(f, &blobs);
  return blobs;
}

Eigen::Vector2d project(const Eigen::Vector3d& c) {
  return {kD455.fx * c.x() / c.z() + kD455.cx, kD455.fy * c.y() / c.z() + kD455.cy};
}

// The fused mask is OpenCV's HSV conversion and range check, bit for bit, for every 8-bit colour
// (4096 × 4096 = all 2²⁴ BGR triples), for the default, shifted and extreme thresholds, and for a
// view whose rows are not a whole number of the mask's 16-pixel blocks (the tail pixels).
TEST(BlobDetector, TheColourMaskIsOpenCvsHsvRangeForEveryColour) {
  cv::Mat all(4096, 4096, CV_8UC3);
  for (int i = 0; i < 1 << 24; ++i) {
    auto& px = all.at<cv::Vec3b>(i >> 12, i & 4095);
    px = cv::Vec3b(static_cast<std::uint8_t>(i & 255), static_cast<std::uint8_t>((i >> 8) & 255), static_cast<std::uint8_t>(i >> 16));
  }
  const auto settings = [](int hue_min, int hue_max, int saturation_min, int value_min) {
    BlobDetectorSettings s;
    s.hue_min = hue_min, s.hue_max = hue_max, s.saturation_min = saturation_min, s.value_min = value_min;
    return s;
  };
  const BlobDetectorSettings cases[] = {BlobDetectorSettings{}, settings(0, 179, 1, 1), settings(170, 175, 200, 250),
                                        settings(0, 179, 0, 0),  settings(0, 179, 255, 0), settings(30, 40, 2, 255),
                                        settings(25, 45, 91, 39), settings(0, 179, -3, -3)};
  const cv::Mat offset_view = all.colRange(5, 4096);
  for (const BlobDetectorSettings& s : cases) {
    for (const cv::Mat& image : {all, offset_view}) {
      cv::Mat hsv, expected, fused;
      cv::cvtColor(image, hsv, cv::COLOR_BGR2HSV);
      cv::inRange(hsv, cv::Scalar(s.hue_min, s.saturation_min, s.value_min), cv::Scalar(s.hue_max, 255, 255), expected);
      ball_colour_mask(image, s, &fused);
      EXPECT_EQ(cv::countNonZero(expected != fused), 0)
          << "hue " << s.hue_min << "-" << s.hue_max << ", saturation " << s.saturation_min << ", value " << s.value_min
          << ", " << image.cols << " columns";
      EXPECT_GT(cv::countNonZero(expected), 0);
    }
  }
}

TEST(BlobDetector, FindsOneBallAcrossTheImageAndRangeWithItsCentre) {
  rvs::testing::Samples rng(11);
  for (int i = 0; i < 60; ++i) {
    const double z = rng.uniform(0.5, 6.0);
    const Eigen::Vector3d c(rng.uniform(-0.75, 0.75) * z, rng.uniform(-0.4, 0.4) * z, z);
    SCOPED_TRACE(::testing::Message() << "ball at " << c.transpose());
    const auto blobs = detect(render_spheres(kD455, {{c}}));
    ASSERT_EQ(blobs.size(), 1u);
    const Blob& b = blobs[0];
    // A sphere off the axis projects to an ellipse whose centre lies slightly outward of the
    // projected centre; at the image edge by up to ~0.5 px for these sizes.
    EXPECT_LT((b.pixel - project(c)).norm(), 1.0);
    ASSERT_TRUE(b.has_depth);
    const double tolerance = 0.004 + 0.003 * z;  // ≤ 2.2 cm at 6 m, where the ball is 2.5 px across
    EXPECT_LT((b.camera_p - c).norm(), tolerance) << "error " << (b.camera_p - c).norm();
    EXPECT_NEAR(b.radius_m, 0.0335, 0.25 * 0.0335);
  }
}

TEST(BlobDetector, CentreFromSurfaceDoesNotNeedTheBallSize) {
  for (double radius : {0.02, 0.05, 0.1}) {
    const Eigen::Vector3d c(0.1, -0.05, 2.0);
    const auto blobs = detect(render_spheres(kD455, {{c, radius}}));
    ASSERT_EQ(blobs.size(), 1u);
    EXPECT_NEAR(blobs[0].radius_m, radius, 0.05 * radius);
    EXPECT_LT((blobs[0].camera_p - c).norm(), 0.006);
  }
}

TEST(BlobDetector, IgnoresOtherColours) {
  SphereSpec red{Eigen::Vector3d(0, 0, 2)};
  red.bgr = cv::Vec3b(40, 40, 220);
  SphereSpec grey{Eigen::Vector3d(0.3, 0, 2)};
  grey.bgr = cv::Vec3b(150, 150, 150);
  EXPECT_TRUE(detect(render_spheres(kD455, {red, grey})).empty());
}

TEST(BlobDetector, RefusesABallCutByTheImageBorder) {
  // Centre 2 px inside the left edge: half the ball is outside.
  const double z = 2.0;
  const Eigen::Vector3d c((2.0 - kD455.cx) / kD455.fx * z, 0.0, z);
  EXPECT_TRUE(detect(render_spheres(kD455, {{c}})).empty());
}

TEST(BlobDetector, NoDepthGivesNoPosition) {
  RgbdFrame f = render_spheres(kD455, {{Eigen::Vector3d(0, 0, 2)}});
  f.depth.setTo(0.0f);
  const auto blobs = detect(f);
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_FALSE(blobs[0].has_depth);
}

TEST(BlobDetector, RobustToSpeckleAndStereoNoise) {
  // σ(z) = z² s / (f b) with the D455's s = 0.08 px, b = 0.095 m; 30 % of depth pixels missing.
  FrameOptions o;
  o.depth_sigma_at_1m = 0.08 / (kD455.fx * 0.095);
  o.speckle = 0.3;
  for (double z : {1.0, 2.5, 4.0}) {
    double sum2 = 0.0;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      o.seed = seed;
      const Eigen::Vector3d c(0.2, 0.1, z);
      const auto blobs = detect(render_spheres(kD455, {{c}}, 0.0, o));
      ASSERT_EQ(blobs.size(), 1u);
      ASSERT_TRUE(blobs[0].has_depth);
      sum2 += (blobs[0].camera_p - c).squaredNorm();
    }
    // The median of n noisy pixels: well under the per-pixel σ(z) (1.9 mm at 1 m … 30 mm at 4 m).
    EXPECT_LT(std::sqrt(sum2 / 20), 0.003 + o.depth_sigma_at_1m * z * z) << "z = " << z;
  }
}

TEST(BlobDetector, ABallInFrontOfAnotherHidesIt) {
  // The obstacle 1 m in front of a target, overlapping it in the image: two blobs would merge into
  // one non-round blob, or the near ball covers the far one. Either way no blob may carry the
  // target's position mixed with the obstacle's.
  const Eigen::Vector3d target(0.0, 0.0, 2.5), obstacle(0.02, 0.0, 1.5);
  const auto blobs = detect(render_spheres(kD455, {{target}, {obstacle}}));
  for (const Blob& b : blobs) {
    if (!b.has_depth) continue;
    EXPECT_LT((b.camera_p - obstacle).norm(), 0.02) << "a blob at " << b.camera_p.transpose();
  }
}

// Prints the accuracy table of the closing note: position error vs distance with D455 noise.
TEST(BlobDetector, AccuracyTableWithD455Noise) {
  FrameOptions o;
  o.depth_sigma_at_1m = 0.08 / (kD455.fx * 0.095);
  std::printf("distance_m  rms_error_mm  max_error_mm  per_pixel_sigma_mm\n");
  for (double z : {0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0}) {
    double sum2 = 0.0, worst = 0.0;
    rvs::testing::Samples rng(static_cast<std::uint64_t>(z * 10));
    for (int i = 0; i < 20; ++i) {
      o.seed = static_cast<std::uint64_t>(i + 1);
      const Eigen::Vector3d c(rng.uniform(-0.5, 0.5) * z, rng.uniform(-0.3, 0.3) * z, z);
      const auto blobs = detect(render_spheres(kD455, {{c}}, 0.0, o));
      ASSERT_EQ(blobs.size(), 1u);
      ASSERT_TRUE(blobs[0].has_depth);
      const double e = (blobs[0].camera_p - c).norm();
      sum2 += e * e;
      worst = std::max(worst, e);
    }
    const double rms = std::sqrt(sum2 / 20);
    std::printf("%10.1f  %12.1f  %12.1f  %18.1f\n", z, 1e3 * rms, 1e3 * worst, 1e3 * o.depth_sigma_at_1m * z * z);
    EXPECT_LT(rms, 0.005 + 0.5 * o.depth_sigma_at_1m * z * z) << "z = " << z;
  }
}

// --- Tracker ---------------------------------------------------------------------------------

struct Scene {
  Eigen::Vector3d target_i{-0.25, 0.0, 2.5}, target_j{0.25, 0.0, 2.5};
};

TargetMeasurements run(Perception* p, const std::vector<SphereSpec>& balls, double t) {
  TargetMeasurements z;
  p->process(render_spheres(kD455, balls, t), &z);
  return z;
}

const TargetObservation* find(const TargetMeasurements& z, int id) {
  for (int i = 0; i < z.count; ++i)
    if (z.observations[i].id == id) return &z.observations[i];
  return nullptr;
}

TEST(TargetTracker, LeftTargetIsTargetI) {
  Perception p;
  const Scene s;
  // The right target listed first: order in the image decides, not order of detection.
  const auto z = run(&p, {{s.target_j}, {s.target_i}}, 0.0);
  ASSERT_EQ(z.count, 2);
  ASSERT_NE(find(z, 0), nullptr);
  ASSERT_NE(find(z, 1), nullptr);
  EXPECT_LT((find(z, 0)->camera_p - s.target_i).norm(), 0.01);
  EXPECT_LT((find(z, 1)->camera_p - s.target_j).norm(), 0.01);
  EXPECT_TRUE(p.tracker().targets_acquired());
  EXPECT_NEAR(p.tracker().separation(), 0.5, 0.01);
}

TEST(TargetTracker, WaitsForExactlyTheTargetsBeforeAcquiring) {
  Perception p;
  const Scene s;
  EXPECT_EQ(run(&p, {{s.target_i}}, 0.0).count, 0);  // one of two: not yet
  EXPECT_EQ(run(&p, {{s.target_i}, {s.target_j}, {Eigen::Vector3d(0, 0.3, 4)}}, 0.025).count, 0);  // three: ambiguous
  EXPECT_EQ(run(&p, {{s.target_i}, {s.target_j}}, 0.05).count, 2);
}

TEST(TargetTracker, IdentitiesSurviveAFastYaw) {
  // The camera yaws back and forth, 0.5 rad either way, at up to 3.1 rad/s: 0.078 rad (~35 px)
  // between frames.
  Perception p;
  const Scene s;
  for (int k = 0; k < 80; ++k) {
    const double t = 0.025 * k;
    const double yaw = 0.5 * std::sin(2.0 * M_PI * k / 40.0);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Vector3d ci = R * s.target_i, cj = R * s.target_j;
    const auto z = run(&p, {{cj}, {ci}}, t);
    SCOPED_TRACE(::testing::Message() << "frame " << k);
    ASSERT_NE(find(z, 0), nullptr);
    ASSERT_NE(find(z, 1), nullptr);
    EXPECT_LT((find(z, 0)->camera_p - ci).norm(), 0.02);
    EXPECT_LT((find(z, 1)->camera_p - cj).norm(), 0.02);
    EXPECT_EQ(find(z, kObstacleId), nullptr);
  }
}

TEST(TargetTracker, AThirdBallIsTheObstacleAndHidingGivesNoMeasurement) {
  Perception p;
  const Scene s;
  ASSERT_EQ(run(&p, {{s.target_i}, {s.target_j}}, 0.0).count, 2);
  // A ball flies from 5 m toward the camera between the targets, passing in front of target j.
  const Eigen::Vector3d from(0.1, 0.02, 5.0), to(0.02, 0.0, 0.5);
  for (int k = 1; k <= 20; ++k) {
    const double t = 0.025 * k;
    const Eigen::Vector3d ball = from + (to - from) * (k / 20.0);
    const auto z = run(&p, {{s.target_i}, {s.target_j}, {ball}}, t);
    SCOPED_TRACE(::testing::Message() << "frame " << k << " ball " << ball.transpose());
    const TargetObservation* ob = find(z, kObstacleId);
    ASSERT_NE(ob, nullptr);
    EXPECT_LT((ob->camera_p - ball).norm(), 0.03);
    // Targets: present or absent, but never wrong.
    if (const auto* o = find(z, 0)) {
      EXPECT_LT((o->camera_p - s.target_i).norm(), 0.02);
    }
    if (const auto* o = find(z, 1)) {
      EXPECT_LT((o->camera_p - s.target_j).norm(), 0.02);
    }
  }
  // A target hidden (a dropout): no measurement for it, the other keeps its identity; it comes back.
  for (int k = 0; k < 20; ++k) {
    const auto z = run(&p, {{s.target_i}}, 0.525 + 0.025 * k);
    ASSERT_NE(find(z, 0), nullptr);
    EXPECT_EQ(find(z, 1), nullptr);
  }
  const auto z = run(&p, {{s.target_i}, {s.target_j}}, 1.025);
  ASSERT_NE(find(z, 1), nullptr);
  EXPECT_LT((find(z, 1)->camera_p - s.target_j).norm(), 0.02);
}

TEST(TargetTracker, AfterLosingBothTargetsReacquiresThemBySeparation) {
  Perception p;
  const Scene s;
  ASSERT_EQ(run(&p, {{s.target_i}, {s.target_j}}, 0.0).count, 2);
  EXPECT_EQ(run(&p, {}, 0.5).count, 0);
  EXPECT_EQ(run(&p, {}, 1.5).count, 0);
  // Back after 2 s, the view turned by 0.4 rad, with a ball nearby that is not 0.5 m from either.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d ci = R * s.target_i, cj = R * s.target_j, stray(0.0, 0.4, 3.5);
  const auto z = run(&p, {{stray}, {cj}, {ci}}, 2.5);
  ASSERT_NE(find(z, 0), nullptr);
  ASSERT_NE(find(z, 1), nullptr);
  EXPECT_LT((find(z, 0)->camera_p - ci).norm(), 0.02);
  EXPECT_LT((find(z, 1)->camera_p - cj).norm(), 0.02);
}

TEST(TargetTracker, WithGyroPredictionATargetBackFromOutOfViewIsATargetNotTheObstacle) {
  // A fast spin (6 rad/s about the camera's vertical axis) takes both targets out of the image for
  // most of a second; they come back one at a time. Without prediction the first to return would
  // be "a further ball": the obstacle. With the camera's rotation per frame (as the flight computer
  // integrates its gyro), each comes back as itself.
  Perception p;
  const Scene s;
  ASSERT_EQ(run(&p, {{s.target_i}, {s.target_j}}, 0.0).count, 2);
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // camera_now_R_camera_start
  const double step = 2.0 * M_PI / 40.0;            // one turn in 40 frames (1 s)
  for (int k = 1; k <= 40; ++k) {
    const double t = 0.025 * k;
    const Eigen::Isometry3d motion(Eigen::AngleAxisd(-step, Eigen::Vector3d::UnitY()));
    R = motion.linear() * R;
    const Eigen::Vector3d ci = R * s.target_i, cj = R * s.target_j;
    std::vector<SphereSpec> balls;
    if (ci.z() > 0.5) balls.push_back({ci});
    if (cj.z() > 0.5) balls.push_back({cj});
    TargetMeasurements z;
    p.process(render_spheres(kD455, balls, t), &z, &motion);
    SCOPED_TRACE(::testing::Message() << "frame " << k << ", " << balls.size() << " ball(s) in front");
    EXPECT_EQ(find(z, kObstacleId), nullptr) << "a target was taken for the obstacle";
    if (const auto* o = find(z, 0)) {
      EXPECT_LT((o->camera_p - ci).norm(), 0.03);
    }
    if (const auto* o = find(z, 1)) {
      EXPECT_LT((o->camera_p - cj).norm(), 0.03);
    }
  }
  // Both are back, with their identities.
  TargetMeasurements z;
  const Eigen::Isometry3d still = Eigen::Isometry3d::Identity();
  p.process(render_spheres(kD455, {{R * s.target_j}, {R * s.target_i}}, 1.025), &z, &still);
  ASSERT_NE(find(z, 0), nullptr);
  ASSERT_NE(find(z, 1), nullptr);
  EXPECT_LT((find(z, 0)->camera_p - R * s.target_i).norm(), 0.03);
}

// Both targets acquired at t = 0, then 0.5 s of empty frames with the camera still (the targets are
// out of view; a drone translation during that time is invisible to the gyro).
void acquire_then_lose_both(Perception* p, const Scene& s) {
  ASSERT_EQ(run(p, {{s.target_i}, {s.target_j}}, 0.0).count, 2);
  const Eigen::Isometry3d still = Eigen::Isometry3d::Identity();
  TargetMeasurements z;
  for (int k = 1; k <= 20; ++k) p->process(render_spheres(kD455, {}, 0.025 * k), &z, &still);
}

TEST(TargetTracker, TargetsBackAfterADodgeKeepTheirOrderThoughTheirPredictionsDrifted) {
  // Both targets out of view while the drone also moves 0.5 m to the right, which the gyro cannot
  // tell. Back in view, target j sits where target i was predicted; the pair's direction (which only
  // rotation changes) still tells which is which.
  Perception p;
  const Scene s;
  const Eigen::Isometry3d still = Eigen::Isometry3d::Identity();
  TargetMeasurements z;
  acquire_then_lose_both(&p, s);
  const Eigen::Vector3d shift(-0.5, 0.0, 0.0);  // the world seen from 0.5 m further right
  p.process(render_spheres(kD455, {{s.target_i + shift}, {s.target_j + shift}}, 0.525), &z, &still);
  ASSERT_NE(find(z, 0), nullptr);
  ASSERT_NE(find(z, 1), nullptr);
  EXPECT_LT((find(z, 0)->camera_p - (s.target_i + shift)).norm(), 0.03) << "target i must not become j";
  EXPECT_LT((find(z, 1)->camera_p - (s.target_j + shift)).norm(), 0.03);
}

TEST(TargetTracker, AnotherBallAtTheTargetsSeparationIsNotTakenForOne) {
  // After a dodge the thrown ball lies on the floor, 0.5 m below target j, while target i is out of
  // view and the predictions have drifted: {j, floor ball} has the targets' separation, but the
  // wrong direction (vertical, not horizontal), so it must not become the pair (i, j).
  Perception p;
  const Scene s;
  const Eigen::Isometry3d still = Eigen::Isometry3d::Identity();
  TargetMeasurements z;
  acquire_then_lose_both(&p, s);
  const Eigen::Vector3d shift(0.3, 0.0, 0.0), floor_ball = s.target_j + shift + Eigen::Vector3d(0, 0.5, 0);
  p.process(render_spheres(kD455, {{s.target_j + shift}, {floor_ball}}, 0.525), &z, &still);
  if (const auto* o = find(z, 0)) {
    EXPECT_LT((o->camera_p - (s.target_i + shift)).norm(), 0.03) << "something else was taken for target i";
  }
  if (const auto* o = find(z, 1)) {
    EXPECT_LT((o->camera_p - (s.target_j + shift)).norm(), 0.03) << "something else was taken for target j";
  }
}

TEST(TargetTracker, OneTargetTask) {
  PerceptionSettings ps;
  ps.tracker.targets = 1;
  Perception p(ps);
  const auto z = run(&p, {{Eigen::Vector3d(0.1, 0, 2)}}, 0.0);
  ASSERT_EQ(z.count, 1);
  EXPECT_EQ(z.observations[0].id, 0);
  const auto z2 = run(&p, {{Eigen::Vector3d(0.1, 0, 2)}, {Eigen::Vector3d(-0.2, 0, 3)}}, 0.025);
  ASSERT_NE(find(z2, 0), nullptr);
  ASSERT_NE(find(z2, kObstacleId), nullptr);
  EXPECT_NEAR(find(z2, 0)->camera_p.x(), 0.1, 0.01);
}

TEST(TargetTracker, ALoneTargetNamedAfterItsPartnerIsRenamedWhenThePartnerShows) {
  // Found in scripts/paper/avoid_sideward.lua: after a dodge target i came back alone, where
  // target j had last been seen, and was taken for j by pixel continuity; when the real j showed up
  // beside it, j could not be j (taken) nor i (wrong side of the pair), and was born as an obstacle
  // — a phantom the iMPC then dodged. The pair's measured separation and direction must win.
  Perception p;
  const Scene s;
  const Eigen::Isometry3d still = Eigen::Isometry3d::Identity();  // the gyro saw no rotation
  TargetMeasurements z;
  p.process(render_spheres(kD455, {{s.target_i}, {s.target_j}}, 0.0), &z, &still);
  ASSERT_EQ(z.count, 2);
  // The camera moved 0.5 m left (a translation the gyro cannot see); j is hidden this frame, and i
  // now sits where j was.
  const Eigen::Vector3d shift(0.5, 0, 0);
  p.process(render_spheres(kD455, {{s.target_i + shift}}, 0.025), &z, &still);
  p.process(render_spheres(kD455, {{s.target_j + shift}, {s.target_i + shift}}, 0.05), &z, &still);
  ASSERT_NE(find(z, 0), nullptr);
  ASSERT_NE(find(z, 1), nullptr);
  EXPECT_LT((find(z, 0)->camera_p - (s.target_i + shift)).norm(), 0.02);
  EXPECT_LT((find(z, 1)->camera_p - (s.target_j + shift)).norm(), 0.02);
  EXPECT_EQ(find(z, kObstacleId), nullptr) << "the partner was taken for an obstacle";
}

// --- Four targets (the IBVS comparison's layout) ---------------------------------------------

// A 0.4 m × 0.6 m rectangle 1.5 m below a downward camera (C: x right, y down the image).
struct FourTargets {
  std::array<Eigen::Vector3d, 4> named{Eigen::Vector3d(-0.2, -0.3, 1.5), Eigen::Vector3d(-0.2, 0.3, 1.5),
                                       Eigen::Vector3d(0.2, -0.3, 1.5), Eigen::Vector3d(0.2, 0.3, 1.5)};
  std::vector<SphereSpec> shifted(const Eigen::Vector3d& d, int skip = -1) const {
    std::vector<SphereSpec> balls;
    for (int k : {3, 0, 2, 1}) {  // not in id order: the image decides
      if (k != skip) balls.push_back({Eigen::Vector3d(named[k] + d), 0.05});
    }
    return balls;
  }
};

Perception four_target_perception() {
  PerceptionSettings ps;
  ps.tracker.targets = 4;
  return Perception(ps);
}

TEST(TargetTracker, FourTargetsAreNamedLeftToRightThenTopToBottom) {
  Perception p = four_target_perception();
  const FourTargets s;
  EXPECT_EQ(run(&p, s.shifted(Eigen::Vector3d::Zero(), 2), 0.0).count, 0);  // three of four: not yet
  const auto z = run(&p, s.shifted(Eigen::Vector3d::Zero()), 0.025);
  ASSERT_EQ(z.count, 4);
  for (int id = 0; id < 4; ++id) {
    ASSERT_NE(find(z, id), nullptr) << "id " << id;
    EXPECT_LT((find(z, id)->camera_p - s.named[id]).norm(), 0.01) << "id " << id;
  }
  EXPECT_NEAR(p.tracker().separation(0, 1), 0.6, 0.01);
  EXPECT_NEAR(p.tracker().separation(0, 3), std::hypot(0.4, 0.6), 0.01);
}

TEST(TargetTracker, FourTargetsKeepTheirIdentitiesAsTheyLeaveTheImageAndComeBack) {
  // The camera slides right and back: the left column leaves the image (cut by the border, then
  // gone for longer than target_lost_after) and returns; a lost target comes back vouched for by
  // its partners' separations. Present or absent, an identity is never wrong.
  Perception p = four_target_perception();
  const FourTargets s;
  int frames_without_left = 0, frames_with_all = 0;
  for (int k = 0; k <= 80; ++k) {
    const double x = -1.3 * std::sin(M_PI * k / 80.0);  // targets move left by up to 1.3 m: the right column stays
    const auto z = run(&p, s.shifted(Eigen::Vector3d(x, 0, 0)), 0.025 * k);
    SCOPED_TRACE(::testing::Message() << "frame " << k << " shift " << x);
    for (int i = 0; i < z.count; ++i) {
      const int id = z.observations[i].id;
      ASSERT_GE(id, 0);
      ASSERT_LT(id, 4) << "a target was taken for the obstacle";
      EXPECT_LT((z.observations[i].camera_p - (s.named[id] + Eigen::Vector3d(x, 0, 0))).norm(), 0.02) << "id " << id;
    }
    frames_without_left += find(z, 0) == nullptr && find(z, 1) == nullptr && find(z, 2) != nullptr;
    frames_with_all += z.count == 4;
  }
  EXPECT_GT(frames_without_left, 10) << "the left column should have left the image";
  EXPECT_GT(frames_with_all, 20);
  EXPECT_EQ(run(&p, s.shifted(Eigen::Vector3d::Zero()), 2.05).count, 4) << "all four back at the end";
}

TEST(TargetTracker, AFifthBallIsTheObstacleWithFourTargets) {
  Perception p = four_target_perception();
  const FourTargets s;
  ASSERT_EQ(run(&p, s.shifted(Eigen::Vector3d::Zero()), 0.0).count, 4);
  auto balls = s.shifted(Eigen::Vector3d::Zero());
  balls.push_back({Eigen::Vector3d(0.0, 0.0, 1.0), 0.04});
  const auto z = run(&p, balls, 0.025);
  ASSERT_EQ(z.count, 5);
  ASSERT_NE(find(z, kObstacleId), nullptr);
  EXPECT_LT((find(z, kObstacleId)->camera_p - Eigen::Vector3d(0, 0, 1)).norm(), 0.02);
}

}  // namespace
}  // namespace rvs::perception
