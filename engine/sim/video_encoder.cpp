// Loading the encoder module (see video_encoder.hpp).
#include "engine/sim/video_encoder.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

namespace rvs::engine {
namespace {

using OpenFn = VideoEncoder* (*)(const char*, double, int, int);

// Where the module may be: $RVS_VIDEO_ENCODER_MODULE, beside the executable (a copied or installed
// rvs with the module next to it), then where the build put it.
std::vector<std::string> module_candidates() {
  std::vector<std::string> paths;
  if (const char* env = std::getenv("RVS_VIDEO_ENCODER_MODULE"); env && *env) paths.emplace_back(env);
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::filesystem::path built(RVS_VIDEO_ENCODER_MODULE);
  if (!ec) paths.push_back((exe.parent_path() / built.filename()).string());
  paths.push_back(built.string());
  return paths;
}

// Loaded once and never unloaded: encoders and the codec threads FFmpeg starts outlive any one
// video, and unloading a module that started threads is unsafe.
OpenFn load_module(std::string* error) {
  static std::once_flag once;
  static OpenFn open = nullptr;
  static std::string why;
  std::call_once(once, [] {
    std::string tried;
    for (const std::string& path : module_candidates()) {
      void* module = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (!module) {
        const char* e = dlerror();
        tried += (tried.empty() ? "" : "; ") + path + ": " + (e ? e : "?");
        continue;
      }
      open = reinterpret_cast<OpenFn>(dlsym(module, "rvs_open_video_encoder"));
      if (!open) why = "the encoder module " + path + " has no entry point rvs_open_video_encoder";
      return;
    }
    why = "the encoder module does not load (" + tried +
          "); rebuild rvs, or set RVS_VIDEO_ENCODER_MODULE to librvs_video_encoder.so";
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
