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
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stb_image_write.h>
#include <vector>

#include "engine/assets/asset_manifest.hpp"
#include "engine/sim/episode_video.hpp"
#include "live_plot.hpp"
#include "scripted_actions.hpp"
#include "operator_session.hpp"
#include "view_camera.hpp"

namespace rvs::view {
namespace {

using Clock = std::chrono::steady_clock;

constexpr int kSceneWidth = 760, kSceneHeight = 500;  // px, the 3D view
// Wider than the episode video's 45°: from the same chase placement the window's wider-than-tall
// view still shows the horizon and sky above the drone, and a ball coming in from the side.
constexpr double kSceneHfovDeg = 60.0;
constexpr int kPlotHeight = 110;                      // px, each live plot with its time axis
constexpr float kPlotAxisWidth = 58.f;                // px, the value labels left of a plot
constexpr int kOnboardShownWidth = 490;               // px, the onboard image as shown
constexpr int kPlotEveryTicks = 10;                   // 100 Hz, as the telemetry
constexpr int kPushChunkTicks = 100;                  // a held key pushes in 0.1 s pushes
constexpr double kThrowRadius = 3.0;                  // m: clicks throw from this far from the drone
// s of simulated time per frame at most: a frame held up by a busy host (a few tens of ms) is
// made up in the next, while a machine too slow for the scene runs slower instead of falling ever
// further behind.
constexpr double kMaxFrameSim = 0.1;

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read scenario '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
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
    pace_ = {open, run_->time(), 0.0};
    while (!glfwWindowShouldClose(window_) && !(options_.stop && options_.stop->load())) {
      glfwPollEvents();
      const auto now = Clock::now();
      const double wall_dt = seconds(last, now);
      last = now;
      const double sim_before = run_->time();
      advance(wall_dt);
      split_.simulation_s += seconds(now, Clock::now());
      sim_advanced_ += run_->time() - sim_before;
      update_pace(now);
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
    result.wall_s = seconds(open, Clock::now());
    result.sim_s = sim_advanced_;
    result.split = split_;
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
    collisions_.clear();
    contact_episodes_ = 0;
    drawn_t_ = -1.0;
    onboard_period_ = -1;
    pace_ = {Clock::now(), 0.0, 0.0};  // a reset's jump back to t = 0 is no pace
    if (chase_) chase_camera_ = std::make_unique<engine::ChaseCamera>(chase_->intrinsics());  // snaps to the new start
  }

  void finish_session() {
    summary_ = run_->finish();
    finished_ = true;
    paused_ = true;
    std::ostringstream s;
    s << "run " << (summary_.passed ? "PASSED" : (summary_.error.empty() && summary_.complete ? "FAILED" : "ERROR"))
      << ": " << summary_.collisions.size() << " collision" << (summary_.collisions.size() == 1 ? "" : "s")
      << ", min clearance " << format_length(summary_.min_clearance_m).c_str() << "; "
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
    chase_camera_ = std::make_unique<engine::ChaseCamera>(chase_->intrinsics());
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

  // The status line's real-time factor, over the last second or so of wall time.
  void update_pace(Clock::time_point now) {
    const double wall = seconds(pace_.wall, now);
    if (wall < 1.0) return;
    pace_.factor = (run_->time() - pace_.sim) / wall;
    pace_.wall = now;
    pace_.sim = run_->time();
  }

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
        error_plot_.add(run_->time(), run_->position_error());
        clearance_plot_.add(run_->time(), run_->control().clearance());
      }
    }
  }

  // The driver's actions due at this tick, as the window's own input would make them.
  void drive(std::int64_t tick) {
    while (driver_next_ < driver_.size() && driver_[driver_next_].tick <= tick) {
      const DriverAction& d = driver_[driver_next_++];
      if (d.click) {
        if (d.speed > 0.0) throw_speed_ = d.speed;
        // Seen from where the chase camera settles for the drone as it is now (unsmoothed), not as
        // last drawn: the same click at the same tick makes the same throw however fast the frames
        // come (view_state() allocates, but only here, once per click).
        const engine::VideoState now = run_->view_state();
        const Eigen::Vector3d camera = chase_camera_->desired_position(now);
        const Eigen::Isometry3d chase = engine::look_at(camera, chase_camera_->desired_aim(now, camera));
        throw_from_pixel(d.x * kSceneWidth, d.y * kSceneHeight, offset_view(chase, now.world_T_body.translation(), offset_));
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

  // A click on the 3D view at pixel (u, v) of the image seen from camera pose T: a ball from the
  // sphere around the drone, at it.
  void throw_from_pixel(double u, double v, const Eigen::Isometry3d& T) {
    const CameraIntrinsics& k = chase_->intrinsics();
    const Eigen::Vector3d ray = T.linear() * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
    const Eigen::Vector3d from = throw_origin(T.translation(), ray, run_->control().drone_position(), kThrowRadius);
    operator_->request_throw(from, throw_speed_);
  }

  // ---- drawing ----

  void draw_frame(bool last_frame) {
    const auto t0 = Clock::now();
    const engine::VideoState state = run_->view_state();
    const Eigen::Isometry3d camera = offset_view(chase_camera_->update(state), state.world_T_body.translation(), offset_);
    // Paused and not orbiting, the 3D view is the same picture: not rendered or uploaded again.
    const bool scene_new = scene_bgr_.empty() || state.t != drawn_t_ || camera.matrix() != drawn_T_camera_.matrix();
    drawn_T_camera_ = camera;
    drawn_t_ = state.t;
    if (scene_new) {
      glfwMakeContextCurrent(nullptr);  // one current context per thread: the renderer's now
      chase_->render(state, drawn_T_camera_, &scene_bgr_);
      chase_->release_context();
    }
    const auto t1 = Clock::now();
    const bool onboard_new = draw_onboard(state);
    const auto t2 = Clock::now();
    glfwMakeContextCurrent(window_);
    if (scene_new) scene_tex_->upload(scene_bgr_);
    if (onboard_new) onboard_tex_->upload(onboard_bgr_);
    const auto t3 = Clock::now();

    if (run_->contact_episodes() != contact_episodes_) {  // a new collision: the only allocation here
      collisions_ = run_->collisions();
      contact_episodes_ = run_->contact_episodes();
    }
    window_s_ = time_window(run_->time());
    collect_marks(run_->events(), collisions_, window_s_, &marks_);
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    draw_ui(state);
    ImGui::Render();
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    glViewport(0, 0, w, h);
    // The clear is the window's background: ImGui's own full-window background quad, blended over
    // it, costs llvmpipe about as much as the rest of the UI together.
    const ImVec4 background = ImGui::GetStyle().Colors[ImGuiCol_WindowBg];
    glClearColor(background.x, background.y, background.z, 1.f);
    glClear(GL_COLOR_BUFFER_BIT);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (last_frame && !options_.screenshot_path.empty()) write_screenshot(window_, options_.screenshot_path);
    glfwSwapBuffers(window_);
    const auto t4 = Clock::now();
    split_.scene_s += seconds(t0, t1);
    split_.onboard_s += seconds(t1, t2);
    split_.upload_s += seconds(t2, t3);
    split_.ui_s += seconds(t3, t4);
  }

  static double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

  // The onboard panel is redrawn (and uploaded) only when it can differ: a new camera frame, new
  // detections or a new mode banner come with the camera's frames, at most once per frame period
  // of simulated time, while the window draws several times as often.
  bool draw_onboard(const engine::VideoState& state) {
    const engine::CameraSpec& camera = run_->spec().camera;
    const std::int64_t period = camera.rate_hz > 0.0 ? std::llround(run_->time() * camera.rate_hz) : run_->tick();
    if (period == onboard_period_ && !onboard_bgr_.empty()) return false;
    onboard_period_ = period;
    const CameraIntrinsics& onboard = camera.intrinsics();
    onboard_bgr_.create(onboard.height, onboard.width, CV_8UC3);
    onboard_bgr_.setTo(cv::Scalar(24, 24, 24));
    engine::draw_onboard_panel(onboard_bgr_, run_->onboard_image(), run_->onboard_detections(), state);
    return true;
  }

  void draw_ui(const engine::VideoState& state) {
    const ImGuiIO& io = ImGui::GetIO();
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(io.DisplaySize);
    ImGui::Begin("rvs view", nullptr,
                 ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoBringToFrontOnFocus |
                     ImGuiWindowFlags_NoBackground);  // the clear is the background (draw_frame)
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

  // The 3D view: left click throws, right drag orbits, the wheel zooms, C is the chase view again.
  void draw_scene_view() {
    const ImVec2 origin = ImGui::GetCursorScreenPos();
    ImGui::Image(scene_tex_->id(), ImVec2(kSceneWidth, kSceneHeight));
    if (!offset_.is_chase()) {
      ImGui::GetWindowDrawList()->AddText(ImVec2(origin.x + 8, origin.y + 6), IM_COL32(20, 20, 30, 255),
                                          "orbit view (C or Chase view: back to the chase camera)");
    }
    const ImGuiIO& io = ImGui::GetIO();
    if (!io.WantCaptureKeyboard && glfwGetKey(window_, GLFW_KEY_C) == GLFW_PRESS) offset_ = {};
    if (!ImGui::IsItemHovered()) return;
    if (ImGui::IsMouseClicked(ImGuiMouseButton_Left) && !run_->done()) {
      throw_from_pixel(io.MousePos.x - origin.x, io.MousePos.y - origin.y, drawn_T_camera_);  // as the operator saw it
    }
    if (ImGui::IsMouseDragging(ImGuiMouseButton_Right)) offset_.orbit(io.MouseDelta.x, io.MouseDelta.y);
    if (io.MouseWheel != 0.f) offset_.zoom_by(io.MouseWheel);
  }

  // The two live plots, then what their marks mean.
  void draw_plots() {
    draw_plot("position error", error_plot_, 1.f, IM_COL32(235, 235, 235, 255));
    draw_plot("clearance", clearance_plot_, 3.f, IM_COL32(120, 220, 255, 255));
    ImGui::TextDisabled("the last 10 s of simulated time; clearance: hull to the nearest ball or target surface;");
    ImGui::TextColored(ImVec4(1.f, 0.65f, 0.2f, 1.f), "| throw");
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(0.45f, 0.6f, 1.f, 1.f), "[ ] push");
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(1.f, 0.3f, 0.3f, 1.f), "| collision");
    ImGui::SameLine();
    ImGui::TextDisabled("| other event");
  }

  // One plot, kSceneWidth x kPlotHeight px: the value's ticks (1-2-5, with units) on the left, the
  // seconds of simulated time under it, the events and collisions as marks, and the trace.
  void draw_plot(const char* name, const RingPlot& ring, float floor, ImU32 colour) {
    const ImVec2 corner = ImGui::GetCursorScreenPos();
    ImGui::Dummy(ImVec2(kSceneWidth, kPlotHeight));
    ImDrawList* draw = ImGui::GetWindowDrawList();
    const float line = ImGui::GetTextLineHeight();
    const ImVec2 p0(corner.x + kPlotAxisWidth, corner.y + 0.5f * line), p1(corner.x + kSceneWidth, corner.y + kPlotHeight - line - 2.f);
    const ImU32 grid = IM_COL32(70, 80, 100, 255), text = IM_COL32(170, 170, 180, 255);
    draw->AddRectFilled(p0, p1, IM_COL32(28, 36, 56, 255));
    const double top = axis_top(ring.largest(), floor);
    auto x_at = [&](double fraction) { return p0.x + (p1.x - p0.x) * static_cast<float>(std::clamp(fraction, 0.0, 1.0)); };
    auto y_at = [&](double value) { return p1.y - (p1.y - p0.y) * static_cast<float>(std::clamp(value / top, 0.0, 1.0)); };

    const AxisTicks values = value_ticks(top, "m");
    for (int i = 0; i < values.count; ++i) {
      const AxisTick& tick = values.items[i];
      const float y = y_at(tick.value);
      draw->AddLine(ImVec2(p0.x, y), ImVec2(p1.x, y), grid);
      const ImVec2 size = ImGui::CalcTextSize(tick.label.c_str());
      draw->AddText(ImVec2(p0.x - 4.f - size.x, y - 0.5f * line), text, tick.label.c_str());
    }
    const AxisTicks times = time_ticks(window_s_);
    for (int i = 0; i < times.count; ++i) {
      const AxisTick& tick = times.items[i];
      const float x = x_at(tick.fraction);
      draw->AddLine(ImVec2(x, p0.y), ImVec2(x, p1.y + 3.f), grid);
      const ImVec2 size = ImGui::CalcTextSize(tick.label.c_str());
      draw->AddText(ImVec2(std::min(x - 0.5f * size.x, p1.x - size.x), p1.y + 2.f), text, tick.label.c_str());
    }
    for (int i = 0; i < marks_.count; ++i) draw_mark(draw, marks_.items[i], p0, p1);

    // The trace, broken where a value does not exist (no ball or target to measure clearance to).
    int n = 0;
    for (int i = 0; i <= ring.count; ++i) {
      const bool point = i < ring.count && std::isfinite(ring.at(i)) && window_fraction(ring.time_at(i), window_s_) >= 0.0;
      if (point) trace_[n++] = ImVec2(x_at(window_fraction(ring.time_at(i), window_s_)), y_at(ring.at(i)));
      if (!point || i == ring.count) {
        if (n > 1) draw->AddPolyline(trace_.data(), n, colour, 0, 1.5f);
        n = 0;
      }
    }
    char title[64];
    std::snprintf(title, sizeof title, "%s %s", name, format_length(ring.last()).c_str());
    draw->AddText(ImVec2(p0.x + 6.f, p0.y + 2.f), colour, title);
  }

  void draw_mark(ImDrawList* draw, const PlotMark& m, const ImVec2& p0, const ImVec2& p1) const {
    const float x0 = p0.x + (p1.x - p0.x) * static_cast<float>(std::clamp(window_fraction(m.t, window_s_), 0.0, 1.0));
    switch (m.kind) {
      case MarkKind::kPush: {  // the band ends now while the push still acts: the rest has not happened
        const double end = std::min(m.t_end, run_->time());
        const float x1 = p0.x + (p1.x - p0.x) * static_cast<float>(std::clamp(window_fraction(end, window_s_), 0.0, 1.0));
        draw->AddRectFilled(ImVec2(x0, p0.y), ImVec2(std::max(x1, x0 + 2.f), p1.y), IM_COL32(115, 150, 255, 70));
        break;
      }
      case MarkKind::kThrow: draw->AddLine(ImVec2(x0, p0.y), ImVec2(x0, p1.y), IM_COL32(255, 165, 50, 255), 2.f); break;
      case MarkKind::kCollision: draw->AddLine(ImVec2(x0, p0.y), ImVec2(x0, p1.y), IM_COL32(255, 75, 75, 255), 2.f); break;
      case MarkKind::kOther: draw->AddLine(ImVec2(x0, p0.y), ImVec2(x0, p1.y), IM_COL32(150, 150, 150, 255), 1.f); break;
    }
  }

  void draw_status(const engine::VideoState& s) {
    ImGui::Text("t %.3f / %.1f s   %s%s   %.2fx real time", run_->time(), run_->spec().duration, paused_ ? "PAUSED" : "running",
                run_->done() ? " (ended)" : "", pace_.factor);
    ImGui::Text("%s", s.controller.c_str());
    ImGui::Text("clearance %s (min %s)   position error %s", format_length(s.clearance).c_str(),
                format_length(run_->min_clearance()).c_str(), format_length(s.position_error).c_str());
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
    ImGui::SameLine();
    if (ImGui::Button("Chase view")) offset_ = {};
    ImGui::SliderFloat("speed", &speed_, 0.1f, 1.f, "%.2f x");
    ImGui::SliderFloat("throw speed", &throw_speed_, 2.f, 15.f, "%.1f m/s");
    ImGui::SliderFloat("push force", &push_force_, 0.5f, 6.f, "%.1f N");
    ImGui::TextDisabled("left click the 3D view: throw; right drag: orbit; wheel: zoom;\nC: the chase view again; WASD / arrows: push the drone");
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
  std::unique_ptr<engine::ChaseCamera> chase_camera_;  // the episode video's, low-passed per drawn frame
  ViewOffset offset_;                                   // the operator's orbit and zoom from it
  Eigen::Isometry3d drawn_T_camera_ = Eigen::Isometry3d::Identity();  // the 3D view as last drawn
  double drawn_t_ = -1.0;                               // s, the simulated time it shows
  std::int64_t onboard_period_ = -1;                    // the camera frame period last drawn
  RingPlot error_plot_, clearance_plot_;
  std::array<ImVec2, kPlotSamples> trace_{};            // a plot's points, reused every frame
  std::vector<engine::CollisionRecord> collisions_;     // as of contact_episodes_
  std::size_t contact_episodes_ = 0;
  TimeWindow window_s_;                                 // the plots' stretch of simulated time
  PlotMarks marks_;
  FrameSplit split_;
  double sim_advanced_ = 0.0;                           // s stepped in all sessions of this window
  // The real-time factor shown: simulated over wall time, over the last second or so.
  struct Pace {
    Clock::time_point wall;
    double sim = 0.0, factor = 0.0;
  } pace_;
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
