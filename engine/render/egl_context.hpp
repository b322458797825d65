// Headless EGL: a desktop OpenGL 3.3 core context with no window, no surface and no X server, on
// the EGL device platform (a GPU driver) or Mesa's surfaceless platform (llvmpipe on CPUs).
#pragma once

#include <stdexcept>
#include <string>

namespace rvs::engine {

/// The renderer could not be set up or could not draw (no EGL platform, no context, an incomplete
/// framebuffer, a GL error). The message says what was tried and why it failed.
class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Which EGL platform to render on.
enum class RenderPlatform {
  kAuto,         ///< the device platform when a GPU driver works, else surfaceless
  kSurfaceless,  ///< EGL_MESA_platform_surfaceless (Mesa; llvmpipe without a GPU)
  kDevice,       ///< EGL_EXT_platform_device on a device with a real (DRM or NVIDIA) driver
};

/// Owns one EGL display connection and one GL context. Not copyable. The context may be used by
/// one thread at a time; make_current() moves it to the calling thread.
class EglContext {
 public:
  /// Throws RenderError naming every platform tried and why each failed.
  explicit EglContext(RenderPlatform platform);
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  /// Makes the context current on this thread (a no-op when it already is).
  void make_current();
  /// Detaches the context from this thread (if it is current here) so that another thread may
  /// take it.
  void release();
  /// E.g. "EGL surfaceless (llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5 (Core Profile) Mesa 22.3.6)".
  const std::string& description() const { return description_; }

 private:
  void* display_ = nullptr;  // EGLDisplay
  void* context_ = nullptr;  // EGLContext
  std::string description_;
};

}  // namespace rvs::engine
