// The operator's episode video (see episode_video.hpp).
#include "engine/sim/episode_video.hpp"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "engine/sim/video_encoder.hpp"

namespace rvs::engine {

// H.264 encoding costs tens of milliseconds a frame: a worker thread does it, so the game loop only
// copies the frame into a short queue (and waits when the queue is full: no frame is dropped).
struct EpisodeVideo::Writer {
  std::unique_ptr<VideoEncoder> video;
  std::deque<cv::Mat> queue;
  std::mutex mutex;
  std::condition_variable changed;
  bool closing = false;
  std::thread worker;

  Writer(const std::string& path, double fps, cv::Size size) : video(open_video_encoder(path, fps, size)) {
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
    video->release();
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
      video->write(frame);
    }
  }
};

EpisodeVideo::EpisodeVideo(const VideoSpec& spec, const CameraIntrinsics& onboard, const Model& drone, const Model& ball)
    : spec_(spec), frame_(spec.chase_width, spec.chase_height, onboard, drone, ball) {
  if (!(spec.fps > 0.0) || !(spec.slowmo >= 1.0)) {
    throw std::invalid_argument("video: fps must be positive and slowmo >= 1 (1: no slow motion)");
  }
  writer_ = std::make_unique<Writer>(spec.path, spec.fps, frame_.size());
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
  writer_->push(frame_.draw(s, onboard_bgr, detections));
  ++frames_;
}

}  // namespace rvs::engine
