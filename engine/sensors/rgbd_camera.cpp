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
      renderer_(renderer_settings(spec, platform)), noise_(noise_spec(spec), rng), platform_(renderer_.platform_description()) {
  const int in_flight = static_cast<int>(std::ceil(spec.latency * spec.rate_hz)) + 2;
  queue_.resize(static_cast<std::size_t>(in_flight));
  scenes_.resize(queue_.size());
  rgba_.resize(queue_.size());
  holes_.resize(queue_.size());
  render_ms_.assign(queue_.size(), 0.0);
  rendered_.assign(queue_.size(), 0);
  for (std::size_t i = 0; i < queue_.size(); ++i) {
    RgbdFrame& f = queue_[i];
    f.intrinsics = intrinsics_;
    f.bgr.create(intrinsics_.height, intrinsics_.width, CV_8UC3);
    f.depth.create(intrinsics_.height, intrinsics_.width, CV_32F);
    rgba_[i].create(intrinsics_.height, intrinsics_.width, CV_8UC4);
  }
  // The renderer leaves its GL context free after construction: from here on only the camera
  // thread touches it.
  thread_ = std::thread([this] { run(); });
}

RgbdCamera::~RgbdCamera() {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return pending_ == 0 && job_model_ == nullptr; });
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

// The camera thread: models to upload first, then the queued frames in capture order.
void RgbdCamera::run() {
  const int n = static_cast<int>(queue_.size());
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] { return stop_ || job_model_ != nullptr || pending_ > 0; });
    if (job_model_ != nullptr) {
      const Model* model = job_model_;
      lock.unlock();
      int handle = -1;
      try {
        handle = renderer_.add_model(*model);
      } catch (...) {
        lock.lock();
        error_ = std::current_exception();
        lock.unlock();
      }
      lock.lock();
      job_handle_ = handle;
      job_model_ = nullptr;
      changed_.notify_all();
      continue;
    }
    if (pending_ == 0) return;  // stop_, with nothing left to render
    const int slot = render_slot_;
    lock.unlock();
    bool rendered = true;
    try {
      const auto start = std::chrono::steady_clock::now();
      renderer_.render_rgba(scenes_[slot], &rgba_[slot], &queue_[slot].depth);
      render_ms_[slot] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    } catch (...) {
      rendered = false;
      lock.lock();
      error_ = std::current_exception();
      lock.unlock();
    }
    lock.lock();
    rendered_[slot] = rendered;
    render_slot_ = (slot + 1) % n;
    --pending_;
    changed_.notify_all();
  }
}

void RgbdCamera::wait_idle() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return pending_ == 0 && job_model_ == nullptr; });
  if (error_) {
    std::exception_ptr e = error_;
    error_ = nullptr;
    std::rethrow_exception(e);
  }
}

int RgbdCamera::add_model(const Model& model) {
  wait_idle();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_model_ = &model;
  }
  changed_.notify_all();
  wait_idle();
  return job_handle_;
}

// The frame deliver() handed out last stays valid until the next call; then its slot is free.
void RgbdCamera::release_delivered() {
  if (!delivered_pending_) return;
  head_ = (head_ + 1) % static_cast<int>(queue_.size());
  --size_;
  delivered_pending_ = false;
}

void RgbdCamera::capture(double t, const Eigen::Isometry3d& world_T_body, SceneSnapshot* scene, const DepthHoles& holes) {
  release_delivered();
  const int n = static_cast<int>(queue_.size());
  if (size_ == n) {  // cannot happen with the queue sized from latency and rate; drop the oldest
    wait_idle();     // (once its render is done: the thread may be drawing into it)
    head_ = (head_ + 1) % n;
    --size_;
  }
  const int slot = (head_ + size_) % n;
  scene->world_T_camera = world_T_body * body_T_camera_;
  SceneSnapshot& queued = scenes_[slot];  // not in flight: the thread does not touch it
  queued.world_T_camera = scene->world_T_camera;
  queued.items = scene->items;  // reuses its capacity
  queued.ground = scene->ground;
  queued.backdrop = scene->backdrop;
  holes_[slot] = holes;
  queue_[slot].t_capture = t;
  ++size_;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    rendered_[slot] = 0;
    ++pending_;
  }
  changed_.notify_all();
}

const RgbdFrame* RgbdCamera::deliver(double t) {
  release_delivered();
  if (size_ == 0 || queue_[head_].t_capture + spec_.latency > t + 1e-9) return nullptr;
  bool rendered = false;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return rendered_[head_] || error_; });
    rendered = rendered_[head_];
  }
  if (!rendered) wait_idle();  // rethrows the thread's error
  finish(head_);
  delivered_pending_ = true;
  return &queue_[head_];
}

// Each frame is delivered once, in capture order: the noise and hole generators see the frames in
// the order the camera thread used to apply them in.
void RgbdCamera::finish(int slot) {
  const auto start = std::chrono::steady_clock::now();
  RgbdFrame& f = queue_[slot];
  RgbdRenderer::rgba_to_bgr(rgba_[slot], &f.bgr);
  noise_.apply(&f.depth);
  if (holes_[slot].fraction > 0.0) punch_depth_holes(&f.depth, holes_[slot], &hole_rng_);
  last_render_ms_ =
      render_ms_[slot] + std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace rvs::engine
