// Loading the encoder module (see video_encoder.hpp).
#include "engine/sim/video_encoder.hpp"

#include <dlfcn.h>

#include <mutex>
#include <stdexcept>

namespace rvs::engine {
namespace {

using OpenFn = VideoEncoder* (*)(const char*, double, int, int);

// Loaded once and never unloaded: encoders and the codec threads FFmpeg starts outlive any one
// video, and unloading a module that started threads is unsafe.
OpenFn load_module(std::string* error) {
  static std::once_flag once;
  static OpenFn open = nullptr;
  static std::string why;
  std::call_once(once, [] {
    void* module = dlopen(RVS_VIDEO_ENCODER_MODULE, RTLD_NOW | RTLD_LOCAL);
    if (!module) {
      const char* e = dlerror();
      why = std::string("the encoder module " RVS_VIDEO_ENCODER_MODULE " does not load (") + (e ? e : "?") +
            "; rebuild rvs)";
      return;
    }
    open = reinterpret_cast<OpenFn>(dlsym(module, "rvs_open_video_encoder"));
    if (!open) why = "the encoder module " RVS_VIDEO_ENCODER_MODULE " has no entry point rvs_open_video_encoder";
  });
  *error = why;
  return open;
}

}  // namespace

std::unique_ptr<VideoEncoder> open_video_encoder(const std::string& path, double fps, cv::Size size) {
  std::string error;
  const OpenFn open = load_module(&error);
  if (!open) throw std::runtime_error("cannot write the video '" + path + "': " + error);
  std::unique_ptr<VideoEncoder> encoder(open(path.c_str(), fps, size.width, size.height));
  if (!encoder)
    throw std::runtime_error("cannot write the video '" + path +
                             "': OpenCV's FFmpeg backend did not open an H.264 (avc1) writer there "
                             "(is the folder writable? Debian: libopencv-videoio-dev, ffmpeg)");
  return encoder;
}

}  // namespace rvs::engine
