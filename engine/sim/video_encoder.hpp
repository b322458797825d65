// The H.264 encoder behind the episode video, loaded on first use. OpenCV's videoio and what it
// pulls in (FFmpeg's codecs, and through them GDAL, DICOM, HEVC decoders: most of the shared
// libraries rvs would otherwise load) live in a module of their own (video_encoder_module.cpp), so
// that the many processes that write no video — `rvs run --no-video`, `rvs check`, every sweep
// worker, the tests — neither load them nor resolve their symbols at start-up.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>

namespace rvs::engine {

class VideoEncoder {
 public:
  virtual ~VideoEncoder() = default;
  /// Appends one frame (CV_8UC3, BGR, the size the encoder was opened with).
  virtual void write(const cv::Mat& bgr) = 0;
  /// Finishes the file; write() may not be called afterwards.
  virtual void release() = 0;
};

/// Opens an H.264 (avc1) writer at `path` through OpenCV's FFmpeg backend, loading the encoder
/// module the first time. Throws std::runtime_error naming what failed (the module, or the writer).
std::unique_ptr<VideoEncoder> open_video_encoder(const std::string& path, double fps, cv::Size size);

}  // namespace rvs::engine

/// The module's entry point (looked up by name): an open encoder, or null where OpenCV could not
/// open one at `path`.
extern "C" rvs::engine::VideoEncoder* rvs_open_video_encoder(const char* path, double fps, int width, int height);
