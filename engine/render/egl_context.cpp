// EGL platform selection and context creation for the headless renderer (see egl_context.hpp).
#include "engine/render/egl_context.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include <cstdlib>
#include <cstring>
#include <sstream>
#include <vector>

namespace rvs::engine {
namespace {

// A space-separated EGL extension string contains `name` as a whole word.
bool has_extension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n) {
    const bool starts = p == list || p[-1] == ' ';
    const bool ends = p[n] == '\0' || p[n] == ' ';
    if (starts && ends) return true;
  }
  return false;
}

std::string egl_error_name(EGLint code) {
  switch (code) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    case EGL_BAD_SURFACE: return "EGL_BAD_SURFACE";
    default: {
      std::ostringstream s;
      s << "EGL error 0x" << std::hex << code;
      return s.str();
    }
  }
}

// Why the last EGL call failed, for messages: "eglInitialize failed (EGL_NOT_INITIALIZED)".
std::string egl_failure(const char* call) { return std::string(call) + " failed (" + egl_error_name(eglGetError()) + ")"; }

struct Created {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
};

// Initialises `display` and makes a GL 3.3 core context current on it without a surface. Returns
// an empty string on success, else why it failed. A display is never terminated: EGL displays are
// per process and shared by every renderer on the same platform, and eglTerminate would pull the
// rug from under the others (EGL_KHR_display_reference is not everywhere).
std::string create_context(EGLDisplay display, Created* out) {
  if (display == EGL_NO_DISPLAY) return egl_failure("eglGetPlatformDisplay");
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor)) return egl_failure("eglInitialize");
  const char* extensions = eglQueryString(display, EGL_EXTENSIONS);
  if (!has_extension(extensions, "EGL_KHR_surfaceless_context"))
    return "display lacks EGL_KHR_surfaceless_context (needed to render without a surface)";
  // Desktop GL rather than GLES: the renderer then needs no GLES fallback paths, and GL 3.3 core is
  // what llvmpipe and every GPU driver offer through EGL.
  if (!eglBindAPI(EGL_OPENGL_API)) return egl_failure("eglBindAPI(EGL_OPENGL_API)");
  EGLConfig config = EGL_NO_CONFIG_KHR;
  if (!has_extension(extensions, "EGL_KHR_no_config_context")) {
    const EGLint wanted[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, EGL_DONT_CARE, EGL_NONE};
    EGLint count = 0;
    if (!eglChooseConfig(display, wanted, &config, 1, &count)) return egl_failure("eglChooseConfig");
    if (count == 0) return "no EGL config renders desktop OpenGL";
  }
  const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                               EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                               EGL_NONE};
  EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, attributes);
  if (context == EGL_NO_CONTEXT) return egl_failure("eglCreateContext(OpenGL 3.3 core)");
  if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
    const std::string why = egl_failure("eglMakeCurrent");
    eglDestroyContext(display, context);
    return why;
  }
  out->display = display;
  out->context = context;
  return {};
}

// llvmpipe rasterises on worker threads of its own, one per core, unless LP_NUM_THREADS says
// otherwise; it reads the variable when the display is initialised. rvs already renders on a
// thread of its own beside the game loop (engine/sensors/rgbd_camera.hpp), so the workers would
// only add threads that contend for the same cores and the hand-offs between them: with 0 the
// camera thread rasterises its frames itself. The user's own setting wins. The image is the same.
void rasterise_on_the_rendering_thread() { setenv("LP_NUM_THREADS", "0", /*overwrite=*/0); }

std::string try_surfaceless(const char* client_extensions, Created* out) {
  if (!has_extension(client_extensions, "EGL_MESA_platform_surfaceless"))
    return "EGL_MESA_platform_surfaceless is not offered by this EGL";
  rasterise_on_the_rendering_thread();
  return create_context(eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr), out);
}

// Tries every EGL device with a real driver. Mesa also lists a software device (llvmpipe); it is
// skipped because it would only duplicate the surfaceless platform under a misleading name.
std::string try_device(const char* client_extensions, Created* out, std::string* device_name) {
  if (!has_extension(client_extensions, "EGL_EXT_platform_device"))
    return "EGL_EXT_platform_device is not offered by this EGL";
  auto query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  auto query_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(eglGetProcAddress("eglQueryDeviceStringEXT"));
  if (query_devices == nullptr || query_string == nullptr)
    return "eglQueryDevicesEXT/eglQueryDeviceStringEXT are missing (EGL_EXT_device_enumeration)";
  EGLint count = 0;
  if (!query_devices(0, nullptr, &count)) return egl_failure("eglQueryDevicesEXT");
  std::vector<EGLDeviceEXT> devices(static_cast<std::size_t>(count));
  if (count > 0 && !query_devices(count, devices.data(), &count)) return egl_failure("eglQueryDevicesEXT");
  std::ostringstream why;
  why << count << " device(s), none usable:";
  for (EGLint i = 0; i < count; ++i) {
    const char* extensions = query_string(devices[i], EGL_EXTENSIONS);
    const char* drm_file = has_extension(extensions, "EGL_EXT_device_drm") ? query_string(devices[i], EGL_DRM_DEVICE_FILE_EXT) : nullptr;
    const std::string name = drm_file ? drm_file : "device " + std::to_string(i);
    if (has_extension(extensions, "EGL_MESA_device_software")) {
      why << " " << name << " is Mesa's software device (skipped: that is the surfaceless platform);";
      continue;
    }
    if (drm_file == nullptr && !has_extension(extensions, "EGL_NV_device_cuda")) {
      why << " " << name << " has no DRM or CUDA driver (skipped);";
      continue;
    }
    const std::string failed = create_context(eglGetPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr), out);
    if (failed.empty()) {
      *device_name = name;
      return {};
    }
    why << " " << name << ": " << failed << ";";
  }
  std::string text = why.str();
  text.pop_back();
  return text;
}

std::string gl_string(GLenum name) {
  const auto* s = reinterpret_cast<const char*>(glGetString(name));
  return s ? s : "?";
}

}  // namespace

EglContext::EglContext(RenderPlatform platform) {
  // Client extensions (EGL 1.5 or EGL_EXT_client_extensions) say which platforms exist at all.
  const char* client_extensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (client_extensions == nullptr)
    throw RenderError("EGL: no client extensions (eglQueryString(EGL_NO_DISPLAY) failed: " +
                      egl_error_name(eglGetError()) + "); is libEGL with Mesa (libegl-mesa0, libgl1-mesa-dri) installed?");
  Created created;
  std::string name;
  std::vector<std::string> failures;
  if (platform == RenderPlatform::kAuto || platform == RenderPlatform::kDevice) {
    std::string device_name;
    const std::string why = try_device(client_extensions, &created, &device_name);
    if (why.empty()) name = "EGL device " + device_name;
    else failures.push_back("EGL device platform (EGL_EXT_platform_device): " + why);
  }
  if (name.empty() && (platform == RenderPlatform::kAuto || platform == RenderPlatform::kSurfaceless)) {
    const std::string why = try_surfaceless(client_extensions, &created);
    if (why.empty()) name = "EGL surfaceless";
    else failures.push_back("EGL surfaceless platform (EGL_MESA_platform_surfaceless): " + why);
  }
  if (name.empty()) {
    std::string message = "no EGL platform could make an OpenGL 3.3 core context:";
    for (const auto& f : failures) message += "\n  " + f;
    message += "\n(on a CPU machine install Mesa's EGL: libegl-mesa0 and libgl1-mesa-dri; on a GPU machine its driver's EGL)";
    throw RenderError(message);
  }
  display_ = created.display;
  context_ = created.context;
  description_ = name + " (" + gl_string(GL_RENDERER) + ", OpenGL " + gl_string(GL_VERSION) + ")";
}

EglContext::~EglContext() {
  release();
  eglDestroyContext(display_, context_);
}

void EglContext::make_current() {
  if (eglGetCurrentContext() == context_) return;
  if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
    throw RenderError("EGL: " + egl_failure("eglMakeCurrent") + " (is the context current on another thread?)");
}

void EglContext::release() {
  if (eglGetCurrentContext() == context_) eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

}  // namespace rvs::engine
