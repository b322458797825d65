// The encoder module (see video_encoder.hpp): OpenCV's VideoWriter, FFmpeg backend. Built as a
// shared module that only open_video_encoder() loads.
#include <opencv2/videoio.hpp>

#include "engine/sim/video_encoder.hpp"

namespace {

class OpenCvEncoder final : public rvs::engine::VideoEncoder {
 public:
  bool open(const char* path, double fps, cv::Size size) {
    const int h264 = cv::VideoWriter::fourcc('a', 'v', 'c', '1');
    return video_.open(path, cv::CAP_FFMPEG, h264, fps, size) && video_.isOpened();
  }
  void write(const cv::Mat& bgr) override { video_.write(bgr); }
  void release() override { video_.release(); }

 private:
  cv::VideoWriter video_;
};

}  // namespace

extern "C" rvs::engine::VideoEncoder* rvs_open_video_encoder(const char* path, double fps, int width, int height) {
  auto* encoder = new OpenCvEncoder();
  if (!encoder->open(path, fps, cv::Size(width, height))) {
    delete encoder;
    return nullptr;
  }
  return encoder;
}
