// The onboard flight computer: everything that would run on the drone's companion computer.
// IMU samples and target measurements in, rate/thrust commands out (the flight-computer interface);
// inside, the iterated EKF (estimation/) feeds the iMPC (control/) on the same robocentric model.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <string>

#include "control/ibvs.hpp"
#include "control/impc.hpp"
#include "estimation/filter_health.hpp"
#include "estimation/iterated_ekf.hpp"
#include "flight_computer/gyro_history.hpp"
#include "flight_computer/level_hold.hpp"
#include "flight_computer/imu_sanity.hpp"
#include "flight_computer/onboard_faults.hpp"
#include "interface/onboard_computer.hpp"
#include "interface/onboard_io.hpp"
#include "interface/onboard_settings.hpp"
#include "interface/rgbd_frame.hpp"
#include "perception/perception.hpp"

namespace rvs {

/// Everything the flight computer reports of itself (read-only; its tests read it). What the
/// simulator sees of it is the OnboardView (interface/onboard_computer.hpp).
struct FlightComputerStatus {
  bool initialised = false;
  bool goal_set = false;
  bool obstacle_tracked = false;
  /// Avoid task: the avoidance iMPC flew the last command; false while the hover iMPC flies the
  /// return after a dodge (FlightComputerSettings::recovery).
  bool avoidance_engaged = false;
  /// Avoid task: the hover iMPC flies to a goal just set (the approach before the avoidance iMPC
  /// takes over at the hover point; controller_handover.hpp).
  bool approaching_goal = false;
  EkfStatus last_measurement_status = EkfStatus::kNotInitialised;
  ImpcStatus last_mpc_status = ImpcStatus::kOk;
  /// Estimate in the avoidance layout (parts a task lacks are zero; the obstacle parked far).
  ManifoldState<AvoidLayout> estimate;
  Vec3 gyro_bias = Vec3::Zero(), accel_bias = Vec3::Zero();
  double covariance_trace = 0.0;
  Vec3 p_h = Vec3::Zero();                 ///< goal target position (B)
  Vec3 r_h = Vec3::UnitY();                ///< goal direction (B)
  double position_error = 0.0;             ///< ‖p̂ - p_h‖ (m)
  double direction_error = 0.0;            ///< ‖r̂ ⊟ r_h‖ (rad)
  ImpcResult mpc;                          ///< last solve (iMPC)
  ControlLaw control_law = ControlLaw::kImpc;
  bool ibvs_servoing = false;              ///< IBVS: the last command servoed on the moments
  Vec3 ibvs_feature_error = Vec3::Zero();  ///< IBVS: s − s* (m, virtual frame)
  int measurements_used = 0, measurements_rejected = 0;
  /// The last camera frame's measurements (what perception reported, camera frame C).
  TargetMeasurements last_observations;
  int frames_processed = 0;
  /// Faults met and how the stack responded (onboard_faults.hpp).
  OnboardFaultStatus faults;
};

class FlightComputer final : public OnboardComputer {
 public:
  /// Throws std::invalid_argument naming the parameter when the settings are impossible.
  explicit FlightComputer(const FlightComputerSettings& settings);
  ~FlightComputer() override;
  FlightComputer(const FlightComputer&) = delete;
  FlightComputer& operator=(const FlightComputer&) = delete;

  void on_imu(const ImuSample& imu) override;
  /// Camera-frame observations (ids 0, 1: targets i, j; kObstacleId), stamped with capture time.
  void on_measurements(const TargetMeasurements& z) override;
  /// A camera frame: perception finds and names the balls, then as on_measurements.
  void on_rgbd_frame(const RgbdFrame& frame) override;
  /// One control step (50 Hz): solves the iMPC from the latest estimate. Before the filter and the
  /// goal are ready it commands level hover thrust at power-up, and after a re-initialisation in
  /// flight levels the drone on the gyro (level_hold.hpp).
  RateThrustCommand compute_command(double t) override;
  const OnboardView& view() const override { return view_; }

  const FlightComputerStatus& status() const { return status_; }
  const FlightComputerSettings& settings() const { return settings_; }
  const perception::Perception& perception() const { return perception_; }

  struct Pipeline;  // the task-specific filter and controller

 private:
  FlightComputerSettings settings_;
  FlightComputerStatus status_;
  OnboardView view_;
  TargetMeasurements frame_measurements_;  // what perception made of the last frame
  std::unique_ptr<Pipeline> pipeline_;
  perception::Perception perception_;
  GyroHistory gyro_;  // the camera's rotation between two frames, for the tracker
  LevelHold level_;   // down, from the gyro, while the filter cannot fly
  double last_frame_t_ = -1.0;

  // Fault handling, kept apart from the flight logic above.
  ImuSanity imu_sanity_;
  RateThrustCommand last_command_;  // in force: the IMU replacement across long gaps
  double last_imu_t_ = 0.0;
  void update_fault_status();
  void repair_command(RateThrustCommand* cmd);

  // The simulator's view: refreshed after every call (publish_view), detections after a frame.
  void publish_view();
  void publish_detections(double t_capture);
};

}  // namespace rvs
