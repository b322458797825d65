// `rvs view`: the interactive operator window (GLFW + Dear ImGui). It steps a LiveRun at the
// chosen speed in fixed 1 kHz ticks, draws the scene from the episode video's chase camera (which
// the operator may orbit), the onboard image with its detections and live plots, and lets the
// operator throw balls and push the drone; every action is recorded and can be saved as a scenario
// that replays the session headless (operator_session.hpp).
#pragma once

#include <atomic>
#include <memory>
#include <stdexcept>
#include <string>

#include "engine/scenario/scenario_script.hpp"
#include "engine/sim/simulation.hpp"

namespace rvs::view {

/// No window can be opened (no X display, no GLX): the message says to use xvfb-run or
/// `rvs run --video`.
class NoDisplayError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ViewOptions {
  std::string file;                     ///< the scenario (.lua)
  std::string out_dir = "runs/view";    ///< telemetry.csv and summary.json of the session
  double speed = 1.0;                   ///< sim seconds per wall second, 0.1 … 1
  double throw_speed = 7.0;             ///< m/s, the throw slider's start value
  /// A JSON list of timed operator actions, as if made in the window (the non-interactive driver):
  /// [{"t": 1.0, "key": "right", "hold": 0.3}, {"t": 3.0, "click": [0.55, 0.5], "speed": 7}]
  /// (click: a point of the 3D view as fractions of its width and height).
  std::string actions_path;
  std::string screenshot_path;          ///< a PNG of the window's last frame
  double exit_after = -1.0;             ///< s of simulated time (or the run's end); < 0: until closed
  std::string save_scenario_path;       ///< the session as a scenario, written on exit
  int width = 1280, height = 800;       ///< px, the window
  const std::atomic<bool>* stop = nullptr;  ///< set (e.g. by SIGINT) to close as if by the window
};

/// Where a window's frames spent their wall time, in total over the session (s).
struct FrameSplit {
  double simulation_s = 0.0;  ///< stepping the run (physics, the onboard camera's renders, perception, iMPC)
  double scene_s = 0.0;       ///< rendering the 3D view (EGL, llvmpipe) and reading it back
  double onboard_s = 0.0;     ///< drawing the onboard panel (image, detections, banner)
  double upload_s = 0.0;      ///< uploading both images as textures to the window's context
  double ui_s = 0.0;          ///< ImGui's frame, its draw and the buffer swap
};

/// What a view session ends with: the last run's summary, and the script it ran.
struct ViewResult {
  engine::RunSummary summary;
  std::unique_ptr<engine::ScenarioScriptLua> script;
  int frames = 0;            ///< window frames drawn
  double wall_s = 0.0;       ///< s, the window was open
  double sim_s = 0.0;        ///< s of simulated time stepped while it was open
  FrameSplit split;
};

/// Loads the scenario (ScenarioError / std::runtime_error as `rvs run`), opens the window
/// (NoDisplayError) and runs until it is closed or options.exit_after. Throws std::invalid_argument
/// for a bad --actions file.
ViewResult run_view(const ViewOptions& options);

}  // namespace rvs::view
