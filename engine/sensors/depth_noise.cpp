// Stereo-like depth noise (see depth_noise.hpp for the model and what it costs).
#include "engine/sensors/depth_noise.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace rvs::engine {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("depth noise: " + what);
}

}  // namespace

DepthNoise::DepthNoise(const DepthNoiseSpec& spec, Random rng) : spec_(spec), rng_(rng) {
  require(spec.focal_px > 0.0, "focal_px must be > 0 px, got " + std::to_string(spec.focal_px));
  require(spec.baseline > 0.0, "baseline must be > 0 m, got " + std::to_string(spec.baseline));
  require(spec.disparity_sigma >= 0.0, "disparity_sigma must be >= 0 px, got " + std::to_string(spec.disparity_sigma));
  require(spec.speckle >= 0.0 && spec.speckle <= 1.0, "speckle must be in [0, 1], got " + std::to_string(spec.speckle));
  require(spec.min_range > 0.0 && spec.min_range < spec.max_range,
          "range [" + std::to_string(spec.min_range) + ", " + std::to_string(spec.max_range) +
              "] m must satisfy 0 < min_range < max_range");
  sigma_per_z2_ = spec.disparity_sigma / (spec.focal_px * spec.baseline);

  std::vector<double> draws(kTableSize);
  double mean = 0.0;
  for (double& d : draws) mean += (d = rng_.normal());
  mean /= kTableSize;
  double var = 0.0;
  for (double d : draws) var += (d - mean) * (d - mean);
  const double scale = 1.0 / std::sqrt(var / kTableSize);
  normals_.resize(kTableSize);
  for (std::size_t i = 0; i < kTableSize; ++i) normals_[i] = static_cast<float>((draws[i] - mean) * scale);
  until_speckle_ = next_speckle_gap();
}

std::uint64_t DepthNoise::next_speckle_gap() {
  if (spec_.speckle <= 0.0) return std::numeric_limits<std::uint64_t>::max() / 2;
  if (spec_.speckle >= 1.0) return 0;
  // Pixels before the next missing one: geometric with success probability `speckle`.
  const double u = 1.0 - rng_.uniform();  // (0, 1]
  return static_cast<std::uint64_t>(std::floor(std::log(u) / std::log1p(-spec_.speckle)));
}

void DepthNoise::apply(cv::Mat* depth) {
  CV_Assert(depth->type() == CV_32F && static_cast<std::size_t>(depth->cols) <= kTableSize);
  const float k = static_cast<float>(sigma_per_z2_);
  const float lo = static_cast<float>(spec_.min_range), hi = static_cast<float>(spec_.max_range);
  const int width = depth->cols;
  const std::uint64_t offsets = kTableSize - static_cast<std::size_t>(width) + 1;
  for (int y = 0; y < depth->rows; ++y) {
    float* d = depth->ptr<float>(y);
    const float* n = normals_.data() + rng_.next_u64() % offsets;
    // Branch-free so that the compiler vectorises it; invalid pixels (0) stay 0.
    for (int x = 0; x < width; ++x) {
      const float z = d[x];
      const float noisy = z + k * z * z * n[x];
      d[x] = ((z > 0.f) & (noisy >= lo) & (noisy <= hi)) ? noisy : 0.f;
    }
  }
  // Every pixel is missing with probability `speckle`, independently; a pixel without depth stays
  // without, so the fraction of valid pixels lost is `speckle` too. Visiting only the missing ones
  // (geometric gaps) keeps the cost proportional to their number.
  if (spec_.speckle <= 0.0) return;
  const std::uint64_t total = static_cast<std::uint64_t>(depth->rows) * static_cast<std::uint64_t>(width);
  while (until_speckle_ < total) {
    depth->at<float>(static_cast<int>(until_speckle_ / width), static_cast<int>(until_speckle_ % width)) = 0.f;
    until_speckle_ += 1 + next_speckle_gap();
  }
  until_speckle_ -= total;  // the gap carries over into the next frame
}

void punch_depth_holes(cv::Mat* depth, const DepthHoles& holes, Random* rng) {
  CV_Assert(depth->type() == CV_32F && holes.size_px > 0);
  for (int y = 0; y < depth->rows; y += holes.size_px) {
    for (int x = 0; x < depth->cols; x += holes.size_px) {
      if (!(rng->uniform() < holes.fraction)) continue;
      const cv::Rect block(x, y, std::min(holes.size_px, depth->cols - x), std::min(holes.size_px, depth->rows - y));
      (*depth)(block).setTo(0.f);
    }
  }
}

}  // namespace rvs::engine
