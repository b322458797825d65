// What a run produced: the verdict with each expectation, the events, collisions, throws and their
// counterfactual, faults and timings. Written to summary.json by write_summary_json().
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "interface/onboard_computer.hpp"
#include "interface/onboard_settings.hpp"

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

/// A thrown ball and its counterfactual: how close it would have come to the drone's hull had the
/// drone stayed where it was at the throw instant (same ball physics, ground bounces included).
/// A disturbance is a real threat only when that miss is <= 0: it would have hit.
struct ThrowRecord {
  int event = 0;           ///< the throw's event number
  std::string name;        ///< the script's name for it, if any
  double t = 0.0;          ///< s, the launch
  double speed_mps = 0.0;  ///< launch speed
  double undisturbed_miss_m = 0.0;  ///< m, hull to ball surface; <= 0: it would have hit
  /// The dodge: the drone's largest displacement from its throw-instant position within
  /// kDodgeWindow s of the throw, in W and in the body frame of the throw instant (FRD).
  Eigen::Vector3d dodge_world_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d dodge_body_m = Eigen::Vector3d::Zero();
  std::string dodge_direction;  ///< the largest body component: forward, backward, right, left, down, up
  /// Perception of the ball (ThrowInstant): first seen / first tracked by the onboard filter, s and
  /// centre distance from the drone (m); -1: never.
  double first_seen_t = -1.0, first_seen_distance_m = -1.0;
  double tracked_t = -1.0, tracked_distance_m = -1.0;
  /// When the true ball first lay inside the camera's image and depth range (s; -1: never), and
  /// where it was launched from as the camera saw the launch point: degrees right of the optical
  /// axis and above it. Together they say why a ball was not seen.
  double in_view_t = -1.0;
  double in_view_closing_s = 0.0;  ///< s in view while closing in on a drone that stayed put (UndisturbedFlight)
  double launch_azimuth_deg = 0.0, launch_elevation_deg = 0.0;
  static constexpr double kDodgeWindow = 1.5;  ///< s
};

struct CollisionRecord {
  double t = 0.0;          ///< s
  std::string object;      ///< "ball 'name' (event 2)", "ball of event 3", "target 1" (1-based, as declared)
  Eigen::Vector3d world_p = Eigen::Vector3d::Zero();  ///< contact point on the drone (m, W)
  int throw_event = 0;     ///< the throw whose ball it was (ThrowRecord::event); 0: a target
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
  /// Wall-clock times of the onboard controller's commands (µs), counted from the goal on: before
  /// it the flight computer holds hover thrust without solving anything.
  struct SolveStats {
    int solves = 0;
    double median = 0.0, p99 = 0.0, max = 0.0;
  };
  SolveStats solve_us;  ///< every iMPC solve (the IBVS law has none: see ibvs_us)
  /// Avoid task: the iMPC solves split by the controller that flew (FlightComputerSettings::
  /// recovery): the avoidance iMPC (before the first ball and in dodges) and the hover recovery.
  SolveStats solve_us_avoidance, solve_us_recovery;
  SolveStats ibvs_us;        ///< the IBVS law's commands (controller{ law = "ibvs" })
  int deadline_misses = 0;   ///< commands that took longer than the control period
  double control_period_ms = 0.0;
  std::vector<ThrowRecord> throws;
  bool checks_nothing = false;  ///< the script has no expectation at all: the verdict means nothing
  std::string task;                          ///< the onboard task (to_string(Task))
  std::string controller;                    ///< "impc" or "ibvs" (to_string(ControlLaw))
  /// The controller as flown: the preset it started from, the task's iMPC, and who flies the return
  /// after a dodge (avoid task: the recovery iMPC's settings, when it is the hover iMPC).
  std::string controller_preset, recovery;
  ImpcSettings task_mpc, recovery_mpc;
  std::vector<Eigen::Vector3d> targets;      ///< target centres (m, W)
  Vec4 u_min = Vec4::Zero(), u_max = Vec4::Zero();  ///< the task's iMPC input bounds
  double safe_distance_m = 0.0;              ///< d of Eq. (23) (avoidance; 0 otherwise)
  std::vector<std::pair<std::string, double>> parameters;  ///< the script's drawn values, by name
  std::string video_path;       ///< episode.mp4 when written
  int video_frames = 0;
  std::string perception;       ///< "camera" or "oracle"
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

/// The verdict in one word: PASSED, FAILED, ERROR (a script error stopped the run or the
/// verdict), INTERRUPTED (stopped early: nothing was decided) or CHECKS NOTHING (no expectation).
std::string verdict_word(const RunSummary& summary);

/// Writes summary.json.
void write_summary_json(const RunSummary& summary, const std::string& path);

}  // namespace rvs::engine
