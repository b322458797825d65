// The episode video: an H.264 file with one frame per 1/fps of simulated time (K times more in the
// slow-motion stretch after a throw), both panels drawn, and a clear error when it cannot be written.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/videoio.hpp>

#include "engine/sim/simulation.hpp"

namespace rvs::engine {
namespace {

std::string temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("rvs_video_" + name);
  std::filesystem::remove_all(dir);
  return dir.string();
}

TEST(EpisodeVideo, OneFramePerPeriodAndSlowMotionAfterTheThrow) {
  ScenarioSpec spec;
  spec.duration = 2.0;
  spec.throws[0].t = 1.0;
  RunOptions options;
  options.out_dir = temp_dir("slowmo");
  options.video.enabled = true;
  options.video.fps = 25.0;
  options.video.slowmo = 4.0;
  options.video.slowmo_window = 0.5;
  const RunSummary s = run_scenario(spec, options);
  ASSERT_TRUE(s.complete) << s.error;
  ASSERT_EQ(s.video_path, options.out_dir + "/episode.mp4");
  // 1.5 s at 25 fps plus 0.5 s at 100 fps (the 4× stretch): 37.5 + 50 frames.
  EXPECT_NEAR(s.video_frames, 88, 2);
  cv::VideoCapture in(s.video_path, cv::CAP_FFMPEG);
  ASSERT_TRUE(in.isOpened());
  EXPECT_EQ(static_cast<int>(in.get(cv::CAP_PROP_FRAME_WIDTH)), 640 + EpisodeFrame::kDividerWidth + spec.camera.width);
  cv::Mat frame;
  int frames = 0;
  double onboard_spread = 0.0;
  while (in.read(frame)) {
    if (++frames != 20) continue;
    // The onboard panel (right) shows the scene, not a flat fill: the targets, ground and sky.
    cv::Scalar mean, stddev;
    cv::meanStdDev(frame(cv::Rect(640 + EpisodeFrame::kDividerWidth, 0, spec.camera.width, spec.camera.height)), mean, stddev);
    onboard_spread = stddev[0] + stddev[1] + stddev[2];
  }
  EXPECT_EQ(frames, s.video_frames);
  EXPECT_GT(onboard_spread, 20.0);
}

TEST(EpisodeVideo, AnUnwritablePathIsAnErrorNamingIt) {
  ScenarioSpec spec;
  spec.perception = PerceptionMode::kOracle;
  spec.duration = 0.2;
  RunOptions options;
  options.out_dir = temp_dir("bad");
  options.video.enabled = true;
  options.video.path = "/nonexistent-folder/episode.mp4";
  try {
    run_scenario(spec, options);
    ADD_FAILURE() << "wrote a video into a missing folder";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-folder/episode.mp4"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rvs::engine
