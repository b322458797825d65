// Depth noise against its model: σ(z) = z² s / (f b) at several depths, no bias, the range gate,
// the speckle fraction, invalid pixels left alone, and seeding.
#include "engine/sensors/depth_noise.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace rvs::engine {
namespace {

constexpr double kFocal = 447.0;  // px, the D455 default's fx (848 px, 87°)

DepthNoiseSpec d455() {
  DepthNoiseSpec s;
  s.focal_px = kFocal;
  return s;
}

cv::Mat constant_depth(float z) { return cv::Mat(480, 848, CV_32F, cv::Scalar(z)); }

double model_sigma(double z) { return z * z * 0.08 / (kFocal * 0.095); }  // independent of the class

TEST(DepthNoise, SigmaMatchesTheStereoModelAtSeveralDepths) {
  DepthNoise noise(d455(), Random(1));
  for (double z : {0.5, 1.0, 2.0, 3.5, 5.0}) {
    cv::Mat depth = constant_depth(static_cast<float>(z));
    noise.apply(&depth);
    cv::Scalar mean, stddev;
    cv::meanStdDev(depth, mean, stddev);
    EXPECT_NEAR(noise.sigma(z), model_sigma(z), 1e-12);
    EXPECT_NEAR(stddev[0] / model_sigma(z), 1.0, 0.03) << "at " << z << " m";
    EXPECT_NEAR(mean[0], z, 0.02 * model_sigma(z)) << "at " << z << " m";
    EXPECT_EQ(cv::countNonZero(depth), depth.rows * depth.cols) << "nothing leaves the range at " << z << " m";
  }
}

TEST(DepthNoise, ValuesPushedOutOfRangeBecomeZero) {
  DepthNoise noise(d455(), Random(2));
  const double z = 5.99;
  cv::Mat depth = constant_depth(static_cast<float>(z));
  noise.apply(&depth);
  const double n = depth.rows * depth.cols;
  const double zero = 1.0 - cv::countNonZero(depth) / n;
  // P(z + σ ε > 6) = ½ erfc((6 − z) / (σ √2)).
  EXPECT_NEAR(zero, 0.5 * std::erfc((6.0 - z) / (model_sigma(z) * std::sqrt(2.0))), 0.01);
  double lo, hi;
  cv::minMaxLoc(depth, &lo, &hi);
  EXPECT_LE(hi, 6.0);
  cv::Mat valid = depth > 0;
  cv::minMaxLoc(depth, &lo, nullptr, nullptr, nullptr, valid);
  EXPECT_GE(lo, 0.33);
}

TEST(DepthNoise, SpeckleRemovesThatFractionOfValidPixelsOnly) {
  DepthNoiseSpec spec = d455();
  spec.speckle = 0.05;
  DepthNoise noise(spec, Random(3));
  cv::Mat depth = constant_depth(2.0f);
  for (int v = 0; v < depth.rows; ++v)  // every other column has no depth
    for (int u = 0; u < depth.cols; u += 2) depth.at<float>(v, u) = 0.f;
  const int valid = cv::countNonZero(depth);
  noise.apply(&depth);
  EXPECT_NEAR(1.0 - static_cast<double>(cv::countNonZero(depth)) / valid, 0.05, 0.003);
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; u += 2) ASSERT_EQ(depth.at<float>(v, u), 0.f) << "invalid pixel got depth";
}

TEST(DepthNoise, ZeroSigmaAndNoSpeckleLeaveDepthUntouched) {
  DepthNoiseSpec spec = d455();
  spec.disparity_sigma = 0.0;
  DepthNoise noise(spec, Random(4));
  cv::Mat depth = constant_depth(1.25f), before = depth.clone();
  noise.apply(&depth);
  EXPECT_EQ(cv::norm(depth, before, cv::NORM_INF), 0.0);
}

TEST(DepthNoise, SameSeedSameFramesDifferentSeedDifferentFrames) {
  DepthNoiseSpec spec = d455();
  spec.speckle = 0.01;
  DepthNoise a(spec, Random(9)), b(spec, Random(9)), c(spec, Random(10));
  cv::Mat da = constant_depth(3.0f), db = constant_depth(3.0f), dc = constant_depth(3.0f);
  a.apply(&da);
  b.apply(&db);
  c.apply(&dc);
  EXPECT_EQ(cv::norm(da, db, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(da, dc, cv::NORM_INF), 0.0);
  // The next frame from the same generator is a new draw, not a replay.
  cv::Mat da2 = constant_depth(3.0f);
  a.apply(&da2);
  EXPECT_GT(cv::norm(da, da2, cv::NORM_INF), 0.0);
  // Frames are not shifted copies of each other row by row: row 0 correlates with nothing.
  cv::Mat r0 = da.row(0) - 3.0f, r1 = da2.row(0) - 3.0f;
  EXPECT_LT(std::abs(r0.dot(r1)) / (cv::norm(r0) * cv::norm(r1)), 0.2);
}

TEST(DepthNoise, BadSpecsAreErrors) {
  DepthNoiseSpec spec;
  EXPECT_THROW(DepthNoise(spec, Random(1)), std::invalid_argument);  // no focal length
  spec = d455();
  spec.speckle = 1.5;
  EXPECT_THROW(DepthNoise(spec, Random(1)), std::invalid_argument);
  spec = d455();
  spec.min_range = 7.0;
  EXPECT_THROW(DepthNoise(spec, Random(1)), std::invalid_argument);
}

// Depth holes: whole blocks go missing with the given probability, nothing else changes.
TEST(DepthHoles, BlocksGoMissingWithTheGivenProbability) {
  cv::Mat depth(480, 848, CV_32F, cv::Scalar(2.5f));
  const cv::Mat before = depth.clone();
  Random rng(5);
  punch_depth_holes(&depth, DepthHoles{0.0, 32}, &rng);
  EXPECT_EQ(cv::countNonZero(depth != before), 0);
  DepthHoles holes{0.3, 32};
  int missing_blocks = 0, blocks = 0;
  for (int frame = 0; frame < 20; ++frame) {
    before.copyTo(depth);
    punch_depth_holes(&depth, holes, &rng);
    for (int y = 0; y < depth.rows; y += 32) {
      for (int x = 0; x < depth.cols; x += 32) {
        const cv::Mat block = depth(cv::Rect(x, y, std::min(32, depth.cols - x), std::min(32, depth.rows - y)));
        const int zeros = static_cast<int>(block.total()) - cv::countNonZero(block);
        ASSERT_TRUE(zeros == 0 || zeros == static_cast<int>(block.total())) << "a block is lost whole or not at all";
        missing_blocks += zeros > 0;
        ++blocks;
      }
    }
    // What is not lost is untouched.
    const cv::Mat kept = depth > 0.f;
    EXPECT_EQ(cv::countNonZero((depth != before) & kept), 0);
  }
  // 20 frames of 27 x 15 blocks: 8100 draws, p = 0.3: σ = 41 blocks.
  EXPECT_EQ(blocks, 20 * 27 * 15);
  EXPECT_NEAR(missing_blocks, 0.3 * blocks, 4 * 41.2);
  punch_depth_holes(&depth, DepthHoles{1.0, 100}, &rng);
  EXPECT_EQ(cv::countNonZero(depth), 0);
}

}  // namespace
}  // namespace rvs::engine
