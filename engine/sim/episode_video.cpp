// The operator's episode video (see episode_video.hpp).
#include "engine/sim/episode_video.hpp"

#include <algorithm>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>
#include <thread>

namespace rvs::engine {
namespace {

constexpr int kHudHeight = 32;

constexpr double kChaseHfovDeg = 75.0;

RendererSettings chase_settings(int width, int height, double hfov_deg) {
  RendererSettings s;
  s.intrinsics = CameraIntrinsics::from_hfov(width, height, hfov_deg);
  s.min_range = 0.05;
  s.max_range = 30.0;  // inside the ground's 50 m extent
  return s;
}

const cv::Scalar kTargetColour(80, 220, 60), kObstacleColour(40, 40, 235), kUnknownColour(170, 170, 170);

}  // namespace

Eigen::Isometry3d look_at(const Eigen::Vector3d& from, const Eigen::Vector3d& at) {
  const Eigen::Vector3d z = (at - from).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d::UnitZ().cross(z).normalized();  // world down × forward
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = z.cross(x);
  T.linear().col(2) = z;
  T.translation() = from;
  return T;
}

ChaseView::ChaseView(int width, int height, double hfov_deg, const Model& drone, const Model& ball)
    : renderer_(chase_settings(width, height, hfov_deg)), ball_(ball) {
  drone_model_ = renderer_.add_model(drone);
}

int ChaseView::ball_model(double radius) {
  for (const auto& [r, handle] : ball_models_)
    if (r == radius) return handle;
  ball_models_.emplace_back(radius, renderer_.add_model(ball_.scaled_to_radius(radius)));
  return ball_models_.back().second;
}

void ChaseView::render(const VideoState& s, const Eigen::Isometry3d& world_T_camera, cv::Mat* bgr) {
  scene_.items.clear();
  scene_.world_T_camera = world_T_camera;
  SceneItem drone;
  drone.model = drone_model_;
  drone.world_T_item = s.world_T_body;
  scene_.items.push_back(drone);
  for (const auto& [p, r] : s.targets) {
    SceneItem item;
    item.model = ball_model(r);
    item.world_T_item.translation() = p;
    scene_.items.push_back(item);
  }
  for (const auto& [pose, r] : s.balls) {
    SceneItem item;
    item.model = ball_model(r);
    item.world_T_item = pose;
    scene_.items.push_back(item);
  }
  renderer_.render(scene_, bgr, nullptr);
}

// H.264 encoding costs tens of milliseconds a frame: a worker thread does it, so the game loop only
// copies the frame into a short queue (and waits when the queue is full: no frame is dropped).
struct EpisodeVideo::Writer {
  cv::VideoWriter video;
  std::deque<cv::Mat> queue;
  std::mutex mutex;
  std::condition_variable changed;
  bool closing = false;
  std::thread worker;

  Writer(const std::string& path, double fps, cv::Size size) {
    video.open(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('a', 'v', 'c', '1'), fps, size);
    if (!video.isOpened()) {
      throw std::runtime_error("cannot write the video '" + path +
                               "': OpenCV's FFmpeg backend did not open an H.264 (avc1) writer there "
                               "(is the folder writable? Debian: libopencv-videoio-dev, ffmpeg)");
    }
    worker = std::thread([this] { run(); });
  }
  ~Writer() { finish(); }

  void push(const cv::Mat& frame) {
    std::unique_lock<std::mutex> lock(mutex);
    changed.wait(lock, [&] { return queue.size() < 8; });
    queue.push_back(frame.clone());
    changed.notify_all();
  }
  void finish() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (closing) return;
      closing = true;
    }
    changed.notify_all();
    if (worker.joinable()) worker.join();
    video.release();
  }

 private:
  void run() {
    for (;;) {
      cv::Mat frame;
      {
        std::unique_lock<std::mutex> lock(mutex);
        changed.wait(lock, [&] { return closing || !queue.empty(); });
        if (queue.empty()) return;
        frame = std::move(queue.front());
        queue.pop_front();
      }
      changed.notify_all();
      video.write(frame);
    }
  }
};

EpisodeVideo::EpisodeVideo(const VideoSpec& spec, const CameraIntrinsics& onboard, const Model& drone, const Model& ball,
                           const Eigen::Vector3d& world_look_from, const Eigen::Vector3d& world_look_at)
    : spec_(spec), onboard_(onboard), chase_view_(spec.chase_width, spec.chase_height, kChaseHfovDeg, drone, ball),
      world_T_chase_(look_at(world_look_from, world_look_at)) {
  if (!(spec.fps > 0.0) || !(spec.slowmo >= 1.0)) {
    throw std::invalid_argument("video: fps must be positive and slowmo >= 1 (1: no slow motion)");
  }
  const int width = spec.chase_width + onboard.width;
  const int height = std::max(spec.chase_height, onboard.height) + kHudHeight;
  canvas_.create(height + height % 2, width + width % 2, CV_8UC3);  // H.264 wants even sizes
  writer_ = std::make_unique<Writer>(spec.path, spec.fps, canvas_.size());
}

EpisodeVideo::~EpisodeVideo() { close(); }

void EpisodeVideo::close() {
  if (writer_) writer_->finish();
}

void EpisodeVideo::slow_down_from(double t) {
  if (spec_.slowmo > 1.0) slow_.emplace_back(t, t + spec_.slowmo_window);
}

void EpisodeVideo::write(VideoState s, const cv::Mat& onboard_bgr, const std::vector<VideoDetection>& detections) {
  s.slow = std::any_of(slow_.begin(), slow_.end(), [&](const auto& w) { return s.t >= w.first && s.t < w.second; });
  next_t_ = s.t + (s.slow ? 1.0 / (spec_.fps * spec_.slowmo) : 1.0 / spec_.fps);

  chase_view_.render(s, world_T_chase_, &chase_);

  canvas_.setTo(cv::Scalar(24, 24, 24));
  chase_.copyTo(canvas_(cv::Rect(0, 0, chase_.cols, chase_.rows)));
  cv::putText(canvas_, "third person", {10, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
  draw_onboard_panel(canvas_(cv::Rect(spec_.chase_width, 0, onboard_.width, onboard_.height)), onboard_bgr, detections, s);
  draw_hud(s);
  writer_->push(canvas_);
  ++frames_;
}

void draw_onboard_panel(cv::Mat panel, const cv::Mat& bgr, const std::vector<VideoDetection>& detections,
                        const VideoState& s) {
  if (bgr.empty()) {
    cv::putText(panel, "oracle perception: no camera image", {20, panel.rows / 2}, cv::FONT_HERSHEY_SIMPLEX, 0.7,
                cv::Scalar(200, 200, 200), 1, cv::LINE_AA);
    return;
  }
  bgr.copyTo(panel);
  for (const VideoDetection& d : detections) {
    const cv::Point c(static_cast<int>(std::lround(d.pixel.x())), static_cast<int>(std::lround(d.pixel.y())));
    const int r = static_cast<int>(std::lround(d.radius_px)) + 4;
    const cv::Scalar colour = d.id == kObstacleId ? kObstacleColour : d.id >= 0 ? kTargetColour : kUnknownColour;
    cv::circle(panel, c, r, colour, 2, cv::LINE_AA);
    static constexpr const char* kTargetLabels[kMaxTargets] = {"target i", "target j", "target 3", "target 4"};
    const char* label = d.id == kObstacleId ? "obstacle" : d.id >= 0 && d.id < kMaxTargets ? kTargetLabels[d.id] : "?";
    cv::putText(panel, label, {c.x + r + 3, c.y - r}, cv::FONT_HERSHEY_SIMPLEX, 0.5, colour, 1, cv::LINE_AA);
  }
  cv::putText(panel, "onboard camera (detections)", {10, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(20, 20, 20), 1,
              cv::LINE_AA);
  if (s.safe_distance > 0.0 && s.obstacle_tracked) {
    const bool inside = s.obstacle_distance < s.safe_distance;
    char text[96];
    std::snprintf(text, sizeof text, "%s  obstacle %.2f m (d = %.1f m)", inside ? "AVOIDING" : "obstacle seen",
                  s.obstacle_distance, s.safe_distance);
    cv::putText(panel, text, {10, panel.rows - 14}, cv::FONT_HERSHEY_SIMPLEX, 0.65,
                inside ? kObstacleColour : cv::Scalar(0, 200, 255), 2, cv::LINE_AA);
  }
}

void EpisodeVideo::draw_hud(const VideoState& s) {
  char clearance[32] = "-";
  if (s.clearance < 1e3) std::snprintf(clearance, sizeof clearance, "%.3f m", s.clearance);
  char text[200];
  std::snprintf(text, sizeof text, "t %6.2f s   clearance %s   position error %.3f m   %s%s", s.t, clearance,
                s.position_error, s.controller.c_str(), s.slow ? "   [slow motion]" : "");
  cv::putText(canvas_, text, {10, canvas_.rows - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(235, 235, 235), 1,
              cv::LINE_AA);
}

}  // namespace rvs::engine
