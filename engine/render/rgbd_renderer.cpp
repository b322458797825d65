// The headless RGB-D renderer (see rgbd_renderer.hpp).
//
// Depth: the fragment shader writes the view-space z (1 / gl_FragCoord.w, exact at the pixel
// centre) into an R32F colour attachment, already gated to [min_range, max_range]. That gives
// metric depth to float precision with no CPU pass over the image to linearise a non-linear depth
// buffer and gate it, and the same scheme would work unchanged on GLES 3 (which cannot read depth
// buffers back). The 24-bit depth buffer is only used for visibility.
#include "engine/render/rgbd_renderer.hpp"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "engine/render/pinhole_projection.hpp"
#include "engine/render/render_mesh.hpp"

namespace rvs::engine {
namespace {

const char* const kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_clip_from_model;
uniform mat4 u_camera_from_model;
uniform mat4 u_world_from_model;
uniform vec3 u_colour;
uniform vec3 u_camera_sun;  // unit vector towards the sun, camera frame
uniform vec3 u_light;       // ambient, headlight, sun weights; all 0 = unlit
out vec3 v_colour;
out vec2 v_world_xy;
void main() {
  vec4 p = vec4(a_position, 1.0);
  gl_Position = u_clip_from_model * p;
  v_world_xy = (u_world_from_model * p).xy;
  if (u_light == vec3(0.0)) {
    v_colour = u_colour;
  } else {
    // Per-vertex (Gouraud) lighting keeps the fragment shader, which runs 400k times, minimal.
    vec3 n = normalize(mat3(u_camera_from_model) * a_normal);
    vec3 to_camera = normalize(-(u_camera_from_model * p).xyz);
    float k = u_light.x + u_light.y * max(dot(n, to_camera), 0.0) + u_light.z * max(dot(n, u_camera_sun), 0.0);
    v_colour = u_colour * min(k, 1.0);
  }
}
)";

const char* const kFragmentShader = R"(#version 330 core
in vec3 v_colour;
in vec2 v_world_xy;
uniform bool u_checker;
uniform vec3 u_checker_colour;
uniform float u_checker_size;
uniform vec2 u_range;  // min, max depth (m)
layout(location = 0) out vec4 o_colour;
layout(location = 1) out float o_depth;
void main() {
  vec3 c = v_colour;
  if (u_checker) {
    vec2 cell = floor(v_world_xy / u_checker_size);
    if (mod(cell.x + cell.y, 2.0) != 0.0) c = u_checker_colour;
  }
  o_colour = vec4(c, 1.0);
  float z = 1.0 / gl_FragCoord.w;
  o_depth = (z >= u_range.x && z <= u_range.y) ? z : 0.0;
}
)";

// World direction towards the sun: high, from the south-west (NED, z up is negative).
const Eigen::Vector3d kWorldSun = Eigen::Vector3d(-0.3, -0.2, -1.0).normalized();

std::string gl_error_text(GLenum e) {
  switch (e) {
    case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION: return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
    default: return "GL error " + std::to_string(e);
  }
}

void check_gl(const char* what) {
  const GLenum e = glGetError();
  if (e != GL_NO_ERROR) throw RenderError(std::string("OpenGL error while ") + what + ": " + gl_error_text(e));
}

GLuint compile(GLenum stage, const char* source) {
  const GLuint shader = glCreateShader(stage);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    std::array<char, 2048> log{};
    glGetShaderInfoLog(shader, static_cast<GLsizei>(log.size()), nullptr, log.data());
    throw RenderError(std::string("renderer shader does not compile: ") + log.data());
  }
  return shader;
}

GLuint link_program() {
  const GLuint vs = compile(GL_VERTEX_SHADER, kVertexShader);
  const GLuint fs = compile(GL_FRAGMENT_SHADER, kFragmentShader);
  const GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = GL_FALSE;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    std::array<char, 2048> log{};
    glGetProgramInfoLog(program, static_cast<GLsizei>(log.size()), nullptr, log.data());
    throw RenderError(std::string("renderer shaders do not link: ") + log.data());
  }
  return program;
}

// A quad as two triangles, wound counter-clockwise as seen from the side `facing` points to.
void add_quad(TriangleMesh* part, const std::array<Eigen::Vector3d, 4>& corners, const Eigen::Vector3d& facing) {
  const int base = static_cast<int>(part->vertices.size());
  for (const auto& c : corners) part->vertices.push_back(c);
  const bool ccw = (corners[1] - corners[0]).cross(corners[2] - corners[0]).dot(facing) > 0.0;
  if (ccw) {
    part->triangles.emplace_back(base, base + 1, base + 2);
    part->triangles.emplace_back(base, base + 2, base + 3);
  } else {
    part->triangles.emplace_back(base, base + 2, base + 1);
    part->triangles.emplace_back(base, base + 3, base + 2);
  }
}

// The ground: the square [-1, 1]² of the z = 0 plane, facing up (−z); scaled and moved per frame.
Model ground_model() {
  TriangleMesh part;
  part.name = "ground";
  add_quad(&part, {Eigen::Vector3d(-1, -1, 0), Eigen::Vector3d(1, -1, 0), Eigen::Vector3d(1, 1, 0), Eigen::Vector3d(-1, 1, 0)},
           -Eigen::Vector3d::UnitZ());
  Model model;
  model.name = "ground";
  model.parts.push_back(part);
  return model;
}

struct GpuModel {
  GLuint vao = 0, vertex_buffer = 0, index_buffer = 0;
  std::vector<RenderPart> parts;
  Eigen::Vector3d model_p_centre = Eigen::Vector3d::Zero();  // bounding sphere (m, model frame)
  double radius = 0.0;
};

// The view frustum as four planes through the camera centre (the image's outer pixel edges) plus
// the near and far planes; a bounding sphere entirely outside one of them cannot be seen. Culling
// on the CPU saves llvmpipe the vertex work of balls behind or beside the camera.
class Frustum {
 public:
  Frustum(const CameraIntrinsics& k, double near, double far) : near_(near), far_(far) {
    const double left = (-0.5 - k.cx) / k.fx, right = (k.width - 0.5 - k.cx) / k.fx;
    const double top = (-0.5 - k.cy) / k.fy, bottom = (k.height - 0.5 - k.cy) / k.fy;
    // Inward normals of the side planes, e.g. left: x − left·z ≥ 0.
    sides_[0] = Eigen::Vector3d(1, 0, -left).normalized();
    sides_[1] = Eigen::Vector3d(-1, 0, right).normalized();
    sides_[2] = Eigen::Vector3d(0, 1, -top).normalized();
    sides_[3] = Eigen::Vector3d(0, -1, bottom).normalized();
  }
  bool may_see(const Eigen::Vector3d& camera_p, double radius) const {
    if (camera_p.z() + radius < near_ || camera_p.z() - radius > far_) return false;
    for (const auto& n : sides_)
      if (n.dot(camera_p) < -radius) return false;
    return true;
  }

 private:
  double near_, far_;
  std::array<Eigen::Vector3d, 4> sides_;
};

struct Uniforms {
  GLint clip_from_model, camera_from_model, world_from_model, colour, camera_sun, light;
  GLint checker, checker_colour, checker_size, range;
};

}  // namespace

struct RgbdRenderer::Impl {
  RendererSettings settings;
  EglContext egl;
  GLuint program = 0, framebuffer = 0;
  std::array<GLuint, 3> renderbuffers{};  // colour, depth (R32F), depth test
  Uniforms u{};
  std::vector<GpuModel> models;  // indexed by handle
  GpuModel ground;
  Eigen::Matrix4d clip_from_camera = Eigen::Matrix4d::Identity();
  Frustum frustum;
  cv::Mat rgba;  // colour read-back, before packing to BGR

  Impl(const RendererSettings& s, double near, double far)
      : settings(s), egl(s.platform), clip_from_camera(engine::clip_from_camera(s.intrinsics, near, far)),
        frustum(s.intrinsics, near, far) {}

  void build_framebuffer() {
    const int w = settings.intrinsics.width, h = settings.intrinsics.height;
    glGenFramebuffers(1, &framebuffer);
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
    glGenRenderbuffers(3, renderbuffers.data());
    const GLenum formats[3] = {GL_RGBA8, GL_R32F, GL_DEPTH_COMPONENT24};
    const GLenum attachments[3] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_DEPTH_ATTACHMENT};
    for (int i = 0; i < 3; ++i) {
      glBindRenderbuffer(GL_RENDERBUFFER, renderbuffers[i]);
      glRenderbufferStorage(GL_RENDERBUFFER, formats[i], w, h);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, attachments[i], GL_RENDERBUFFER, renderbuffers[i]);
    }
    const GLenum draw[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    glDrawBuffers(2, draw);
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE)
      throw RenderError("offscreen framebuffer " + std::to_string(w) + "x" + std::to_string(h) +
                        " (RGBA8 + R32F + depth24) is incomplete (glCheckFramebufferStatus " +
                        std::to_string(status) + ")");
    check_gl("building the framebuffer");
  }

  void build_program() {
    program = link_program();
    auto at = [&](const char* name) { return glGetUniformLocation(program, name); };
    u = Uniforms{at("u_clip_from_model"), at("u_camera_from_model"), at("u_world_from_model"), at("u_colour"),
                 at("u_camera_sun"), at("u_light"), at("u_checker"), at("u_checker_colour"), at("u_checker_size"),
                 at("u_range")};
    glUseProgram(program);
    glUniform2f(u.range, static_cast<float>(settings.min_range), static_cast<float>(settings.max_range));
    glUniform1f(u.checker_size, static_cast<float>(settings.checker_size));
    check_gl("building the shaders");
  }

  GpuModel upload(const Model& model) {
    const RenderMesh mesh = build_render_mesh(model);
    GpuModel gpu;
    gpu.parts = mesh.parts;
    const Eigen::AlignedBox3d box = model.bounds();
    gpu.model_p_centre = box.center();
    gpu.radius = 0.5 * box.diagonal().norm();
    glGenVertexArrays(1, &gpu.vao);
    glBindVertexArray(gpu.vao);
    glGenBuffers(1, &gpu.vertex_buffer);
    glBindBuffer(GL_ARRAY_BUFFER, gpu.vertex_buffer);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.vertices.size() * sizeof(RenderVertex)),
                 mesh.vertices.data(), GL_STATIC_DRAW);
    glGenBuffers(1, &gpu.index_buffer);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, gpu.index_buffer);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.indices.size() * sizeof(std::uint32_t)),
                 mesh.indices.data(), GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(RenderVertex),
                          reinterpret_cast<const void*>(offsetof(RenderVertex, position)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(RenderVertex),
                          reinterpret_cast<const void*>(offsetof(RenderVertex, normal)));
    glBindVertexArray(0);
    check_gl(("uploading model '" + model.name + "'").c_str());
    return gpu;
  }

  // Draws one model instance; colour < 0 keeps the parts' own colours, light all 0 = unlit.
  void draw(const GpuModel& m, const Eigen::Affine3d& world_T_model, const Eigen::Isometry3d& camera_T_world,
            const Eigen::Vector3f& colour, const Eigen::Vector3f& light) {
    const Eigen::Affine3d camera_T_model = camera_T_world * world_T_model;
    const Eigen::Matrix4f clip = (clip_from_camera * camera_T_model.matrix()).cast<float>();
    const Eigen::Matrix4f camera = camera_T_model.matrix().cast<float>();
    const Eigen::Matrix4f world = world_T_model.matrix().cast<float>();
    glUniformMatrix4fv(u.clip_from_model, 1, GL_FALSE, clip.data());
    glUniformMatrix4fv(u.camera_from_model, 1, GL_FALSE, camera.data());
    glUniformMatrix4fv(u.world_from_model, 1, GL_FALSE, world.data());
    glUniform3fv(u.light, 1, light.data());
    glBindVertexArray(m.vao);
    for (const RenderPart& part : m.parts) {
      const Eigen::Vector3f& c = colour.minCoeff() < 0.f ? part.colour : colour;
      glUniform3fv(u.colour, 1, c.data());
      glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(part.index_count), GL_UNSIGNED_INT,
                     reinterpret_cast<const void*>(static_cast<std::uintptr_t>(part.first_index) * sizeof(std::uint32_t)));
    }
  }

  void draw_scene(const SceneSnapshot& scene) {
    const RendererSettings& s = settings;
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
    // The backdrop is the clear colour: a sky at infinity, where depth stays 0. (Drawn as a box of
    // walls around the camera it cost llvmpipe ~4 ms a frame, more than everything else together.)
    const Eigen::Vector3f background = scene.backdrop ? s.backdrop_colour : Eigen::Vector3f::Zero();
    const GLfloat clear_colour[4] = {background.x(), background.y(), background.z(), 1.f};
    const GLfloat no_depth[4] = {0.f, 0.f, 0.f, 0.f};
    glClearBufferfv(GL_COLOR, 0, clear_colour);
    glClearBufferfv(GL_COLOR, 1, no_depth);
    glClearBufferfi(GL_DEPTH_STENCIL, 0, 1.f, 0);
    glUseProgram(program);
    const Eigen::Isometry3d camera_T_world = scene.world_T_camera.inverse();
    const Eigen::Vector3f camera_sun = (camera_T_world.linear() * kWorldSun).cast<float>();
    glUniform3fv(u.camera_sun, 1, camera_sun.data());
    // Items before the ground, so that the depth test spares llvmpipe the shading of hidden ground.
    const Eigen::Vector3f lit(Lighting::kAmbient, Lighting::kHeadlight, Lighting::kSun);
    glUniform1i(u.checker, 0);
    for (const SceneItem& item : scene.items) {
      if (!item.visible) continue;
      const GpuModel& m = models[static_cast<std::size_t>(item.model)];
      const Eigen::Isometry3d camera_T_item = camera_T_world * item.world_T_item;
      if (!frustum.may_see(camera_T_item * m.model_p_centre, m.radius)) continue;
      draw(m, Eigen::Affine3d(item.world_T_item.matrix()), camera_T_world, item.colour, lit);
    }
    if (scene.ground) {
      const Eigen::Vector3d eye = scene.world_T_camera.translation();
      const Eigen::Affine3d world_T_ground =
          Eigen::Translation3d(eye.x(), eye.y(), 0.0) * Eigen::Scaling(s.ground_extent, s.ground_extent, 1.0);
      glUniform1i(u.checker, 1);
      glUniform3fv(u.checker_colour, 1, s.ground_colour_b.data());
      draw(ground, world_T_ground, camera_T_world, s.ground_colour_a, Eigen::Vector3f::Zero());
    }
  }

  void read_attachment(GLenum attachment, GLenum format, GLenum type, int cv_type, cv::Mat* out) {
    const int w = settings.intrinsics.width, h = settings.intrinsics.height;
    out->create(h, w, cv_type);
    const std::size_t elem = out->elemSize();
    if (out->step[0] % elem != 0) *out = cv::Mat(h, w, cv_type);  // a view GL cannot pack into
    glPixelStorei(GL_PACK_ROW_LENGTH, static_cast<GLint>(out->step[0] / elem));
    glReadBuffer(attachment);
    glReadPixels(0, 0, w, h, format, type, out->data);
  }
};

RgbdRenderer::RgbdRenderer(const RendererSettings& settings) {
  const CameraIntrinsics& k = settings.intrinsics;
  if (!k.valid())
    throw RenderError("renderer: camera intrinsics are not valid (" + std::to_string(k.width) + "x" +
                      std::to_string(k.height) + " px, fx " + std::to_string(k.fx) + ", fy " + std::to_string(k.fy) +
                      "); need a positive size and focal lengths");
  if (!(settings.min_range > 0.0 && settings.min_range < settings.max_range))
    throw RenderError("renderer: depth range [" + std::to_string(settings.min_range) + ", " +
                      std::to_string(settings.max_range) + "] m must satisfy 0 < min_range < max_range");
  if (!(settings.checker_size > 0.0 && settings.ground_extent > settings.max_range))
    throw RenderError("renderer: checker_size (" + std::to_string(settings.checker_size) + " m) must be > 0 and " +
                      "ground_extent (" + std::to_string(settings.ground_extent) + " m) beyond max_range");
  // Near plane well inside min_range so that a surface closer than min_range still hides what is
  // behind it (it shows in colour, with depth 0); far plane beyond the ground's corners.
  const double near = std::min(0.05, 0.5 * settings.min_range);
  const double far = 2.0 * settings.ground_extent + 10.0;
  impl_ = std::make_unique<Impl>(settings, near, far);
  Impl& r = *impl_;
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
  if (k.width > max_size || k.height > max_size)
    throw RenderError("renderer: image " + std::to_string(k.width) + "x" + std::to_string(k.height) +
                      " exceeds the driver's largest framebuffer (" + std::to_string(max_size) + " px)");
  r.build_framebuffer();
  r.build_program();
  r.ground = r.upload(ground_model());
  glViewport(0, 0, k.width, k.height);
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glFrontFace(GL_CW);  // the image is upside down to GL (see pinhole_projection.hpp)
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  check_gl("setting up the renderer");
  // One frame now: llvmpipe compiles its shader variants at the first draw (≈ 90 ms), which would
  // otherwise stall the game loop's first camera frame.
  SceneSnapshot warm_up;  // level, looking north: the ground's far edge exercises partial tiles too
  warm_up.world_T_camera.linear() << 0, 0, 1, 1, 0, 0, 0, 1, 0;
  warm_up.world_T_camera.translation() = Eigen::Vector3d(0.0, 0.0, -1.5);
  cv::Mat bgr, depth;
  render(warm_up, &bgr, &depth);
  // Free the context so that the first render may come from any thread.
  r.egl.release();
}

RgbdRenderer::~RgbdRenderer() = default;

int RgbdRenderer::add_model(const Model& model) {
  impl_->egl.make_current();
  impl_->models.push_back(impl_->upload(model));
  return static_cast<int>(impl_->models.size()) - 1;
}

void RgbdRenderer::render(const SceneSnapshot& scene, cv::Mat* bgr, cv::Mat* depth) {
  render_rgba(scene, bgr ? &impl_->rgba : nullptr, depth);
  if (bgr) rgba_to_bgr(impl_->rgba, bgr);
}

void RgbdRenderer::render_rgba(const SceneSnapshot& scene, cv::Mat* rgba, cv::Mat* depth) {
  Impl& r = *impl_;
  for (const SceneItem& item : scene.items)
    if (item.visible && (item.model < 0 || item.model >= static_cast<int>(r.models.size())))
      throw RenderError("renderer: scene item with unknown model handle " + std::to_string(item.model));
  r.egl.make_current();
  r.draw_scene(scene);
  // Rows are already top-down (see pinhole_projection.hpp). Colour comes back as RGBA, the
  // attachment's own layout, which Mesa copies with memcpy; OpenCV's SIMD shuffle then packs it to
  // BGR (rgba_to_bgr), which is faster than glReadPixels(GL_BGR), whose per-pixel format
  // conversion runs inside Mesa.
  if (rgba) r.read_attachment(GL_COLOR_ATTACHMENT0, GL_RGBA, GL_UNSIGNED_BYTE, CV_8UC4, rgba);
  if (depth) r.read_attachment(GL_COLOR_ATTACHMENT1, GL_RED, GL_FLOAT, CV_32F, depth);
  check_gl("rendering a frame");
}

void RgbdRenderer::rgba_to_bgr(const cv::Mat& rgba, cv::Mat* bgr) { cv::cvtColor(rgba, *bgr, cv::COLOR_RGBA2BGR); }

void RgbdRenderer::release_context() { impl_->egl.release(); }

std::string RgbdRenderer::platform_description() const { return impl_->egl.description(); }

const RendererSettings& RgbdRenderer::settings() const { return impl_->settings; }

}  // namespace rvs::engine
