// The headless RGB-D renderer: draws a SceneSnapshot (models with per-part colours, a ground and a
// backdrop) through EGL into an offscreen framebuffer and reads back a BGR image and metric depth,
// both registered to the same pinhole intrinsics, as the D455 delivers them.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "engine/geometry/triangle_mesh.hpp"
#include "engine/render/egl_context.hpp"
#include "engine/render/scene_snapshot.hpp"
#include "interface/rgbd_frame.hpp"

namespace rvs::engine {

/// What to render and how the scene looks. Scene colours are linear RGB, muted greys and a pale
/// blue, far from the tennis ball's yellow-green (0.78, 0.88, 0.18) that a ball detector looks for.
/// Colours reach the image as they are (× 255, no sRGB encoding): an unlit ground square or a
/// surface facing the camera shows exactly its colour.
struct RendererSettings {
  CameraIntrinsics intrinsics;               ///< image size and pinhole (OpenCV convention)
  double min_range = 0.33, max_range = 6.0;  ///< m along the optical axis; depth outside → 0
  RenderPlatform platform = RenderPlatform::kAuto;
  Eigen::Vector3f ground_colour_a{0.34f, 0.34f, 0.34f};  ///< checker squares
  Eigen::Vector3f ground_colour_b{0.44f, 0.44f, 0.44f};
  double checker_size = 1.0;                              ///< m, the ground's squares
  double ground_extent = 50.0;      ///< m, the ground square's half side, centred under the camera
  Eigen::Vector3f backdrop_colour{0.62f, 0.67f, 0.75f};  ///< a hazy sky wherever no surface is
};

/// Lighting of models (ground and backdrop are unlit): ambient plus a headlight at the camera plus
/// a sun from above, clamped at full colour, so a surface facing the camera shows its own colour.
struct Lighting {
  static constexpr float kAmbient = 0.3f;
  static constexpr float kHeadlight = 0.7f;
  static constexpr float kSun = 0.25f;
};

/// Renders RGB-D frames headless. Not copyable. Use from one thread at a time. The constructor
/// leaves the GL context free, so any one thread may render; to hand the renderer to another
/// thread later, call release_context() on the thread that last used it.
class RgbdRenderer {
 public:
  /// Opens EGL on settings.platform and builds the framebuffer. Throws RenderError naming every
  /// platform tried and why it failed, or what is wrong with the settings.
  explicit RgbdRenderer(const RendererSettings& settings);
  ~RgbdRenderer();
  RgbdRenderer(const RgbdRenderer&) = delete;
  RgbdRenderer& operator=(const RgbdRenderer&) = delete;

  /// Uploads a model once; returns its handle for SceneItem::model. Throws RenderError for a model
  /// without triangles.
  int add_model(const Model& model);

  /// Renders `scene` and reads back bgr (CV_8UC3) and depth (CV_32F, metres along the optical axis;
  /// 0 outside [min_range, max_range] or where there is no surface). Either may be null to skip it.
  /// The Mats' buffers are reused when their size and type are right (no allocation per frame
  /// after the first), so a frame kept across renders must be cloned or given its own Mats.
  /// Throws RenderError for an unknown model handle or a GL error.
  void render(const SceneSnapshot& scene, cv::Mat* bgr, cv::Mat* depth);

  /// As render(), but colour comes back as the colour attachment's own RGBA (CV_8UC4), unpacked,
  /// so that a caller may pack it to BGR later and on another thread (rgba_to_bgr()), off the one
  /// that holds the GL context.
  void render_rgba(const SceneSnapshot& scene, cv::Mat* rgba, cv::Mat* depth);

  /// Packs a render_rgba() image to the BGR image render() gives (the same pixels; bgr's buffer is
  /// reused when its size and type are right).
  static void rgba_to_bgr(const cv::Mat& rgba, cv::Mat* bgr);

  /// Detaches the GL context from the calling thread (a GL context is current on one thread at a
  /// time), so that another thread may render next. A no-op where it is not current.
  void release_context();

  /// Which platform and driver draw, e.g. "EGL surfaceless (llvmpipe (LLVM 15.0.6, 256 bits),
  /// OpenGL 4.5 (Core Profile) Mesa 22.3.6)".
  std::string platform_description() const;

  const RendererSettings& settings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rvs::engine
