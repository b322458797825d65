// The game loop: a fixed-step, multi-rate, deterministic simulation of one scenario. Physics and
// the flight controller's rate loop run at 1 kHz; the IMU at 400 Hz; the oracle camera at 40 Hz
// with its latency; the onboard iMPC at 50 Hz; telemetry at 100 Hz. All rates are integer tick
// counts (the IMU keeps its own 2.5 ms clock), so the same spec and seed replay exactly.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/sensors/depth_noise.hpp"
#include "engine/sim/episode_video.hpp"
#include "engine/sim/run_summary.hpp"
#include "engine/sim/scenario_spec.hpp"

namespace rvs::engine {

/// Thrown by a ScenarioScript when a stop was requested while its Lua ran: the run ends as if
/// stopped between ticks (incomplete, no error).
class RunInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What a throw would do to a drone that stayed at its pose of this instant (throw_threat.hpp):
/// the counterfactual the run's throw records use, computed before the ball is thrown.
struct ThrowPreview {
  double miss_m = 0.0;             ///< closest approach to the hull; <= 0: it would hit
  double in_view_closing_s = 0.0;  ///< s the ball would lie in the camera's view while it closed in
};

/// What a scenario script may ask of and do to a running simulation: the whole surface Lua sees.
/// Actions take effect now and return the event's index (1, 2, …); they throw
/// std::invalid_argument with a message for the user when impossible (a throw that cannot reach).
class SimulationControl {
 public:
  virtual ~SimulationControl() = default;
  virtual double time() const = 0;                     ///< s
  virtual Eigen::Vector3d drone_position() const = 0;  ///< m, W
  virtual Eigen::Vector3d drone_velocity() const = 0;  ///< m/s, W
  virtual double clearance() const = 0;                ///< m, to the closest ball or target now
  /// Throws a ball now (spec.t is ignored); at_drone aims at where the drone is now.
  virtual int throw_ball(const ThrowSpec& spec, const std::string& name) = 0;
  /// The throw's counterfactual, had it been thrown now; adds nothing to the world. Throws
  /// std::invalid_argument as throw_ball does (a throw that cannot reach).
  virtual ThrowPreview preview_throw(const ThrowSpec& spec) const = 0;
  virtual int push(const ForceDisturbance& force, const std::string& name) = 0;
  /// Adds Δω (rad/s, B) to the drone's body rate now.
  virtual int spin(const Eigen::Vector3d& body_delta_omega, const std::string& name) = 0;
  virtual int torque(const TorqueDisturbance& torque, const std::string& name) = 0;
  /// Hides target `index` (0-based; -1: all) from the camera for `duration` s.
  virtual int dropout(int index, double duration, const std::string& name) = 0;
  /// A force on the drone (N, W) for `duration` s; duration <= 0: until the end of the run.
  virtual int wind(const Eigen::Vector3d& world_force, double duration, const std::string& name) = 0;
  /// Faults. The IMU driver repeats its last sample for `duration` s.
  virtual int imu_freeze(double duration, const std::string& name) = 0;
  /// Frames captured in the next `duration` s lose blocks of their depth image (oracle
  /// perception: each object is lost with probability holes.fraction).
  virtual int depth_holes(const DepthHoles& holes, double duration, const std::string& name) = 0;
};

/// A scenario's run-time part (the Lua script's at/every/when events).
class ScenarioScript {
 public:
  virtual ~ScenarioScript() = default;
  /// Called at the start of every 1 kHz tick, t = tick · 1 ms. Throws std::invalid_argument (a
  /// script error: the message names file:line) to stop the run.
  virtual void on_tick(double t, SimulationControl& sim) = 0;
  /// What the script drew, by name: a sweep's parameters (summary.json "parameters"). Load-time
  /// draws in order, then the named draws of its events so far, each with its last value.
  virtual std::vector<std::pair<std::string, double>> parameters() const { return {}; }
};

struct RunOptions {
  std::string out_dir = "runs/latest";  ///< telemetry.csv and summary.json go here
  bool realtime = false;                ///< pace to the wall clock
  double speed = 1.0;                   ///< with realtime: sim seconds per wall second
  const std::atomic<bool>* stop = nullptr;  ///< set (e.g. by SIGINT) to end the run early
  bool write_files = true;
  ScenarioScript* script = nullptr;         ///< the scenario's run-time events, if any
  VideoSpec video;                          ///< episode.mp4 (off by default; path empty: out_dir)
};

class Simulation;

/// One run that the caller steps: what run_scenario() does in a loop, opened up for the operator
/// window (rvs view), which steps it at its own pace and draws it between steps. Telemetry rows and
/// the summary are the same as run_scenario()'s for the same ticks. Not copyable.
class LiveRun {
 public:
  /// Validates the spec, builds the world and opens telemetry.csv (options.write_files). Throws as
  /// run_scenario() does. options.realtime, speed and stop are the caller's to apply.
  LiveRun(const ScenarioSpec& spec, const RunOptions& options);
  ~LiveRun();
  LiveRun(const LiveRun&) = delete;
  LiveRun& operator=(const LiveRun&) = delete;

  /// Steps up to n 1 kHz ticks, fewer at the end of the run or when a scenario error stops it
  /// (error() says why). Returns the ticks stepped.
  int step_ticks(int n);
  /// Ends the run early: finish() marks the summary incomplete.
  void stop();
  /// At the end of the duration, stopped, or stopped by an error.
  bool done() const;

  std::int64_t tick() const;
  std::int64_t total_ticks() const;   ///< the duration in ticks
  int control_period_ticks() const;   ///< ticks between two iMPC solves
  double time() const;                ///< s
  const ScenarioSpec& spec() const;
  /// The scenario error that stopped the run ("at t = … s: …"), or empty.
  const std::string& error() const;

  /// The running simulation as the script sees it (queries and actions).
  SimulationControl& control();
  /// What the video draws now (poses, clearance, position error, the onboard status).
  VideoState view_state() const;
  /// Keeps the last onboard image and its detections from now on (camera perception).
  void keep_onboard_frames();
  /// The last onboard image (empty before the first frame, or with oracle perception).
  const cv::Mat& onboard_image() const;
  const std::vector<VideoDetection>& onboard_detections() const;
  /// m, the true distance from the hover goal now (0 before the goal is set); no allocation.
  double position_error() const;
  /// The quadrotor's mesh as loaded for this run (to draw it).
  const Model& drone_model() const;

  // What the run has produced so far (the operator window marks them on its plots).
  /// The events fired so far, the script's and an operator's, in firing order; no allocation.
  const std::vector<EventRecord>& events() const;
  /// Contact episodes seen so far by the mesh check and by the physics (a hit seen by both counts
  /// twice): a cheap test of whether collisions() has anything new; no allocation.
  std::size_t contact_episodes() const;
  /// The collisions so far, as finish() will report them (allocates: call when contact_episodes()
  /// has grown).
  std::vector<CollisionRecord> collisions() const;
  /// m, the smallest hull-to-surface clearance so far (+inf before the first check; negative: contact).
  double min_clearance() const;

  /// Evaluates the expectations, writes summary.json (options.write_files) and returns the summary.
  /// Call once, after the last step.
  RunSummary finish();

 private:
  struct State;
  std::unique_ptr<State> s_;
};

/// Runs the scenario to its end (or until *stop), writing telemetry as it goes and the summary at
/// the end. Throws std::invalid_argument / AssetError / std::runtime_error for bad specs, assets
/// or output paths — before any file is written where possible.
RunSummary run_scenario(const ScenarioSpec& spec, const RunOptions& options);

/// Throws std::invalid_argument naming the parameter when the spec cannot be run (what
/// run_scenario checks first; `rvs check` uses it without running).
void validate_scenario(const ScenarioSpec& spec);

}  // namespace rvs::engine
