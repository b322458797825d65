// What a run is made of: a plain description with sane defaults (Box2D style), filled in by code,
// by the command line or (later) by a Lua scenario. The default is the paper's avoidance
// experiment, episode 1: two targets 2.5 m ahead, a ball thrown from the front at 7.4 m/s.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/sensors/imu_model.hpp"
#include "engine/vehicle/quadrotor_params.hpp"
#include "engine/world/physics_world.hpp"
#include "interface/onboard_settings.hpp"
#include "interface/rgbd_frame.hpp"

namespace rvs::engine {

/// A static target ball on its bracket.
struct TargetLayout {
  Eigen::Vector3d world_p = Eigen::Vector3d::Zero();  ///< centre (m, W)
  double radius = 0.0335;                             ///< m
};

/// A ball thrown at time t: at the drone (the low ballistic arc that reaches where the drone is at
/// launch, drag compensated) with a speed, or with an explicit velocity.
struct ThrowSpec {
  double t = 3.0;                                               ///< s
  Eigen::Vector3d world_from = Eigen::Vector3d(5.0, 0.0, -1.6); ///< launch point (m, W)
  bool at_drone = true;
  double speed = 7.4;                                           ///< m/s, when at_drone
  Eigen::Vector3d world_velocity = Eigen::Vector3d::Zero();     ///< m/s, when !at_drone
  BallSpec ball;                                                ///< radius, mass, drag, …
};

/// A force on the drone from time t (a push with a pole).
struct PushSpec {
  double t = 0.0;  ///< s
  ForceDisturbance force;
};

/// A sudden rotation at time t: Δω added to the body rate (the paper's stabbed landing gear).
struct SpinSpec {
  double t = 0.0;                                           ///< s
  Eigen::Vector3d body_delta_omega = Eigen::Vector3d::Zero();  ///< rad/s, B
};

/// Where the onboard stack's target measurements come from.
enum class PerceptionMode {
  kCamera,  ///< EGL-rendered RGB-D frames through onboard OpenCV blob detection (the real pipeline)
  kOracle,  ///< ground truth plus the same noise model: fast, for tests and sweeps
};

/// "camera" or "oracle", as scenario{ perception }, --perception and summary.json spell them.
inline const char* to_string(PerceptionMode p) { return p == PerceptionMode::kCamera ? "camera" : "oracle"; }
/// The mode of that name; false for any other word.
inline bool parse_perception(const std::string& word, PerceptionMode* out) {
  if (word != "camera" && word != "oracle") return false;
  *out = word == "camera" ? PerceptionMode::kCamera : PerceptionMode::kOracle;
  return true;
}

/// The RGB-D camera (Intel D455). Both perception modes use it: the rendered camera for its
/// image size, field of view, range, noise and timing; the oracle for the same visibility, noise
/// and timing without pixels.
/// Default resolution 848 × 480, the D455's native depth mode: with square pixels an 87° horizontal
/// field of view then gives 56.5° vertically, the D455's 87° × 58° (640 × 480 would give 71° and
/// see targets the real camera cannot).
struct CameraSpec {
  int width = 848, height = 480;  ///< px
  double hfov_deg = 87.0;         ///< horizontal; the vertical follows from the aspect ratio
  /// 60 Hz, one of the D455's depth rates at 848 × 480 (it streams up to 90). The paper detects at
  /// 40 Hz, and its experiments (scripts/paper/) declare that rate; rvs's dodge of a ball that
  /// is in view for half a second or less is measured markedly better at 60 (README, "Why the
  /// defaults are what they are").
  double rate_hz = 60.0;          ///< frames per second
  double latency = 0.025;         ///< s, capture to delivery
  double min_range = 0.33, max_range = 6.0;  ///< m, along the optical axis
  double disparity_sigma = 0.08;  ///< px (s in σ(z) = z² s / (f b))
  double baseline = 0.095;        ///< m (D455)
  double speckle = 0.0;           ///< fraction of depth pixels randomly missing (0 = none)
  double frame_drop = 0.0;        ///< probability that a frame is lost (a fault; 0 = none)
  double pixel_sigma = 0.5;       ///< px, centroid noise (oracle only; the camera has real pixels)

  CameraIntrinsics intrinsics() const { return CameraIntrinsics::from_hfov(width, height, hfov_deg); }
};

/// One clause of a scenario's expect{}: what must hold, its bound, and the script line it came from.
/// Times are measured from a reference: time zero, or the end of an event (a push ends when its
/// force stops; a throw, spin or dropout at the moment it happens). Events are numbered 1, 2, …
/// in the order they fire, or found by the name the script gave them.
struct ExpectClause {
  enum class Kind {
    kNoCollision,       ///< no contact with any ball or target (limit unused)
    kMinClearance,      ///< closest approach >= limit (m)
    kMinAltitude,       ///< height above ground >= limit all run (m)
    kPositionError,     ///< true position error < limit (m) from `after` s past the reference on
    kOrientationError,  ///< true direction error ‖r ⊟ r_h‖ < limit (rad) from `after` s on
    kRecovered,         ///< errors below the bounds for good within limit (s) of the reference
    kMaxSolveTime,      ///< slowest iMPC solve <= limit (ms, the onboard thread's CPU time: machine dependent)
    kReached,           ///< position error first below position_bound within limit (s) of the
                        ///< reference (default: the goal being set, when the controller starts)
    // Faults: the stack survived what was injected, and the injection happened.
    kCommandsBounded,   ///< every command finite and inside the task's [u_min, u_max] (limit unused)
    kMaxFilterResets,   ///< filter re-initialisations <= limit
    kMinFilterResets,   ///< filter re-initialisations >= limit (the fault was detected)
    kMinCollisions,     ///< contacts >= limit (a ball that must hit did hit)
    kMinImuRejected,    ///< IMU samples the flight computer replaced >= limit
    kMaxEstimateError,  ///< ‖p̂ − p‖ (estimate vs truth) < limit (m) from `after` s on, while initialised
    kMaxSpeed,          ///< ‖v‖ (world) < limit (m/s) from `after` s on: a hover that holds still
    kMaxDrift,          ///< horizontal world distance from the window's first position < limit (m)
    kWouldHit,          ///< every throw (or the one named after_event_name) would have hit a drone
                        ///< that stayed put: a real threat (RunSummary::throws)
  };
  Kind kind = Kind::kNoCollision;
  double limit = 0.0;
  double after = 0.0;             ///< s past the reference
  int after_event = 0;            ///< 1-based; 0 with no name: time zero (kRecovered: the last event)
  std::string after_event_name;   ///< the event's name instead of its number
  double position_bound = -1.0;     ///< kRecovered, kReached: m (< 0: not checked)
  double orientation_bound = -1.0;  ///< kRecovered: rad (< 0: not checked)
  std::string where;              ///< "file:line" of the expect{} call
};

/// Pass/fail expectations of a run.
struct ExpectationSpec {
  bool no_collision = true;
  /// The drone must stay this high above the ground all run (m; < 0: not checked). A dodge that
  /// ends on the ground is not a dodge.
  double min_altitude = 0.3;
  double min_clearance = -1.0;   ///< m; < 0: not checked
  /// The clauses of a script's expect{} calls, checked in addition to the fields above.
  std::vector<ExpectClause> clauses;
};

/// What a scenario file is for: a test with a verdict of its own, or one run of a Monte-Carlo sweep
/// (random throws, some out of reach by design), judged only as a success rate by `rvs sweep`.
enum class ScenarioKind { kTest, kSweep };

struct ScenarioSpec {
  std::string name = "avoid-backward";
  ScenarioKind kind = ScenarioKind::kTest;
  std::string source = "built-in default";  ///< where the spec came from (file name)
  double duration = 8.0;                    ///< s
  std::uint64_t seed = 7;
  Eigen::Vector3d drone_world_p = Eigen::Vector3d(0.0, 0.0, -1.5);  ///< m, W
  double drone_yaw_deg = 0.0;
  /// A goal pose in the world (hover{ goal = … }): the flight computer is given the view of the
  /// targets from there (FlightComputerSettings::goal_view), and the position error is the
  /// distance to it (m, W) instead of the robocentric ‖p − p_h‖.
  bool has_world_goal = false;
  Eigen::Vector3d goal_world_p = Eigen::Vector3d::Zero();
  double goal_yaw_deg = 0.0;
  /// 1 to kMaxTargets; ids 0 and 1 (the first two) are targets i and j.
  std::vector<TargetLayout> targets{{Eigen::Vector3d(2.5, -0.25, -1.5)}, {Eigen::Vector3d(2.5, 0.25, -1.5)}};
  FlightComputerSettings onboard;
  std::vector<ThrowSpec> throws{ThrowSpec{}};
  std::vector<PushSpec> pushes;
  std::vector<SpinSpec> spins;
  PerceptionMode perception = PerceptionMode::kCamera;
  CameraSpec camera;
  ImuSpec imu;
  QuadrotorParams airframe;
  std::string quadrotor_manifest = "assets/quadrotor/manifest.json";  ///< relative to the source tree
  double telemetry_rate_hz = 100.0;
  ExpectationSpec expect;
};

}  // namespace rvs::engine
