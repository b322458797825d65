// Stereo-like depth noise for the rendered RGB-D camera: Gaussian with σ(z) = z² s / (f b) (the
// disparity error s of a stereo pair with focal length f and baseline b), optional missing-depth
// speckle, and the camera's range gate. Seeded: the same seed gives the same frames.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "engine/core/random.hpp"

namespace rvs::engine {

struct DepthNoiseSpec {
  double focal_px = 0.0;           ///< f, px (the depth image's fx)
  double baseline = 0.095;         ///< b, m (D455)
  double disparity_sigma = 0.08;   ///< s, px
  double speckle = 0.0;            ///< fraction of valid pixels set to 0 (missing depth), [0, 1]
  double min_range = 0.33, max_range = 6.0;  ///< m; a noisy depth outside becomes 0
};

/// Depth holes, a fault: the stereo matcher loses whole regions (glare, texture-less
/// patches) for some frames. The image is tiled in square blocks; each is missing with probability
/// `fraction`, drawn afresh every frame.
struct DepthHoles {
  double fraction = 0.0;  ///< probability that a block is missing, [0, 1]
  int size_px = 32;       ///< block side (px)
};

/// Sets the missing blocks of a CV_32F depth image to 0 (missing depth); one draw per block.
void punch_depth_holes(cv::Mat* depth, const DepthHoles& holes, Random* rng);

/// Adds noise to depth images in place.
///
/// Cost: a per-pixel Box–Muller or polar normal is ~20 ns, 8 ms for a 848 × 480 frame — a third of
/// the 40 Hz frame budget. Instead the constructor draws a table of 2¹⁶ unit normals (standardised
/// to mean 0 and variance 1 exactly) and each image row reads a contiguous run of it from a random
/// offset: one generator call per row and a branch-free, vectorised multiply-add per pixel
/// (BM_DepthNoise times it). Rows of a frame and successive frames see different offsets; two
/// rows share values only where their runs overlap, which is rare and harmless for blob depth
/// averaging, but the noise is a resampling of 65536 values, not fresh per pixel. Speckle draws the
/// gap to the next missing pixel from the geometric distribution: one logarithm per missing pixel,
/// not one random number per pixel.
class DepthNoise {
 public:
  /// Throws std::invalid_argument for a non-positive focal length, baseline or range, a negative
  /// disparity sigma, or a speckle fraction outside [0, 1].
  DepthNoise(const DepthNoiseSpec& spec, Random rng);

  /// Perturbs every valid pixel (depth > 0) of a CV_32F depth image (m), at most 65536 px wide.
  /// Invalid pixels stay 0.
  void apply(cv::Mat* depth);

  /// The model's standard deviation at depth z (m): z² s / (f b).
  double sigma(double z) const { return z * z * sigma_per_z2_; }

  const DepthNoiseSpec& spec() const { return spec_; }

 private:
  std::uint64_t next_speckle_gap();

  static constexpr std::size_t kTableSize = std::size_t{1} << 16;

  DepthNoiseSpec spec_;
  Random rng_;
  double sigma_per_z2_;           // s / (f b), 1/m
  std::vector<float> normals_;    // kTableSize standard normals
  std::uint64_t until_speckle_;   // pixels (row-major) before the next missing one
};

}  // namespace rvs::engine
