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

}  // namespace
}  // namespace rvs::engine
