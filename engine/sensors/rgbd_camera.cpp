// The onboard RGB-D camera (see rgbd_camera.hpp).
#include "engine/sensors/rgbd_camera.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

namespace rvs::engine {
namespace {

RendererSettings renderer_settings(const CameraSpec& spec, RenderPlatform platform) {
  if (spec.width < 16 || spec.height < 16 || spec.width > 4096 || spec.height > 4096)
    throw std::invalid_argument("camera: image size " + std::to_string(spec.width) + " x " + std::to_string(spec.height) +
                                " px; expected 16 … 4096 each (the D455 streams 848 x 480)");
  if (!(spec.hfov_deg > 10.0 && spec.hfov_deg < 170.0))
    throw std::invalid_argument("camera: hfov_deg = " + std::to_string(spec.hfov_deg) + "; expected 10 … 170 (D455: 87)");
  if (!(spec.min_range > 0.0 && spec.max_range > spec.min_range))
    throw std::invalid_argument("camera: depth range must satisfy 0 < min_range < max_range (D455: 0.33 … 6 m)");
  RendererSettings s;
  s.intrinsics = spec.intrinsics();
  s.min_range = spec.min_range;
  s.max_range = spec.max_range;
  s.platform = platform;
  return s;
}

DepthNoiseSpec noise_spec(const CameraSpec& spec) {
  DepthNoiseSpec n;
  n.focal_px = spec.intrinsics().fx;
  n.baseline = spec.baseline;
  n.disparity_sigma = spec.disparity_sigma;
  n.speckle = spec.speckle;
  n.min_range = spec.min_range;
  n.max_range = spec.max_range;
  return n;
}

}  // namespace

RgbdCamera::RgbdCamera(const CameraSpec& spec, const Eigen::Isometry3d& body_T_camera, Random rng, RenderPlatform platform)
    : spec_(spec), intrinsics_(spec.intrinsics()), body_T_camera_(body_T_camera),
      renderer_(renderer_settings(spec, platform)), noise_(noise_spec(spec), rng) {
  const int in_flight = static_cast<int>(std::ceil(spec.latency * spec.rate_hz)) + 2;
  queue_.resize(static_cast<std::size_t>(in_flight));
  for (RgbdFrame& f : queue_) {
    f.intrinsics = intrinsics_;
    f.bgr.create(intrinsics_.height, intrinsics_.width, CV_8UC3);
    f.depth.create(intrinsics_.height, intrinsics_.width, CV_32F);
  }
}

void RgbdCamera::capture(double t, const Eigen::Isometry3d& world_T_body, SceneSnapshot* scene) {
  if (delivered_pending_) {
    head_ = (head_ + 1) % static_cast<int>(queue_.size());
    --size_;
    delivered_pending_ = false;
  }
  const int n = static_cast<int>(queue_.size());
  if (size_ == n) {  // cannot happen with the queue sized from latency and rate; drop the oldest
    head_ = (head_ + 1) % n;
    --size_;
  }
  RgbdFrame& f = queue_[(head_ + size_) % n];
  const auto start = std::chrono::steady_clock::now();
  scene->world_T_camera = world_T_body * body_T_camera_;
  renderer_.render(*scene, &f.bgr, &f.depth);
  noise_.apply(&f.depth);
  last_render_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  f.t_capture = t;
  ++size_;
}

const RgbdFrame* RgbdCamera::deliver(double t) {
  if (delivered_pending_) {
    head_ = (head_ + 1) % static_cast<int>(queue_.size());
    --size_;
    delivered_pending_ = false;
  }
  if (size_ == 0 || queue_[head_].t_capture + spec_.latency > t + 1e-9) return nullptr;
  delivered_pending_ = true;
  return &queue_[head_];
}

}  // namespace rvs::engine
