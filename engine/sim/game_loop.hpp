// The game loop's inside (engine/sim/ only; the public face is simulation.hpp). One GameLoop owns
// the world of a run — the Bullet world, the plant, the sensors, the collision checker and the
// flight computer behind the onboard door — and steps it one 1 kHz tick at a time through its
// stages, each defined in a file named after it:
//
//   stages/events.cpp    the spec's and the script's events; the actions they take
//   stages/sense.cpp     the camera (rendered or oracle) captures and delivers frames
//   stages/onboard.cpp   the flight computer computes a command at the control rate
//   stages/actuate.cpp   the rate loop and motors turn the command into forces
//   stages/physics.cpp   Bullet steps; the IMU samples the new state
//   stages/collide.cpp   FCL sweeps every ball against the drone's mesh; physics contacts
//
// After the stages the observers record the tick (observers/): expectations, the fault monitor
// and the video; the telemetry recorder writes a row at the telemetry rate.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "engine/assets/asset_manifest.hpp"
#include "engine/collision/collision_checker.hpp"
#include "engine/core/random.hpp"
#include "engine/render/scene_snapshot.hpp"
#include "engine/sensors/imu_model.hpp"
#include "engine/sensors/rgbd_camera.hpp"
#include "engine/sim/expectations.hpp"
#include "engine/sim/commands.hpp"
#include "engine/sim/oracle_camera.hpp"
#include "engine/sim/script_control.hpp"
#include "engine/sim/simulation.hpp"
#include "engine/sim/throw_threat.hpp"
#include "engine/vehicle/quadrotor_plant.hpp"
#include "engine/world/physics_world.hpp"
#include "interface/onboard_computer.hpp"

namespace rvs::engine {

inline constexpr double kPhysicsDt = 1e-3;  ///< s: the tick
inline constexpr int kTargetCollisionId = 1000;  ///< collision ids of the targets start here

/// Ticks between two events of a rate (at least one).
inline int ticks_per(double rate_hz) { return std::max(1, static_cast<int>(std::lround(1.0 / (rate_hz * kPhysicsDt)))); }

/// The flight computer's settings as the scenario configures it.
FlightComputerSettings onboard_settings(const ScenarioSpec& s);

/// A ball touching the drone in Bullet, as the episode began.
struct PhysicsContact {
  double t = 0.0;          ///< s
  int ball_id = 0;
  Eigen::Vector3d world_p = Eigen::Vector3d::Zero();  ///< m, W: on the drone, towards the ball
  double mesh_clearance = 0.0;  ///< m, what the mesh check measured at that step
};

/// A read-only view of one tick, as the observers see it (the telemetry recorder's columns).
struct TickView {
  double t = 0.0;  ///< s
  QuadrotorState quadrotor;
  RobocentricState truth;             ///< the robocentric state of the truth
  const OnboardView* onboard = nullptr;
  RateThrustCommand command;          ///< what the flight controller is tracking
  std::array<double, 4> motors{};     ///< N
  double position_error = 0.0, direction_error = 0.0;  ///< m, rad (0 before the goal)
  double clearance = 0.0, min_clearance = 0.0;          ///< m, now and so far
  bool imu_frozen = false, depth_holes = false;         ///< faults in force
};

class GameLoop {
 public:
  /// World assembly (game_loop.cpp): everything a run needs, reserved so that a tick allocates
  /// nothing.
  explicit GameLoop(const ScenarioSpec& spec);
  void set_script(ScenarioScript* script) { script_ = script; }

  /// One 1 kHz tick: the stages in order, then the observers.
  void step();

  std::int64_t tick() const { return tick_; }
  int control_every() const { return control_every_; }
  int telemetry_every() const { return telemetry_every_; }
  double control_period_ms() const { return control_every_ * kPhysicsDt * 1e3; }

  // ---- what the script sees (script_control.hpp) ------------------------------------------------
  SimulationControl& control() { return control_; }
  double time() const { return tick_ * kPhysicsDt; }
  double duration() const { return spec_.duration; }
  Eigen::Vector3d drone_position() const { return world_.quadrotor_state().world_T_body.translation(); }
  Eigen::Vector3d drone_velocity() const { return world_.quadrotor_state().world_v; }
  Eigen::Isometry3d drone_pose() const { return world_.quadrotor_state().world_T_body; }
  double clearance() const;
  /// A ball's counterfactual (throw_threat.hpp): launched at t past a drone held at world_T_drone,
  /// over the rest of the run, at most the few seconds in which a ball has passed. What a throw's
  /// record says of it, and what the script's preview_throw{} says before it is thrown.
  UndisturbedFlight counterfactual(const BallSpec& ball, double t, const Eigen::Isometry3d& world_T_drone) const;
  /// Numbers an event now and queues its command for the events stage (stages/events.cpp). Throws
  /// std::invalid_argument when it cannot be applied (no free disturbance slot).
  int schedule(const char* kind, const std::string& name, double t_end, Command command);

  // ---- what the run produced (read by LiveRun::finish) ----------------------------------------
  const std::vector<EventRecord>& events() const { return events_; }
  const CollisionChecker& collision() const { return collision_; }
  const std::vector<PhysicsContact>& physics_contacts() const { return physics_contacts_; }
  /// What a collision id is called in the summary: "target 1", or the throw that made the ball
  /// ("ball 'name' (event 2)", "ball of event 3").
  std::string object_name(int collision_id) const;
  /// The event number of the throw that made this ball; 0 for a target.
  int throw_event_of(int collision_id) const;
  /// What the expectations are evaluated on (errors from the goal on, the last event, altitude).
  const ExpectationRecord& record() const { return record_; }
  /// m, the largest true position error over the run (0 before the goal is set).
  double max_position_error() const { return max_error_; }
  /// Every throw with its counterfactual (the miss had the drone stayed at its pose of the throw
  /// instant) and its dodge (observers/expectation_recorder.cpp).
  std::vector<ThrowRecord> throw_records() const;
  /// iMPC solve times from the goal on (µs); the avoid task's split by the controller that flew;
  /// the IBVS law's command times.
  const std::vector<double>& solve_us() const { return solve_us_; }
  const std::vector<double>& avoidance_solve_us() const { return avoidance_solve_us_; }
  const std::vector<double>& recovery_solve_us() const { return recovery_solve_us_; }
  const std::vector<double>& ibvs_us() const { return ibvs_us_; }
  int deadline_misses() const { return deadline_misses_; }
  /// Injected counts (from the sensors) and the onboard response so far.
  FaultReport fault_report() const;
  const std::vector<double>& render_ms() const { return render_ms_; }
  const std::vector<double>& perception_ms() const { return perception_ms_; }
  std::string camera_platform() const { return camera_ ? camera_->platform_description() : std::string(); }

  // ---- observers -------------------------------------------------------------------------------
  /// The telemetry row for now, in the order of telemetry_columns() (observers/telemetry_recorder.cpp).
  void telemetry_row(std::vector<double>* row) const;
  TickView tick_view() const;
  /// What the episode video and the operator window draw now (true poses, onboard status).
  VideoState view_state() const;
  /// Starts the episode video (RunOptions::video).
  void enable_video(const VideoSpec& spec);
  EpisodeVideo* video() { return video_.get(); }
  /// Keeps the last onboard image and its detections (as for the video) for onboard_image().
  void keep_onboard_frames() { keep_frames_ = true; }
  const cv::Mat& onboard_image() const { return video_onboard_; }
  const std::vector<VideoDetection>& onboard_detections() const { return video_detections_; }
  double position_error() const { return true_position_error(); }
  const Model& drone_model() const { return asset_.model; }
  /// Whether target `index` is hidden from the camera at time t (a dropout).
  bool target_hidden(int index, double t) const;

 private:
  // ---- the stages of a tick --------------------------------------------------------------------
  void events_stage(double t);   ///< stages/events.cpp
  void sense_stage(double t);    ///< stages/sense.cpp
  void onboard_stage(double t);  ///< stages/onboard.cpp
  void actuate_stage();          ///< stages/actuate.cpp
  void physics_stage();          ///< stages/physics.cpp
  void collide_stage(double t);  ///< stages/collide.cpp
  void observe();                ///< the observers, after the stages

  // ---- world assembly (game_loop.cpp) -----------------------------------------------------------
  static std::string resolve(const std::string& path);
  static QuadrotorParams airframe(QuadrotorParams p, const Asset& asset);
  static Eigen::Isometry3d body_T_camera(const FlightComputerSettings& s);
  Eigen::Isometry3d start_pose() const;
  // The rendered camera: the ball model is uploaded once; scene_ is refilled each frame.
  void setup_camera();
  // After every other stream: a scenario without faults draws exactly what it drew before.
  void setup_fault_streams();

  // ---- ground truth (game_loop.cpp) -------------------------------------------------------------
  ImuTruth imu_truth() const;
  /// The robocentric state of the truth (beside the estimate's columns).
  RobocentricState true_state() const;
  double true_position_error() const;
  double true_direction_error() const;

  // ---- events (stages/events.cpp) ---------------------------------------------------------------
  void apply_commands();
  void apply(const QueuedCommand& q, const ThrowCommand& c);
  void apply(const QueuedCommand& q, const ForceCommand& c);
  void apply(const QueuedCommand& q, const TorqueCommand& c);
  void apply(const QueuedCommand& q, const SpinCommand& c);
  void apply(const QueuedCommand& q, const DropoutCommand& c);
  void apply(const QueuedCommand& q, const ImuFreezeCommand& c);
  void apply(const QueuedCommand& q, const DepthHolesCommand& c);
  static std::string too_many_disturbances();

  // ---- sense (stages/sense.cpp) -----------------------------------------------------------------
  bool frame_clock_due();
  bool frame_lost();
  bool depth_holes_active() const { return time() < holes_until_ && holes_.fraction > 0.0; }
  DepthHoles active_depth_holes();
  const std::vector<OracleObject>& visible_objects();
  const std::vector<OracleObject>& objects_not_hidden_by_depth_holes();
  void fill_scene();
  int ball_model(double radius);

  // ---- onboard (stages/onboard.cpp) -------------------------------------------------------------
  void record_command_time(double us);
  void monitor_command(const RateThrustCommand& cmd);

  // ---- collide (stages/collide.cpp) -------------------------------------------------------------
  void ball_motions();
  void track_physics_contacts(double t, const Eigen::Isometry3d& world_T_body);

  // ---- observers --------------------------------------------------------------------------------
  void track_errors();                 ///< observers/expectation_recorder.cpp
  void track_sightings();              ///< observers/expectation_recorder.cpp
  void measure_dodge(const ThrowInstant& th, ThrowRecord* r) const;
  void track_estimate_error();         ///< observers/fault_monitor.cpp
  void track_fault_response();
  void keep_for_video(const RgbdFrame& frame);  ///< observers/video_recorder.cpp
  void write_video_frame() { video_->write(view_state(), video_onboard_, video_detections_); }

  // ---- the world --------------------------------------------------------------------------------
  ScenarioSpec spec_;
  Random rng_;
  Asset asset_;
  QuadrotorParams params_;
  PhysicsWorld world_;
  QuadrotorPlant plant_;
  ImuModel imu_;
  OracleCamera oracle_;
  std::unique_ptr<RgbdCamera> camera_;  // null with oracle perception
  CollisionChecker collision_;
  std::unique_ptr<OnboardComputer> onboard_;  // behind the door: only its view is read
  ScenarioScript* script_ = nullptr;
  ScriptControl control_{*this};
  std::int64_t tick_ = 0;
  int control_every_ = 20, telemetry_every_ = 10;
  // The camera's clock: frame k is due at the tick nearest k / rate_hz, so a rate that is no
  // whole number of ticks (60 Hz: 16⅔) keeps its average instead of rounding every period.
  std::int64_t frames_due_ = 0, next_frame_tick_ = 0;
  RateThrustCommand pending_command_;  // the onboard stage's command for the actuate stage
  bool command_due_ = false;

  // Events and disturbances.
  std::vector<EventRecord> events_;
  std::vector<QueuedCommand> pending_;  // asked for this tick, applied at the end of the events stage
  int pending_forces_ = 0, pending_torques_ = 0;
  std::vector<int> thrown_;
  std::map<int, double> ball_radius_;  // thrown ball id → radius (m)
  std::vector<ThrowInstant> throws_;   // every throw as it left the hand, for its counterfactual
  std::vector<double> hidden_until_;   // s, per target: dropouts
  Random drop_rng_{1};
  int frames_dropped_ = 0;
  Random hole_rng_{2};
  DepthHoles holes_;
  double holes_until_ = -1.0, imu_frozen_until_ = -1.0;

  // Sensing.
  std::vector<OracleObject> objects_;
  SceneSnapshot scene_;
  Model ball_asset_;
  std::vector<std::pair<double, int>> ball_models_;  // radius (m) → renderer handle
  std::vector<double> render_ms_, perception_ms_;

  // Collisions.
  std::vector<BallMotion> motions_;
  std::map<int, Eigen::Vector3d> last_ball_p_;
  Eigen::Isometry3d prev_pose_ = Eigen::Isometry3d::Identity();
  std::vector<std::uint8_t> thrown_touching_;     // per thrown ball: in contact with the drone in Bullet now
  std::vector<PhysicsContact> physics_contacts_;  // Bullet contact episodes with a thrown ball

  // What the observers record.
  ExpectationRecord record_;
  double max_error_ = 0.0;
  std::vector<double> solve_us_, avoidance_solve_us_, recovery_solve_us_, ibvs_us_;
  int deadline_misses_ = 0;
  FaultReport faults_;
  std::unique_ptr<EpisodeVideo> video_;  // null without --video
  bool keep_frames_ = false;             // keep the onboard image without a video (rvs view)
  cv::Mat video_onboard_;
  std::vector<VideoDetection> video_detections_;
};

/// The telemetry columns, names with their units, in the order telemetry_row() writes them.
const std::vector<std::string>& telemetry_columns();

/// Throws std::invalid_argument naming the parameter when the spec cannot be run.
void validate(const ScenarioSpec& s);

}  // namespace rvs::engine
