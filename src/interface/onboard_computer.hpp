// The door itself: the onboard computer as the simulator sees it. Sensor data goes in (IMU samples,
// RGB-D frames or target measurements), a rate/thrust command comes out at the control rate, and
// what the simulator may show or record of the onboard side is one read-only OnboardView. The
// simulator constructs the computer through make_onboard_computer() and never sees what is behind
// it (flight_computer/ is one implementation).
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>

#include "interface/onboard_io.hpp"
#include "interface/onboard_settings.hpp"
#include "interface/rgbd_frame.hpp"

namespace rvs {

/// The robocentric state (paper Sec. II) as plain vectors in the body frame B: target i's position
/// p, the velocity v, gravity g, the target direction r, and the obstacle's position and velocity.
struct RobocentricState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();      ///< m
  Eigen::Vector3d v = Eigen::Vector3d::Zero();      ///< m/s
  Eigen::Vector3d g = Eigen::Vector3d::Zero();      ///< m/s²
  Eigen::Vector3d r = Eigen::Vector3d::UnitY();     ///< unit
  Eigen::Vector3d p_obs = kParkedObstacle;          ///< m; kParkedObstacle when there is none
  Eigen::Vector3d v_obs = Eigen::Vector3d::Zero();  ///< m/s, relative to the drone
};

/// How the onboard stack is flying, most degraded first when several apply.
enum class OnboardMode {
  kNominal = 0,
  kPredictionOnly = 1,   ///< no measurement accepted for longer than a few frames: IMU prediction alone
  kDegradedImu = 2,      ///< IMU samples are being replaced (the IMU sanity check)
  kReinitialising = 3,   ///< the filter was declared diverged and waits for measurements to start again
  kAcquiring = 4,        ///< not initialised yet (power-up)
};
const char* to_string(OnboardMode mode);

/// IMU samples the onboard side did not trust, by why.
struct ImuSanityCounts {
  int non_finite = 0, saturated = 0, spikes = 0, frozen = 0;
  int replaced_by_command = 0;  ///< of those, bridged by the commands (long gaps)
  int total() const { return non_finite + saturated + spikes + frozen; }
};

/// A ball perception found in the last camera frame, and the identity the tracker gave it.
struct OnboardDetection {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  ///< centre (px, OpenCV convention)
  double radius_px = 0.0;
  bool has_depth = false;  ///< enough depth in the disc to place it in 3-D
  int id = -1;             ///< 0 … kMaxTargets-1: a target; kObstacleId; -1: not identified
};

/// What the simulator may show or record of the onboard side (telemetry, video, summary, the
/// operator window). Updated by every call into the computer; plain values, no allocation.
struct OnboardView {
  bool initialised = false;       ///< the filter runs
  bool goal_set = false;          ///< the hover goal (p_h, r_h) is set and a controller flies
  bool obstacle_tracked = false;  ///< the filter tracks a ball
  /// Avoid task: the avoidance iMPC flew the last command; false while the hover iMPC flies the
  /// return after a dodge (FlightComputerSettings::recovery).
  bool avoidance_engaged = false;
  /// Avoid task: the hover iMPC flies to a goal just set, before the avoidance iMPC takes over.
  bool approaching_goal = false;
  RobocentricState estimate;      ///< the filter's (parts a task lacks are zero; no ball: parked)
  double covariance_trace = 0.0;
  Eigen::Vector3d p_h = Eigen::Vector3d::Zero();   ///< goal target position (m, B)
  Eigen::Vector3d r_h = Eigen::Vector3d::UnitY();  ///< goal target direction (B)
  /// The last iMPC solve: Gauss–Newton iterations, QP iterations, nonlinear cost (13).
  int solver_iterations = 0, qp_iterations = 0;
  double solver_cost = 0.0;
  /// What the last camera frame (or oracle delivery) showed, in C.
  TargetMeasurements last_observations;
  int frames_processed = 0;
  int measurements_rejected = 0;
  // Faults and the response.
  OnboardMode mode = OnboardMode::kAcquiring;
  int filter_resets = 0;
  const char* last_reset_reason = "none";  ///< a static string
  double mean_nis = 0.0;                   ///< windowed mean NIS / dof of the accepted updates
  ImuSanityCounts imu_rejected;
  int commands_repaired = 0;               ///< commands that were not finite or out of bounds
  /// The last RGB-D frame's detections (camera perception; the first detection_count are valid).
  static constexpr int kMaxDetections = 16;
  std::array<OnboardDetection, kMaxDetections> detections{};
  int detection_count = 0;
};

class OnboardComputer {
 public:
  virtual ~OnboardComputer() = default;
  virtual void on_imu(const ImuSample& imu) = 0;
  /// Camera-frame observations (ids: kMaxTargets targets, kObstacleId), stamped with capture time.
  virtual void on_measurements(const TargetMeasurements& z) = 0;
  /// A camera frame: perception finds and names the balls, then as on_measurements.
  virtual void on_rgbd_frame(const RgbdFrame& frame) = 0;
  /// One control step (the task's control rate).
  virtual RateThrustCommand compute_command(double t) = 0;
  virtual const OnboardView& view() const = 0;
};

/// The onboard computer rvs flies (flight_computer/). Throws std::invalid_argument naming the
/// parameter when the settings are impossible.
std::unique_ptr<OnboardComputer> make_onboard_computer(const FlightComputerSettings& settings);

}  // namespace rvs
