// The operator window (see view_window.hpp).
//
// Why the 3D view is rendered offscreen and uploaded as a texture: the scene is drawn by the same
// EGL renderer as the onboard camera and the episode video (ChaseView), so the operator sees exactly
// the meshes, colours and lighting the camera sees, and no second renderer has to be kept in step.
// The window's GLX context only shows images and ImGui. The EGL context lives on this thread too,
// and GLVND lets a thread have one current context at a time, so each frame makes the window's
// context current only around the upload and the ImGui draw, and the renderer's only around the
// render.
#include "view_window.hpp"

#define GLFW_INCLUDE_NONE
#include <GL/gl.h>
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_stdlib.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stb_image_write.h>
#include <vector>

#include "engine/assets/asset_manifest.hpp"
#include "engine/sim/episode_video.hpp"
#include "live_plot.hpp"
#include "operator_session.hpp"

namespace rvs::view {
namespace {

using Clock = std::chrono::steady_clock;

constexpr int kSceneWidth = 760, kSceneHeight = 500;  // px, the 3D view
constexpr double kSceneHfovDeg = 70.0;
constexpr int kOnboardShownWidth = 490;               // px, the onboard image as shown
constexpr int kPlotEveryTicks = 10;                   // 100 Hz, as the telemetry
constexpr int kPushChunkTicks = 100;                  // a held key pushes in 0.1 s pushes
constexpr double kThrowRadius = 3.0;                  // m: clicks throw from this far from the drone
constexpr double kMaxFrameSim = 0.05;                 // s of simulated time per frame at most

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read scenario '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// ---- the non-interactive driver (--actions) ------------------------------------------------------

struct DriverAction {
  std::int64_t tick = 0;
  bool click = false;        // else a key held
  double x = 0.5, y = 0.5;   // click: fractions of the 3D view
  double speed = -1.0;       // click: the throw speed (m/s); < 0: the slider's
  int body_x = 0, body_y = 0;  // key: the push direction (forward, right)
  std::int64_t hold_ticks = 0;
};

void key_direction(const std::string& key, int* body_x, int* body_y) {
  if (key == "w" || key == "up") *body_x = 1;
  else if (key == "s" || key == "down") *body_x = -1;
  else if (key == "d" || key == "right") *body_y = 1;
  else if (key == "a" || key == "left") *body_y = -1;
  else throw std::invalid_argument("key \"" + key + "\": expected w, a, s, d, up, down, left or right");
}

std::vector<DriverAction> load_driver(const std::string& path) {
  std::vector<DriverAction> out;
  if (path.empty()) return out;
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("--actions " + path + ": cannot read the file");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_array()) throw std::invalid_argument("--actions " + path + ": expected a JSON list of actions");
  for (std::size_t i = 0; i < j.size(); ++i) {
    const auto& a = j[i];
    const std::string where = "--actions " + path + ": action " + std::to_string(i + 1) + ": ";
    if (!a.is_object() || !a.contains("t") || !a["t"].is_number() || a["t"].get<double>() < 0.0) {
      throw std::invalid_argument(where + "needs \"t\": the simulated time (s, >= 0)");
    }
    DriverAction d;
    d.tick = std::llround(a["t"].get<double>() * 1000.0);
    if (a.contains("click")) {
      const auto& c = a["click"];
      if (!c.is_array() || c.size() != 2 || !c[0].is_number() || !c[1].is_number() || c[0] < 0 || c[0] > 1 || c[1] < 0 ||
          c[1] > 1) {
        throw std::invalid_argument(where + "\"click\" must be [x, y], fractions (0 … 1) of the 3D view");
      }
      d.click = true;
      d.x = c[0].get<double>();
      d.y = c[1].get<double>();
      if (a.contains("speed")) {
        if (!a["speed"].is_number() || !(a["speed"].get<double>() > 0.0)) throw std::invalid_argument(where + "\"speed\" must be positive (m/s)");
        d.speed = a["speed"].get<double>();
      }
    } else if (a.contains("key")) {
      if (!a["key"].is_string()) throw std::invalid_argument(where + "\"key\" must be a string such as \"right\"");
      try {
        key_direction(a["key"].get<std::string>(), &d.body_x, &d.body_y);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(where + e.what());
      }
      const double hold = a.contains("hold") && a["hold"].is_number() ? a["hold"].get<double>() : 0.0;
      if (!(hold > 0.0)) throw std::invalid_argument(where + "\"hold\" must be how long the key is held (s, > 0)");
      d.hold_ticks = std::llround(hold * 1000.0);
    } else {
      throw std::invalid_argument(where + "expected \"click\": [x, y] or \"key\": \"…\" with \"hold\"");
    }
    out.push_back(d);
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.tick < b.tick; });
  return out;
}

// ---- GL helpers (the window's context) -------------------------------------------------------------

// A texture showing a BGR image; re-allocated only when the size changes.
class Texture {
 public:
  ~Texture() {
    if (id_) glDeleteTextures(1, &id_);
  }
  void upload(const cv::Mat& bgr) {
    if (!id_) glGenTextures(1, &id_);
    glBindTexture(GL_TEXTURE_2D, id_);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, static_cast<GLint>(bgr.step / bgr.elemSize()));
    if (bgr.cols != width_ || bgr.rows != height_) {
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, bgr.cols, bgr.rows, 0, GL_BGR, GL_UNSIGNED_BYTE, bgr.data);
      width_ = bgr.cols;
      height_ = bgr.rows;
    } else {
      glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, bgr.cols, bgr.rows, GL_BGR, GL_UNSIGNED_BYTE, bgr.data);
    }
    glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
  }
  ImTextureID id() const { return reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(id_)); }

 private:
  GLuint id_ = 0;
  int width_ = 0, height_ = 0;
};

// The window's framebuffer as a PNG (bottom-up in GL: written from the last row up). Debian's
// libstb, which Dear ImGui already links, writes it: OpenCV's imgcodecs would load its long list
// of codec libraries into every rvs process, run or check, for this one file.
void write_screenshot(GLFWwindow* window, const std::string& path) {
  int w = 0, h = 0;
  glfwGetFramebufferSize(window, &w, &h);
  std::vector<unsigned char> rgb(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, rgb.data());
  const int stride = 3 * w;
  const unsigned char* last_row = rgb.data() + static_cast<std::ptrdiff_t>(h - 1) * stride;
  if (w <= 0 || h <= 0 || !stbi_write_png(path.c_str(), w, h, 3, last_row, -stride))
    throw std::runtime_error("cannot write the screenshot '" + path + "'");
}

std::string glfw_error;
extern "C" void on_glfw_error(int, const char* description) { glfw_error = description ? description : "?"; }

// ---- the orbit camera -----------------------------------------------------------------------------

// Around a pivot (the drone), NED: yaw about the down axis, pitch above the horizon.
struct OrbitCamera {
  double yaw = 160.0 * M_PI / 180.0;  // behind the drone (it faces +x), a little to its right
  double pitch = 18.0 * M_PI / 180.0;
  double distance = 4.5;              // m

  Eigen::Isometry3d world_T_camera(const Eigen::Vector3d& pivot) const {
    const Eigen::Vector3d offset(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), -std::sin(pitch));
    return engine::look_at(pivot + distance * offset, pivot);
  }
  void orbit(double dx_px, double dy_px) {
    yaw -= 0.008 * dx_px;
    pitch = std::clamp(pitch + 0.008 * dy_px, -0.15, 1.45);
  }
  void zoom(double wheel) { distance = std::clamp(distance * std::pow(0.9, wheel), 1.0, 25.0); }
};

// ---- the window -------------------------------------------------------------------------------------

class ViewWindow {
 public:
  explicit ViewWindow(const ViewOptions& options)
      : options_(options), driver_(load_driver(options.actions_path)), speed_(std::clamp(options.speed, 0.1, 1.0)),
        throw_speed_(options.throw_speed), save_path_(options.save_scenario_path.empty() ? options.out_dir + "/session.lua"
                                                                                          : options.save_scenario_path) {
    path_ = options.file;
    text_ = read_text(path_);
    start_session();  // a bad script fails here, before any window
    open_window();
  }

  ~ViewWindow() {
    run_.reset();  // the camera's threads end before the contexts go
    scene_tex_.reset();
    onboard_tex_.reset();
    if (window_) {
      ImGui_ImplOpenGL3_Shutdown();
      ImGui_ImplGlfw_Shutdown();
      ImGui::DestroyContext();
      glfwDestroyWindow(window_);
    }
    glfwTerminate();
  }

  ViewResult run() {
    const auto open = Clock::now();
    auto last = open;
    while (!glfwWindowShouldClose(window_) && !(options_.stop && options_.stop->load())) {
      glfwPollEvents();
      const auto now = Clock::now();
      const double wall_dt = std::chrono::duration<double>(now - last).count();
      last = now;
      advance(wall_dt);
      if (run_->done() && !finished_) finish_session();
      const bool last_frame = should_exit();
      draw_frame(last_frame);
      ++frames_;
      if (last_frame) break;
    }
    if (!finished_) {
      run_->stop();
      finish_session();
    }
    if (!options_.save_scenario_path.empty()) save_scenario(options_.save_scenario_path);
    ViewResult result;
    result.summary = summary_;
    result.script = std::move(script_);
    result.frames = frames_;
    result.wall_s = std::chrono::duration<double>(Clock::now() - open).count();
    return result;
  }

 private:
  // ---- sessions ----

  // A fresh run of the script text (reset), recording nothing yet.
  void start_session() {
    run_.reset();
    script_ = engine::ScenarioScriptLua::load_string(text_, path_);
    operator_ = std::make_unique<OperatorScript>(script_.get());
    engine::RunOptions ro;
    ro.out_dir = options_.out_dir;
    ro.script = operator_.get();
    run_ = std::make_unique<engine::LiveRun>(script_->spec(), ro);
    run_->keep_onboard_frames();
    finished_ = false;
    debt_s_ = 0.0;
    step_request_ = 0;
    push_until_ = 0;
    driver_next_ = 0;
    driver_hold_until_.fill(-1);
    error_plot_.clear();
    clearance_plot_.clear();
  }

  void finish_session() {
    summary_ = run_->finish();
    finished_ = true;
    paused_ = true;
    std::ostringstream s;
    s << "run " << (summary_.passed ? "PASSED" : (summary_.error.empty() && summary_.complete ? "FAILED" : "ERROR"))
      << ": " << summary_.collisions.size() << " collision" << (summary_.collisions.size() == 1 ? "" : "s")
      << ", min clearance " << std::fixed << std::setprecision(3) << summary_.min_clearance_m << " m; "
      << summary_.summary_path;
    message_ = s.str();
  }

  // Reset (same text) or reload (the file again); a broken file keeps the running session.
  void restart(bool reload) {
    try {
      if (reload) {
        const std::string text = read_text(path_);
        engine::ScenarioScriptLua::load_string(text, path_);  // check before dropping the session
        text_ = text;
      }
      start_session();
      message_ = reload ? "reloaded " + path_ : "reset";
    } catch (const std::exception& e) {
      message_ = std::string("not reloaded: ") + e.what();
    }
  }

  void save_scenario(const std::string& path) {
    std::ofstream out(path);
    if (!out) throw std::runtime_error("cannot write the scenario '" + path + "'");
    out << session_scenario(text_, path_, operator_->recorded());
    message_ = "saved " + path + " (" + std::to_string(operator_->recorded().size()) + " actions)";
  }

  bool should_exit() const {
    if (options_.exit_after < 0.0) return false;
    return run_->done() || run_->time() + 1e-9 >= options_.exit_after;
  }

  // ---- the window ----

  void open_window() {
    glfwSetErrorCallback(on_glfw_error);
    if (!glfwInit()) {
      throw NoDisplayError("rvs view needs a display and found none (" + glfw_error +
                           "). Without a screen run it under a virtual X server: xvfb-run -a -s \"-screen 0 1280x800x24\" "
                           "rvs view …; or record the episode headless with `rvs run --video`.");
    }
    // The 3D view's renderer first: it must not find the window's context current (see the top).
    const engine::Model ball = engine::load_asset(std::string(RVS_SOURCE_DIR) + "/assets/ball/manifest.json").model;
    chase_ = std::make_unique<engine::ChaseView>(kSceneWidth, kSceneHeight, kSceneHfovDeg, run_->drone_model(), ball);
    chase_->release_context();
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    window_ = glfwCreateWindow(options_.width, options_.height, ("rvs view — " + path_).c_str(), nullptr, nullptr);
    if (!window_) {
      throw NoDisplayError("rvs view could not open an OpenGL 3.3 window (" + glfw_error +
                           "). Without a screen: xvfb-run -a -s \"-screen 0 1280x800x24\" rvs view …; or `rvs run --video`.");
    }
    glfwMakeContextCurrent(window_);
    // Frames wait for the monitor where there is one; the simulation's pace is wall time × speed
    // whatever the frame rate (Xvfb has no vertical sync: frames come as fast as llvmpipe draws).
    glfwSwapInterval(1);
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini left in the working directory
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForOpenGL(window_, true);
    ImGui_ImplOpenGL3_Init("#version 330");
    scene_tex_ = std::make_unique<Texture>();
    onboard_tex_ = std::make_unique<Texture>();
  }

  // ---- stepping ----

  // Steps the simulated time this frame owes: wall time × speed (at most kMaxFrameSim, so a slow
  // machine runs slower than real time instead of falling ever further behind), or the requested
  // single steps when paused. Stops at each driver action, push chunk and plot sample.
  void advance(double wall_dt) {
    std::int64_t budget = 0;
    if (!paused_) {
      debt_s_ = std::min(debt_s_ + wall_dt * speed_, kMaxFrameSim);
      budget = static_cast<std::int64_t>(debt_s_ * 1000.0);
      debt_s_ -= budget * 1e-3;
    }
    budget += step_request_;
    step_request_ = 0;
    while (budget > 0 && !run_->done() && !(options_.exit_after >= 0.0 && run_->time() + 1e-9 >= options_.exit_after)) {
      const std::int64_t tick = run_->tick();
      drive(tick);
      std::int64_t k = std::min<std::int64_t>(budget, kPlotEveryTicks - tick % kPlotEveryTicks);
      push_from_keys(tick);
      if (held_x_ || held_y_) k = std::min(k, push_until_ - tick);
      if (driver_next_ < driver_.size()) k = std::min(k, std::max<std::int64_t>(1, driver_[driver_next_].tick - tick));
      for (std::int64_t until : driver_hold_until_)
        if (until > tick) k = std::min(k, until - tick);
      if (options_.exit_after >= 0.0) {
        k = std::min(k, std::max<std::int64_t>(1, std::llround(options_.exit_after * 1000.0) - tick));
      }
      const int stepped = run_->step_ticks(static_cast<int>(std::max<std::int64_t>(1, k)));
      budget -= std::max(stepped, 1);
      if (run_->tick() % kPlotEveryTicks == 0) {
        error_plot_.add(run_->position_error());
        clearance_plot_.add(run_->control().clearance());
      }
    }
  }

  // The driver's actions due at this tick, as the window's own input would make them.
  void drive(std::int64_t tick) {
    while (driver_next_ < driver_.size() && driver_[driver_next_].tick <= tick) {
      const DriverAction& d = driver_[driver_next_++];
      if (d.click) {
        if (d.speed > 0.0) throw_speed_ = d.speed;
        // Seen around the drone where it is now, not as last drawn: the same click at the same
        // tick makes the same throw however fast the frames come.
        throw_from_pixel(d.x * kSceneWidth, d.y * kSceneHeight, run_->control().drone_position());
      } else {
        driver_hold_until_[direction_slot(d.body_x, d.body_y)] = tick + d.hold_ticks;
      }
    }
  }

  static int direction_slot(int body_x, int body_y) { return body_x > 0 ? 0 : body_x < 0 ? 1 : body_y > 0 ? 2 : 3; }

  // Held keys (the keyboard's, or the driver's) push in 0.1 s pushes, one starting as the last ends.
  void push_from_keys(std::int64_t tick) {
    int x = 0, y = 0;
    const bool keyboard = window_ && !ImGui::GetIO().WantCaptureKeyboard;
    auto down = [&](int a, int b) { return keyboard && (glfwGetKey(window_, a) == GLFW_PRESS || glfwGetKey(window_, b) == GLFW_PRESS); };
    x += (down(GLFW_KEY_W, GLFW_KEY_UP) || driver_hold_until_[0] > tick) - (down(GLFW_KEY_S, GLFW_KEY_DOWN) || driver_hold_until_[1] > tick);
    y += (down(GLFW_KEY_D, GLFW_KEY_RIGHT) || driver_hold_until_[2] > tick) - (down(GLFW_KEY_A, GLFW_KEY_LEFT) || driver_hold_until_[3] > tick);
    held_x_ = x;
    held_y_ = y;
    if ((x || y) && tick >= push_until_) {
      // The attitude now (view_state() allocates, but only here, once per 0.1 s push).
      const Eigen::Isometry3d world_T_body = run_->view_state().world_T_body;
      operator_->request_push(horizontal_push(world_T_body, x, y, push_force_), kPushChunkTicks * 1e-3);
      push_until_ = tick + kPushChunkTicks;
    }
  }

  // A click on the 3D view at pixel (u, v) of the image drawn with the orbit camera around `pivot`:
  // a ball from the sphere around the drone, at it.
  void throw_from_pixel(double u, double v, const Eigen::Vector3d& pivot) {
    const CameraIntrinsics& k = chase_->intrinsics();
    const Eigen::Isometry3d T = orbit_.world_T_camera(pivot);
    const Eigen::Vector3d ray = T.linear() * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
    const Eigen::Vector3d from = throw_origin(T.translation(), ray, run_->control().drone_position(), kThrowRadius);
    operator_->request_throw(from, throw_speed_);
  }

  // ---- drawing ----

  void draw_frame(bool last_frame) {
    const engine::VideoState state = run_->view_state();
    pivot_ = state.world_T_body.translation();
    glfwMakeContextCurrent(nullptr);  // one current context per thread: the renderer's now
    chase_->render(state, orbit_.world_T_camera(pivot_), &scene_bgr_);
    chase_->release_context();
    const CameraIntrinsics& onboard = run_->spec().camera.intrinsics();
    onboard_bgr_.create(onboard.height, onboard.width, CV_8UC3);
    onboard_bgr_.setTo(cv::Scalar(24, 24, 24));
    engine::draw_onboard_panel(onboard_bgr_, run_->onboard_image(), run_->onboard_detections(), state);
    glfwMakeContextCurrent(window_);
    scene_tex_->upload(scene_bgr_);
    onboard_tex_->upload(onboard_bgr_);

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    draw_ui(state);
    ImGui::Render();
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    glViewport(0, 0, w, h);
    glClearColor(0.09f, 0.09f, 0.1f, 1.f);
    glClear(GL_COLOR_BUFFER_BIT);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (last_frame && !options_.screenshot_path.empty()) write_screenshot(window_, options_.screenshot_path);
    glfwSwapBuffers(window_);
  }

  void draw_ui(const engine::VideoState& state) {
    const ImGuiIO& io = ImGui::GetIO();
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(io.DisplaySize);
    ImGui::Begin("rvs view", nullptr,
                 ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoBringToFrontOnFocus);
    ImGui::BeginGroup();
    draw_scene_view();
    draw_plots();
    ImGui::EndGroup();
    ImGui::SameLine();
    ImGui::BeginGroup();
    const CameraIntrinsics& onboard = run_->spec().camera.intrinsics();
    ImGui::Image(onboard_tex_->id(), ImVec2(kOnboardShownWidth, kOnboardShownWidth * onboard.height / static_cast<float>(onboard.width)));
    draw_status(state);
    draw_controls();
    ImGui::EndGroup();
    ImGui::End();
  }

  // The 3D view: left click throws, right drag orbits, the wheel zooms.
  void draw_scene_view() {
    const ImVec2 origin = ImGui::GetCursorScreenPos();
    ImGui::Image(scene_tex_->id(), ImVec2(kSceneWidth, kSceneHeight));
    if (!ImGui::IsItemHovered()) return;
    const ImGuiIO& io = ImGui::GetIO();
    if (ImGui::IsMouseClicked(ImGuiMouseButton_Left) && !run_->done()) {
      throw_from_pixel(io.MousePos.x - origin.x, io.MousePos.y - origin.y, pivot_);  // as the operator saw it
    }
    if (ImGui::IsMouseDragging(ImGuiMouseButton_Right)) orbit_.orbit(io.MouseDelta.x, io.MouseDelta.y);
    if (io.MouseWheel != 0.f) orbit_.zoom(io.MouseWheel);
  }

  void draw_plots() {
    char overlay[96];
    const float error_top = axis_top(error_plot_.largest(), 1.f);
    std::snprintf(overlay, sizeof overlay, "position error %.3f m (axis 0 - %g m)", error_plot_.last(), error_top);
    ImGui::PlotLines("##error", error_plot_.values.data(), error_plot_.count, error_plot_.offset(), overlay, 0.f,
                     error_top, ImVec2(kSceneWidth, 110));
    const float clearance_top = axis_top(clearance_plot_.largest(), 3.f);
    std::snprintf(overlay, sizeof overlay, "clearance %.3f m (axis 0 - %g m)", clearance_plot_.last(), clearance_top);
    ImGui::PlotLines("##clearance", clearance_plot_.values.data(), clearance_plot_.count, clearance_plot_.offset(), overlay,
                     0.f, clearance_top, ImVec2(kSceneWidth, 110));
    ImGui::TextDisabled("the last 10 s: true position error, clearance (hull to the nearest ball or target surface)");
  }

  void draw_status(const engine::VideoState& s) {
    ImGui::Text("t %.3f / %.1f s   %s%s", run_->time(), run_->spec().duration, paused_ ? "PAUSED" : "running",
                run_->done() ? " (ended)" : "");
    ImGui::Text("%s", s.controller.c_str());
    ImGui::Text("clearance %.3f m   position error %.3f m", s.clearance, s.position_error);
    ImGui::Text("operator actions recorded: %zu", operator_->recorded().size());
    if (!operator_->last_rejection().empty()) ImGui::TextColored(ImVec4(1, 0.5f, 0.3f, 1), "%s", operator_->last_rejection().c_str());
    if (!run_->error().empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", run_->error().c_str());
    if (!message_.empty()) ImGui::TextWrapped("%s", message_.c_str());
  }

  void draw_controls() {
    ImGui::Separator();
    ImGui::PushItemWidth(kOnboardShownWidth - 130);  // room for the labels
    if (ImGui::Button(paused_ ? "Run" : "Pause")) paused_ = !paused_;
    ImGui::SameLine();
    if (ImGui::Button("Step 1 ms")) step_request_ += 1;
    ImGui::SameLine();
    char label[48];
    std::snprintf(label, sizeof label, "Step %d ms (control)", run_->control_period_ticks());
    if (ImGui::Button(label)) step_request_ += run_->control_period_ticks();
    ImGui::SliderFloat("speed", &speed_, 0.1f, 1.f, "%.2f x");
    ImGui::SliderFloat("throw speed", &throw_speed_, 2.f, 15.f, "%.1f m/s");
    ImGui::SliderFloat("push force", &push_force_, 0.5f, 6.f, "%.1f N");
    ImGui::TextDisabled("left click the 3D view: throw; right drag: orbit; wheel: zoom;\nWASD / arrows: push the drone");
    if (ImGui::Button("Reset")) restart(false);
    ImGui::SameLine();
    if (ImGui::Button("Reload script")) restart(true);
    ImGui::InputText("##save", &save_path_);
    ImGui::SameLine();
    if (ImGui::Button("Save as scenario")) {
      try {
        save_scenario(save_path_);
      } catch (const std::exception& e) {
        message_ = e.what();
      }
    }
    ImGui::PopItemWidth();
  }

  ViewOptions options_;
  std::vector<DriverAction> driver_;
  std::size_t driver_next_ = 0;
  std::array<std::int64_t, 4> driver_hold_until_{};  // per direction slot: the tick the key is let go
  std::string path_, text_;
  std::unique_ptr<engine::ScenarioScriptLua> script_;
  std::unique_ptr<OperatorScript> operator_;
  std::unique_ptr<engine::LiveRun> run_;
  engine::RunSummary summary_;
  bool finished_ = false;
  std::unique_ptr<engine::ChaseView> chase_;
  GLFWwindow* window_ = nullptr;
  std::unique_ptr<Texture> scene_tex_, onboard_tex_;
  cv::Mat scene_bgr_, onboard_bgr_;
  OrbitCamera orbit_;
  Eigen::Vector3d pivot_ = Eigen::Vector3d::Zero();
  RingPlot error_plot_, clearance_plot_;
  bool paused_ = false;
  float speed_ = 1.f, throw_speed_ = 7.f, push_force_ = 3.f;
  double debt_s_ = 0.0;
  std::int64_t step_request_ = 0, push_until_ = 0;
  int held_x_ = 0, held_y_ = 0;
  std::string save_path_, message_;
  int frames_ = 0;
};

}  // namespace

ViewResult run_view(const ViewOptions& options) {
  ViewWindow window(options);
  return window.run();
}

}  // namespace rvs::view
