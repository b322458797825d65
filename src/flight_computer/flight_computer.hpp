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
#include "flight_computer/controller_presets.hpp"
#include "flight_computer/imu_sanity.hpp"
#include "flight_computer/onboard_faults.hpp"
#include "interface/onboard_io.hpp"
#include "interface/rgbd_frame.hpp"
#include "perception/perception.hpp"

namespace rvs {

enum class Task {
  kHoverOneTarget,   ///< model (1): hold one target; the heading drifts freely
  kHoverTwoTargets,  ///< model (2): hold a target and a direction
  kAvoid,            ///< model (5): hover two targets and dodge a thrown ball
};
const char* to_string(Task task);

/// Which controller flies: the paper's robocentric iMPC, or the image-moment IBVS baseline it is
/// compared with (Sec. IV-A; control/ibvs.hpp). Both read the same filter and perception.
enum class ControlLaw { kImpc, kIbvs };
const char* to_string(ControlLaw law);

/// ImpcSettings::paper_avoid() with N = 20 and the LQR terminal cost (see avoid_mpc below); the
/// paper's weights and limits otherwise. The paper's N = 4 sees 80 ms ahead, too short for the
/// lagging plant to get out of the way; the LQR cost-to-go (computed at the real goal,
/// Impc::set_goal) stands in for the rest of the flight.
///
/// And 64 times the paper's weight on the gravity direction (Q_g = 640 instead of 10): the paper's
/// weights let the dodge tilt the drone 70–80° within 0.2 s, and a dodge that flips loses so much
/// height that it ends near the ground. With the tilt held back the dodge is a move, not a flip;
/// much stiffer and it cannot get out of the way. The measurements behind both choices are in the
/// README ("Why the defaults are what they are").
inline ImpcSettings rvs_avoid_settings() {
  ImpcSettings s = ImpcSettings::paper_avoid();
  s.horizon = 20;
  s.terminal = ImpcSettings::Terminal::kLqr;
  s.Q.g = Vec2(640.0, 640.0);
  s.P_N = s.Q;
  return s;
}

struct FlightComputerSettings {
  Task task = Task::kAvoid;
  /// Which preset the controller settings below started from (controller_presets.hpp); the defaults
  /// are rvs's. Keys set after a preset may change them.
  ControllerPreset preset = ControllerPreset::kRvs;
  ImpcSettings hover_mpc = ImpcSettings::paper_hover();  ///< used by the hover tasks
  /// Used by kAvoid: the paper's avoidance weights and limits with N = 20 and the LQR terminal
  /// cost. With the paper's N = 4 (80 ms) the full simulation — 30 ms motor lag, a real rate loop —
  /// saturates the rates for the whole dodge and tumbles the drone into the ground; the longer
  /// horizon sees the attitude it is building up (the solver makes it affordable).
  ImpcSettings avoid_mpc = rvs_avoid_settings();
  EkfSettings ekf;
  /// p_h = p0 + hover_offset (body, m): the paper's excitation is -0.5 e1.
  Vec3 hover_offset = Vec3(-0.5, 0.0, 0.0);
  /// The goal is taken from the estimate this long after the filter initialised (s), once the
  /// velocity estimate has settled.
  double goal_delay = 0.3;
  /// The iMPC's model assumes the body rate follows the command at once; the flight controller and
  /// the motors need tens of milliseconds. The solve therefore starts from the estimate predicted
  /// this far ahead with the command in force (0: off). Off by default: the hover limit cycle it
  /// once damped came from an LQR terminal cost computed for the wrong goal (fixed in
  /// Impc::set_goal); since then 30 ms changes the oracle hover error after 4 s by < 1 mm and the
  /// six-seed dodge from 6/6 without contact, 6/6 airborne to 6/6, 4/6.
  double actuation_delay = 0.0;  ///< s
  /// Avoid task: who flies the return after a dodge. kHover: once the tracked ball moves away from
  /// the drone, the hover iMPC (hover_mpc, on the same estimate and goal) flies until a ball
  /// approaches again; the avoidance iMPC flies the hover before the first ball and every dodge.
  /// kAvoid: the avoidance iMPC flies throughout, as in the paper. Why the default is kHover: with
  /// N = 20 and the LQR terminal, the avoidance weights (v: 30, 5, 5; rates ±7 rad/s, thrust down to
  /// 2 m/s²) turn a 1-2 m error after a dodge into bang-bang rate commands, the targets leave the
  /// image and the drone flies off. The recovery iMPC is hover_mpc with the avoidance thrust range
  /// and a higher tilt weight (flight_computer.cpp, recovery_settings). The hover iMPC takes over
  /// only after a dodge, not before the first ball: a dodge must start from the avoidance iMPC's
  /// own hover. Measurements: README, "Why the defaults are what they are".
  enum class Recovery { kHover, kAvoid } recovery = Recovery::kHover;
  /// Camera extrinsic (DESIGN §3): camera z → body x, camera x → body y; 0.10 m ahead of the CoM.
  Mat3 body_R_camera = (Mat3() << 0, 0, 1, 1, 0, 0, 0, 1, 0).finished();
  Vec3 body_p_camera = Vec3(0.10, 0.0, 0.0);
  /// Ball detection and identities for RgbdFrames.
  perception::PerceptionSettings perception;
  /// Static targets in the layout, which perception holds (0: what the task needs, 1 or 2). The
  /// filter and the iMPC use targets i and j (ids 0, 1); the IBVS baseline uses them all.
  int targets = 0;
  ControlLaw control_law = ControlLaw::kImpc;
  /// The IBVS baseline (control_law = kIbvs; task hover). Its bounds are set to hover_mpc's.
  IbvsSettings ibvs;
  /// A taught goal: the targets' positions in B at the goal pose, level (ids 0 … goal_view_count-1).
  /// When given, the goal is this view (p_h = target i, r_h towards target j; IBVS: its image
  /// moments) instead of the first estimate plus hover_offset.
  std::array<Vec3, kMaxTargets> goal_view{};
  int goal_view_count = 0;
  /// Fault handling: which IMU samples are not trusted, when the filter has diverged.
  ImuSanitySettings imu_sanity;
  FilterHealthSettings filter_health;
  /// No measurement accepted for this long: the stack is flying on IMU prediction alone (s).
  double prediction_only_after = 0.1;
  /// Empty when usable; otherwise a message naming the parameter.
  std::string validate() const;
  /// The iMPC settings of the task flown (avoid_mpc for kAvoid, else hover_mpc): its rate, bounds.
  const ImpcSettings& task_mpc() const { return task == Task::kAvoid ? avoid_mpc : hover_mpc; }
  ImpcSettings& task_mpc() { return task == Task::kAvoid ? avoid_mpc : hover_mpc; }
};

/// The avoid task's recovery iMPC (FlightComputerSettings::recovery = kHover): the hover task's
/// controller with the avoidance thrust range and a stiffer tilt weight (flight_computer.cpp).
ImpcSettings recovery_mpc_settings(const FlightComputerSettings& s);

/// What the onboard side reports for telemetry (read-only).
struct FlightComputerStatus {
  bool initialised = false;
  bool goal_set = false;
  bool obstacle_tracked = false;
  /// Avoid task: the avoidance iMPC flew the last command; false while the hover iMPC flies the
  /// return after a dodge (FlightComputerSettings::recovery).
  bool avoidance_engaged = false;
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

class FlightComputer {
 public:
  /// Throws std::invalid_argument naming the parameter when the settings are impossible.
  explicit FlightComputer(const FlightComputerSettings& settings);
  ~FlightComputer();
  FlightComputer(const FlightComputer&) = delete;
  FlightComputer& operator=(const FlightComputer&) = delete;

  void on_imu(const ImuSample& imu);
  /// Camera-frame observations (ids 0, 1: targets i, j; 2: obstacle), stamped with capture time.
  void on_measurements(const TargetMeasurements& z);
  /// A camera frame: perception finds and names the balls, then as on_measurements.
  void on_rgbd_frame(const RgbdFrame& frame);
  /// One control step (50 Hz): solves the iMPC from the latest estimate. Before the filter and the
  /// goal are ready it commands level hover thrust.
  RateThrustCommand compute_command(double t);

  const FlightComputerStatus& status() const { return status_; }
  const FlightComputerSettings& settings() const { return settings_; }

  struct Pipeline;  // the task-specific filter and controller

 private:
  FlightComputerSettings settings_;
  FlightComputerStatus status_;
  std::unique_ptr<Pipeline> pipeline_;
  perception::Perception perception_;
  // Recent gyro samples (t, bias-corrected ω in B) for the camera's rotation between two frames.
  static constexpr int kGyroHistory = 128;  // 0.32 s at 400 Hz: several frame periods
  std::array<std::pair<double, Vec3>, kGyroHistory> gyro_{};
  int gyro_count_ = 0, gyro_next_ = 0;
  double last_frame_t_ = -1.0;
  Eigen::Isometry3d camera_motion(double t_before, double t_now) const;

  // Fault handling, kept apart from the flight logic above.
  ImuSanity imu_sanity_;
  RateThrustCommand last_command_;  // in force: the IMU replacement across long gaps
  double last_imu_t_ = 0.0;
  void update_fault_status();
  void repair_command(RateThrustCommand* cmd);

 public:
  const perception::Perception& perception() const { return perception_; }
};

}  // namespace rvs
