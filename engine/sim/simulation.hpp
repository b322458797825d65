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
#include "engine/sim/scenario_spec.hpp"

namespace rvs::engine {

struct ExpectationResult {
  std::string text;
  bool passed = false;
  double value = 0.0;
  double limit = 0.0;
  std::string where;  ///< "file:line" of the expect{} clause; empty for the built-in expectations
};

/// Something that happened to the drone during a run, numbered in firing order from 1.
struct EventRecord {
  int index = 0;
  std::string kind;      ///< "throw", "push", "spin", "torque", "dropout", "wind", "imu_freeze", "depth_holes"
  std::string name;      ///< the script's name for it, if any
  double t = 0.0;        ///< s, when it started
  double t_end = 0.0;    ///< s, when it ended (a push: when the force stops)
};

struct CollisionRecord {
  double t = 0.0;          ///< s
  std::string object;      ///< "ball 0", "target 1", …
  Eigen::Vector3d world_p = Eigen::Vector3d::Zero();  ///< contact point on the drone (m, W)
};

/// A filter the flight computer declared diverged and re-initialised.
struct FilterResetRecord {
  double t = 0.0;               ///< s (simulated)
  std::string reason;           ///< to_string(FilterFault)
  double recovered_after = -1;  ///< s until it flew on a re-initialised filter again (-1: never)
};

/// The faults a run injected and how the onboard stack responded (summary.json "faults").
struct FaultReport {
  // Injected (engine side).
  int frames_dropped = 0;         ///< camera frames lost to CameraSpec::frame_drop
  int imu_spikes = 0;             ///< IMU samples with a spike (ImuSpec::spike_rate)
  int imu_saturated = 0;          ///< IMU samples clipped at the sensor's range
  int imu_frozen = 0;             ///< IMU samples repeated by a frozen driver (imu_freeze{})
  int depth_hole_frames = 0;      ///< frames captured with depth holes (depth_holes{})
  // The onboard response.
  int frames_processed = 0;       ///< RGB-D frames onboard perception processed (camera perception)
  int measurements_rejected = 0;  ///< by the filter's innovation gate
  ImuSanityCounts imu_rejected;   ///< IMU samples the flight computer replaced, by verdict
  std::vector<FilterResetRecord> filter_resets;
  int filter_reset_count = 0;     ///< all of them (filter_resets keeps the first 64)
  double prediction_only_s = 0.0, degraded_imu_s = 0.0, reinitialising_s = 0.0;  ///< time in each mode
  int commands = 0;               ///< commands the flight controller received
  int commands_non_finite = 0;    ///< of those, with NaN or Inf (must stay 0)
  int commands_out_of_bounds = 0; ///< outside the task's [u_min, u_max] (must stay 0)
  int commands_repaired = 0;      ///< the flight computer's own repairs (repair_command)
  Vec4 max_abs_command = Vec4::Zero();  ///< per component (rad/s, rad/s, rad/s, m/s²)
  double max_mean_nis = 0.0;      ///< the largest windowed mean NIS / dof seen
  /// The largest ‖p̂ − p‖ (m, target position in B: estimate against truth) while the filter was
  /// initialised, at each command (just exported): whether the filter followed the truth.
  double max_estimate_error_m = 0.0;
};

struct RunSummary {
  std::string scenario, source;
  std::uint64_t seed = 0;
  bool passed = false;
  bool complete = false;
  double sim_time_s = 0.0, wall_time_s = 0.0, real_time_factor = 0.0;
  std::vector<CollisionRecord> collisions;
  double min_clearance_m = 0.0;
  std::vector<ExpectationResult> expectations;
  double solve_us_median = 0.0, solve_us_p99 = 0.0, solve_us_max = 0.0;
  /// Avoid task: the same statistics split by the controller that flew (FlightComputerSettings::
  /// recovery): the avoidance iMPC (before the first ball and in dodges) and the hover recovery.
  struct SolveStats {
    int solves = 0;
    double median = 0.0, p99 = 0.0, max = 0.0;
  };
  SolveStats solve_us_avoidance, solve_us_recovery;
  std::string task;                          ///< the onboard task (to_string(Task))
  std::string controller;                    ///< "impc" or "ibvs" (to_string(ControlLaw))
  std::vector<Eigen::Vector3d> targets;      ///< target centres (m, W)
  Vec4 u_min = Vec4::Zero(), u_max = Vec4::Zero();  ///< the task's iMPC input bounds
  double safe_distance_m = 0.0;              ///< d of Eq. (23) (avoidance; 0 otherwise)
  std::vector<std::pair<std::string, double>> parameters;  ///< the script's drawn values, by name
  std::string video_path;       ///< episode.mp4 when written
  int video_frames = 0;
  std::string perception;       ///< "camera" or "oracle"
  int frames_dropped = 0;         ///< camera frames lost to CameraSpec::frame_drop
  int frames_processed = 0;       ///< RGB-D frames onboard perception processed (camera perception)
  int measurements_rejected = 0;  ///< by the filter's innovation gate
  FaultReport faults;             ///< everything injected and the stack's response
  std::string camera_platform;  ///< the EGL platform that rendered (camera perception)
  double render_ms_median = 0.0, perception_ms_median = 0.0;  ///< per frame (camera perception)
  std::size_t telemetry_rows = 0;
  double max_position_error_m = 0.0, final_position_error_m = 0.0;
  std::string telemetry_path, summary_path;
  std::vector<EventRecord> events;
  std::string error;  ///< set when the run stopped on a scenario error (e.g. an impossible throw)
  /// Set when the run stopped on a failure of rvs itself (OpenCV, memory, …), not of the script;
  /// `error` says what. The run is then incomplete.
  bool internal_error = false;
};

/// Thrown by a ScenarioScript when a stop was requested while its Lua ran: the run ends as if
/// stopped between ticks (incomplete, no error).
class RunInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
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
  virtual int push(const ForceDisturbance& force, const std::string& name) = 0;
  /// Adds Δω (rad/s, B) to the drone's body rate now.
  virtual int spin(const Eigen::Vector3d& body_delta_omega, const std::string& name) = 0;
  virtual int torque(const TorqueDisturbance& torque, const std::string& name) = 0;
  /// Hides target `index` (0-based; -1: all) from the camera for `duration` s.
  virtual int dropout(int index, double duration, const std::string& name) = 0;
  /// A force on the drone (N, W) for `duration` s; duration <= 0: until the end of the run.
  virtual int wind(const Eigen::Vector3d& world_force, double duration, const std::string& name) = 0;
  /// Faults (issue 9). The IMU driver repeats its last sample for `duration` s.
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
  /// What the script drew at load time, by name: a sweep's parameters (summary.json "parameters").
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

/// Writes summary.json.
void write_summary_json(const RunSummary& summary, const std::string& path);

}  // namespace rvs::engine
