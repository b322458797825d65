// The operator's episode video (episode.mp4, H.264): side by side a third-person view of the scene
// from a camera that follows the drone (with the thrown balls' trails), and the onboard colour
// image with the detected balls, their identities, a legend and the mode banner; a status line
// under both. Optional slow motion around each throw. Written as the run goes; it never feeds back
// into the simulation.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "engine/geometry/triangle_mesh.hpp"
#include "engine/sim/chase_view.hpp"
#include "engine/sim/episode_frame.hpp"
#include "engine/sim/video_hud.hpp"
#include "engine/sim/video_state.hpp"
#include "interface/rgbd_frame.hpp"

namespace rvs::engine {

struct VideoSpec {
  bool enabled = false;
  std::string path;               ///< e.g. runs/latest/episode.mp4
  double fps = 25.0;              ///< playback frame rate
  /// K ≥ 1: from each throw until `slowmo_window` s later, frames are taken K times as often in
  /// simulated time, so that stretch plays K times slower.
  double slowmo = 1.0;
  double slowmo_window = 1.5;     ///< s
  int chase_width = 640, chase_height = 480;  ///< px, the third-person view
};

class EpisodeVideo {
 public:
  /// Opens the renderer and the H.264 writer. Throws RenderError (no EGL) or std::runtime_error
  /// naming the file when the video cannot be written.
  EpisodeVideo(const VideoSpec& spec, const CameraIntrinsics& onboard, const Model& drone, const Model& ball);
  ~EpisodeVideo();
  EpisodeVideo(const EpisodeVideo&) = delete;
  EpisodeVideo& operator=(const EpisodeVideo&) = delete;

  /// Starts a slow-motion stretch at t (a throw).
  void slow_down_from(double t);
  /// Whether a frame is due at simulated time t.
  bool due(double t) const { return t + 1e-9 >= next_t_; }
  /// Renders and writes one frame. onboard_bgr may be empty (oracle perception).
  void write(VideoState state, const cv::Mat& onboard_bgr, const std::vector<VideoDetection>& detections);
  /// Finishes the file (also done by the destructor).
  void close();

  int frames() const { return frames_; }
  const std::string& path() const { return spec_.path; }

 private:
  struct Writer;
  VideoSpec spec_;
  EpisodeFrame frame_;
  std::unique_ptr<Writer> writer_;
  std::vector<std::pair<double, double>> slow_;  // [t0, t1) stretches
  double next_t_ = 0.0;
  int frames_ = 0;
};

}  // namespace rvs::engine
