// Ball detection (see blob_detector.hpp).
#include "perception/blob_detector.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

namespace rvs::perception {
namespace {

cv::Ptr<cv::SimpleBlobDetector> make_detector(const BlobDetectorSettings& s) {
  cv::SimpleBlobDetector::Params p;
  // The input is already a binary colour mask: one threshold level is enough.
  p.minThreshold = 127;
  p.maxThreshold = 128;
  p.thresholdStep = 10;
  p.minRepeatability = 1;
  p.filterByColor = true;
  p.blobColor = 255;
  // A ball passing in front of a target can sit a few pixels from it.
  p.minDistBetweenBlobs = 2.0f;
  p.filterByArea = true;
  p.minArea = static_cast<float>(M_PI * s.min_radius_px * s.min_radius_px);
  p.maxArea = 1e7f;
  p.filterByCircularity = true;
  p.minCircularity = static_cast<float>(s.min_circularity);
  p.filterByConvexity = true;
  p.minConvexity = static_cast<float>(s.min_convexity);
  p.filterByInertia = true;
  p.minInertiaRatio = 0.3f;  // a ball's silhouette is an ellipse close to a circle anywhere in the image
  return cv::SimpleBlobDetector::create(p);
}

// Area-equivalent radius of the mask around a keypoint: less biased than the detector's median
// contour distance, which runs through boundary pixel centres (half a pixel inside).
double mask_radius(const cv::Mat& mask, const Eigen::Vector2d& c, double r) {
  const double reach = r + 2.0;
  const int u0 = std::max(0, static_cast<int>(std::floor(c.x() - reach)));
  const int u1 = std::min(mask.cols - 1, static_cast<int>(std::ceil(c.x() + reach)));
  const int v0 = std::max(0, static_cast<int>(std::floor(c.y() - reach)));
  const int v1 = std::min(mask.rows - 1, static_cast<int>(std::ceil(c.y() + reach)));
  int count = 0;
  for (int v = v0; v <= v1; ++v) {
    const auto* row = mask.ptr<std::uint8_t>(v);
    const double dv = v - c.y();
    for (int u = u0; u <= u1; ++u) {
      const double du = u - c.x();
      count += row[u] != 0 && du * du + dv * dv <= reach * reach;
    }
  }
  return std::sqrt(count / M_PI);
}

// OpenCV's fixed-point 8-bit HSV (cv::COLOR_BGR2HSV, hue in [0, 180)): 12-bit reciprocal tables,
// rounded to nearest, as its own conversion uses.
constexpr int kHsvShift = 12;
struct HsvTables {
  std::array<int, 256> saturation{}, hue{};
  HsvTables() {
    for (int i = 1; i < 256; ++i) {
      saturation[static_cast<std::size_t>(i)] = static_cast<int>(std::lround((255 << kHsvShift) / static_cast<double>(i)));
      hue[static_cast<std::size_t>(i)] = static_cast<int>(std::lround((180 << kHsvShift) / (6.0 * i)));
    }
  }
};

}  // namespace

void ball_colour_mask(const cv::Mat& bgr, const BlobDetectorSettings& s, cv::Mat* mask) {
  static const HsvTables tables;
  constexpr int kHalf = 1 << (kHsvShift - 1);
  // OpenCV's exact test for one pixel. Most pixels (floor, backdrop, the targets' rims) fail on
  // value or saturation: no hue for them.
  const auto exact = [&](int b, int g, int r) -> std::uint8_t {
    const int value = std::max(r, std::max(g, b));
    const int diff = value - std::min(r, std::min(g, b));
    if (value < s.value_min) return 0;
    const int saturation = (diff * tables.saturation[static_cast<std::size_t>(value)] + kHalf) >> kHsvShift;
    if (saturation < s.saturation_min) return 0;
    int hue = value == r ? g - b : value == g ? b - r + 2 * diff : r - g + 4 * diff;
    hue = (hue * tables.hue[static_cast<std::size_t>(diff)] + kHalf) >> kHsvShift;
    if (hue < 0) hue += 180;
    return hue >= s.hue_min && hue <= s.hue_max ? 255 : 0;
  };
  mask->create(bgr.rows, bgr.cols, CV_8U);
#if CV_SIMD128
  // A necessary condition, 16 pixels at a time: value ≥ value_min and diff · 255 > (s_min − 1) ·
  // value. The exact saturation is (diff · T + 2¹¹) >> 12 with T within 0.5 of 255 · 2¹² / value,
  // so it reaches s_min only where diff · 255 / value > s_min − 0.54. Blocks where no pixel passes
  // (nearly all of an image: balls are small) are written as zeros; the others take the exact test
  // pixel by pixel, so the mask stays the same bit for bit. The thresholds are clamped to 8 bits only
  // in the direction that lets more pixels through to the exact test.
  const cv::v_uint8x16 value_min = cv::v_setall_u8(static_cast<std::uint8_t>(std::clamp(s.value_min, 0, 255)));
  const bool test_saturation = s.saturation_min >= 1;
  const cv::v_uint16x8 sat_k = cv::v_setall_u16(static_cast<std::uint16_t>(std::clamp(s.saturation_min - 1, 0, 255)));
  const cv::v_uint16x8 k255 = cv::v_setall_u16(255);
#endif
  for (int v = 0; v < bgr.rows; ++v) {
    const std::uint8_t* px = bgr.ptr<std::uint8_t>(v);
    std::uint8_t* out = mask->ptr<std::uint8_t>(v);
    int u = 0;
#if CV_SIMD128
    for (; u + 16 <= bgr.cols; u += 16) {
      cv::v_uint8x16 b, g, r;
      cv::v_load_deinterleave(px + 3 * u, b, g, r);
      const cv::v_uint8x16 hi = cv::v_max(r, cv::v_max(g, b));
      cv::v_uint8x16 candidate = hi >= value_min;
      if (test_saturation) {
        const cv::v_uint8x16 diff = hi - cv::v_min(r, cv::v_min(g, b));
        cv::v_uint16x8 d0, d1, h0, h1;
        cv::v_expand(diff, d0, d1);
        cv::v_expand(hi, h0, h1);
        // Both products stay below 2¹⁶: a wrapping multiply is exact.
        candidate &= cv::v_pack(cv::v_mul_wrap(d0, k255) > cv::v_mul_wrap(h0, sat_k),
                                cv::v_mul_wrap(d1, k255) > cv::v_mul_wrap(h1, sat_k));
      }
      if (!cv::v_check_any(candidate)) {
        cv::v_store(out + u, cv::v_setzero_u8());
        continue;
      }
      for (int i = u; i < u + 16; ++i) out[i] = exact(px[3 * i], px[3 * i + 1], px[3 * i + 2]);
    }
#endif
    for (; u < bgr.cols; ++u) out[u] = exact(px[3 * u], px[3 * u + 1], px[3 * u + 2]);
  }
}

BlobDetector::BlobDetector(const BlobDetectorSettings& settings) : settings_(settings), detector_(make_detector(settings)) {
  keypoints_.reserve(16);
  depths_.reserve(4096);
}

void BlobDetector::detect(const RgbdFrame& frame, std::vector<Blob>* out) {
  out->clear();
  ball_colour_mask(frame.bgr, settings_, &mask_);
  keypoints_.clear();
  detector_->detect(mask_, keypoints_);
  const CameraIntrinsics& K = frame.intrinsics;
  for (const cv::KeyPoint& kp : keypoints_) {
    Blob b;
    b.pixel = Eigen::Vector2d(kp.pt.x, kp.pt.y);
    b.radius_px = mask_radius(mask_, b.pixel, 0.5 * kp.size);
    const double m = b.radius_px + settings_.border_margin_px;
    const bool cut = b.pixel.x() - m < -0.5 || b.pixel.y() - m < -0.5 || b.pixel.x() + m > K.width - 0.5 ||
                     b.pixel.y() + m > K.height - 0.5;
    if (cut) continue;  // partly outside the image: centre and size would be wrong
    b.has_depth = measure_depth(frame.depth, K, &b);
    out->push_back(b);
  }
}

// Front-surface depth → ball centre. The silhouette of a ball of radius R at distance d subtends
// sin θ = R / d, and θ ≈ atan(r_px / f); along the central ray the front surface is at d - R.
// So d = s / (1 - sin θ), with s the distance to the surface along the ray: the ball's size need not
// be known (the paper's detector does not know it either).
bool BlobDetector::measure_depth(const cv::Mat& depth, const CameraIntrinsics& K, Blob* b) {
  const double a = settings_.inner_disc;
  const double r = a * b->radius_px;
  const int u0 = std::max(0, static_cast<int>(std::floor(b->pixel.x() - r)));
  const int u1 = std::min(depth.cols - 1, static_cast<int>(std::ceil(b->pixel.x() + r)));
  const int v0 = std::max(0, static_cast<int>(std::floor(b->pixel.y() - r)));
  const int v1 = std::min(depth.rows - 1, static_cast<int>(std::ceil(b->pixel.y() + r)));
  // Small blobs: at least the pixels nearest the centre.
  const double reach2 = std::max(r * r, 2.0);
  depths_.clear();
  for (int v = v0; v <= v1; ++v) {
    const float* drow = depth.ptr<float>(v);
    const auto* mrow = mask_.ptr<std::uint8_t>(v);
    const double dv = v - b->pixel.y();
    for (int u = u0; u <= u1; ++u) {
      const double du = u - b->pixel.x();
      if (du * du + dv * dv > reach2 || mrow[u] == 0 || !(drow[u] > 0.0f)) continue;
      depths_.push_back(drow[u]);
    }
  }
  b->depth_pixels = static_cast<int>(depths_.size());
  if (b->depth_pixels < settings_.min_depth_pixels) return false;
  const auto nth = [&](double q) {
    auto it = depths_.begin() + static_cast<std::ptrdiff_t>(q * (depths_.size() - 1));
    std::nth_element(depths_.begin(), it, depths_.end());
    return static_cast<double>(*it);
  };
  const double median = nth(0.5);
  const double q1 = nth(0.25), q3 = nth(0.75);

  const Eigen::Vector3d ray((b->pixel.x() - K.cx) / K.fx, (b->pixel.y() - K.cy) / K.fy, 1.0);
  // Off the axis by α the image plane is stretched by 1/cos²α radially and 1/cos α across, so the
  // silhouette's area-equivalent radius is f tan θ / cos^1.5 α.
  const double cos_alpha = 1.0 / ray.norm();
  const double sin_theta = std::sin(std::atan(b->radius_px * std::pow(cos_alpha, 1.5) / K.fx));
  // Over the inner disc of relative radius a, the median of ρ² is about a²/2, so the median surface
  // sits R (1 - √(1 - a²/2)) behind the surface point on the central ray.
  const double disc_offset = 1.0 - std::sqrt(1.0 - 0.5 * a * a);
  const double s_median = median * ray.norm();                      // along the ray, at the median
  const double d = s_median / (1.0 - sin_theta + sin_theta * disc_offset);  // s = d - R - R·offset
  b->radius_m = d * sin_theta;
  if (q3 - q1 > settings_.max_depth_spread_radii * b->radius_m + 0.02 * median) return false;  // two surfaces
  b->surface_depth = median;
  b->camera_p = d * ray.normalized();
  return true;
}

}  // namespace rvs::perception
