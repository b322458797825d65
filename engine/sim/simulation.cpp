// The game loop (see simulation.hpp): builds the world, the plant, the sensors, the collision
// checker and the onboard flight computer from a ScenarioSpec, then steps them on one schedule.
#include "engine/sim/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "engine/assets/asset_manifest.hpp"
#include "engine/collision/collision_checker.hpp"
#include "engine/core/random.hpp"
#include "engine/core/statistics.hpp"
#include "engine/sensors/imu_model.hpp"
#include "engine/sensors/rgbd_camera.hpp"
#include "engine/sim/ballistics.hpp"
#include "engine/sim/expectations.hpp"
#include "engine/sim/oracle_camera.hpp"
#include "engine/sim/telemetry.hpp"
#include "engine/sim/throw_threat.hpp"
#include "engine/vehicle/quadrotor_plant.hpp"
#include "engine/world/physics_world.hpp"
#include "manifold/so3.hpp"

namespace rvs::engine {
namespace {

constexpr double kPhysicsDt = 1e-3;
constexpr int kTargetCollisionId = 1000;

int ticks_per(double rate_hz) { return std::max(1, static_cast<int>(std::lround(1.0 / (rate_hz * kPhysicsDt)))); }

// The flight computer's settings as the scenario configures it: it holds every target of the
// layout, knows its IMU's range, and with a world goal it is taught the view of the targets from
// there (level, its yaw).
FlightComputerSettings onboard_settings(const ScenarioSpec& s) {
  FlightComputerSettings fc = s.onboard;
  fc.targets = static_cast<int>(s.targets.size());
  // The IMU driver knows the full scale it configured: the flight computer's saturation test uses it.
  fc.imu_sanity.gyro_range = s.imu.gyro_range;
  fc.imu_sanity.accel_range = s.imu.accel_range;
  if (s.has_world_goal) {
    const Eigen::Matrix3d world_R_goal = so3::Exp(Eigen::Vector3d(0.0, 0.0, s.goal_yaw_deg * M_PI / 180.0));
    fc.goal_view_count = std::min(fc.targets, kMaxTargets);
    for (int k = 0; k < fc.goal_view_count; ++k) fc.goal_view[k] = world_R_goal.transpose() * (s.targets[k].world_p - s.goal_world_p);
  }
  return fc;
}

void validate(const ScenarioSpec& s) {
  std::ostringstream err;
  if (!(s.duration > 0.0) || !std::isfinite(s.duration)) err << "duration = " << s.duration << " s: must be positive";
  else if (s.targets.empty() || s.targets.size() > static_cast<std::size_t>(kMaxTargets))
    err << "targets: " << s.targets.size() << " given, need 1 to " << kMaxTargets;
  else if (s.onboard.task == Task::kHoverOneTarget && s.targets.size() != 1)
    err << "task " << to_string(s.onboard.task) << " needs one target (got " << s.targets.size() << ")";
  else if (s.onboard.task != Task::kHoverOneTarget && s.targets.size() < 2)
    err << "task " << to_string(s.onboard.task) << " needs two or more targets (got " << s.targets.size() << ")";
  else if (s.has_world_goal && (!s.goal_world_p.allFinite() || s.goal_world_p.z() >= 0.0))
    err << "goal position must be finite and above the ground (z < 0 in NED)";
  else if (!s.drone_world_p.allFinite() || s.drone_world_p.z() >= 0.0)
    err << "drone position must be finite and above the ground (z < 0 in NED)";
  else if (!(s.camera.rate_hz > 0.0) || !(s.camera.latency >= 0.0)) err << "camera rate must be positive and latency non-negative";
  else if (!(s.telemetry_rate_hz > 0.0)) err << "telemetry rate must be positive";
  for (const auto& t : s.throws) {
    if (!err.str().empty()) break;
    if (!(t.t >= 0.0) || !t.world_from.allFinite() || (t.at_drone && !(t.speed > 0.0)))
      err << "throw at t = " << t.t << ": needs a time >= 0, a finite launch point and a positive speed";
  }
  if (!err.str().empty()) throw std::invalid_argument("scenario '" + s.name + "': " + err.str());
  if (std::string e = onboard_settings(s).validate(); !e.empty()) throw std::invalid_argument("scenario '" + s.name + "': " + e);
}

const std::vector<std::string>& telemetry_columns() {
  static const std::vector<std::string> columns = {
      "t_s",
      "world_x_m", "world_y_m", "world_z_m", "world_vx_mps", "world_vy_mps", "world_vz_mps",
      "qw", "qx", "qy", "qz", "body_rate_x_radps", "body_rate_y_radps", "body_rate_z_radps",
      "true_p_x_m", "true_p_y_m", "true_p_z_m", "true_v_x_mps", "true_v_y_mps", "true_v_z_mps",
      "true_g_x_mps2", "true_g_y_mps2", "true_g_z_mps2", "true_r_x", "true_r_y", "true_r_z",
      "true_p_obs_x_m", "true_p_obs_y_m", "true_p_obs_z_m",
      "est_p_x_m", "est_p_y_m", "est_p_z_m", "est_v_x_mps", "est_v_y_mps", "est_v_z_mps",
      "est_g_x_mps2", "est_g_y_mps2", "est_g_z_mps2", "est_r_x", "est_r_y", "est_r_z",
      "est_p_obs_x_m", "est_p_obs_y_m", "est_p_obs_z_m", "est_cov_trace",
      "cmd_rate_x_radps", "cmd_rate_y_radps", "cmd_rate_z_radps", "cmd_thrust_mps2",
      "motor_0_N", "motor_1_N", "motor_2_N", "motor_3_N",
      "true_position_error_m", "true_direction_error_rad", "clearance_m", "min_clearance_m",
      "impc_iterations", "impc_qp_iterations", "impc_cost", "obstacle_tracked",
      "p_h_x_m", "p_h_y_m", "p_h_z_m", "targets_seen", "obstacle_seen",
      // Faults (issue 9): the onboard mode (OnboardMode: 0 nominal, 1 prediction-only, 2 degraded
      // IMU, 3 re-initialising, 4 acquiring), filter re-initialisations and replaced IMU samples so
      // far, the windowed mean NIS / dof, and whether an IMU freeze / depth holes are in force.
      "onboard_mode", "filter_resets", "imu_rejected", "mean_nis", "imu_frozen", "depth_holes",
      // Avoid task: 1 while the avoidance iMPC flies (hover before the first ball, every dodge), 0
      // while the hover recovery flies the return after a dodge (FlightComputerSettings::recovery).
      "avoidance_engaged"};
  return columns;
}

}  // namespace

/// A ball touching the drone in Bullet, as the episode began.
struct PhysicsContact {
  double t = 0.0;          ///< s
  int ball_id = 0;
  Eigen::Vector3d world_p = Eigen::Vector3d::Zero();  ///< m, W: on the drone, towards the ball
  double mesh_clearance = 0.0;  ///< m, what the mesh check measured at that step
};

class Simulation final : public SimulationControl {
 public:
  explicit Simulation(const ScenarioSpec& spec)
      : spec_(spec), rng_(spec.seed), asset_(load_asset(resolve(spec.quadrotor_manifest))),
        params_(airframe(spec.airframe, asset_)), world_(WorldSpec{}), plant_(params_, rng_.fork()),
        imu_(spec.imu, rng_.fork()), oracle_(spec.camera, body_T_camera(spec.onboard), rng_.fork()),
        collision_(asset_.model), onboard_(onboard_settings(spec)) {
    const Eigen::Isometry3d start = start_pose();
    QuadrotorBodySpec body = quadrotor_body_spec(params_, hull_points_from_model(asset_.model), start);
    body.hull_parts = hull_parts_from_model(asset_.model);  // contacts follow the mesh, as FCL's do
    world_.add_quadrotor(body);
    for (std::size_t i = 0; i < spec_.targets.size(); ++i) {
      TargetSpec t;
      t.world_p = spec_.targets[i].world_p;
      t.radius = spec_.targets[i].radius;
      world_.add_target(t);
      collision_.add_ball(kTargetCollisionId + static_cast<int>(i), t.radius);
    }
    plant_.reset(spec_.imu.world_gravity.norm());
    imu_.reset(imu_truth());
    camera_every_ = ticks_per(spec_.camera.rate_hz);
    control_every_ = ticks_per(1.0 / spec_.onboard.task_mpc().dt);
    telemetry_every_ = ticks_per(spec_.telemetry_rate_hz);
    const auto solves = static_cast<std::size_t>(spec_.duration * 1000.0 / control_every_) + 16;
    solve_us_.reserve(solves);
    avoidance_solve_us_.reserve(solves);
    recovery_solve_us_.reserve(solves);
    ibvs_us_.reserve(solves);
    const auto rows = static_cast<std::size_t>(spec_.duration * spec_.telemetry_rate_hz) + 16;
    record_.position_error.reserve(rows);
    record_.direction_error.reserve(rows);
    record_.world_position.reserve(rows);
    record_.speed.reserve(rows);
    record_.estimate_error.reserve(solves);
    throws_.reserve(16);
    thrown_touching_.reserve(16);
    physics_contacts_.reserve(64);
    objects_.reserve(spec_.targets.size() + 4);
    motions_.reserve(spec_.targets.size() + 8);
    prev_pose_ = start;
    if (spec_.perception == PerceptionMode::kCamera) setup_camera();
    drop_rng_ = rng_.fork();  // last, so that other streams do not change with it
    setup_fault_streams();
  }

  /// One 1 kHz tick.
  void step() {
    const double t = tick_ * kPhysicsDt;
    fire_events(t);
    sense(t);
    if (tick_ % control_every_ == 0) {
      const auto start = std::chrono::steady_clock::now();
      const RateThrustCommand cmd = onboard_.compute_command(t);
      const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
      record_command_time(us);
      monitor_command(cmd);
      plant_.set_command(cmd);
    }
    plant_.step(&world_);
    world_.step();
    ++tick_;
    const double t_next = tick_ * kPhysicsDt;
    ImuSample sample;
    if (imu_.step(imu_truth(), &sample)) onboard_.on_imu(sample);
    const Eigen::Isometry3d pose = world_.quadrotor_state().world_T_body;
    ball_motions();
    collision_.step(t, t_next, prev_pose_, pose, motions_);
    track_physics_contacts(t_next, pose);
    prev_pose_ = pose;
    track_errors();
    track_fault_response();
    if (video_ && video_->due(time())) write_video_frame();
  }

  std::int64_t tick() const { return tick_; }
  int telemetry_every() const { return telemetry_every_; }
  /// What the expectations are evaluated on (errors from the goal on, the last event, altitude).
  const ExpectationRecord& record() const { return record_; }
  /// iMPC solve times from the goal on (µs); the avoid task's split by the controller that flew;
  /// the IBVS law's command times.
  const std::vector<double>& solve_us() const { return solve_us_; }
  const std::vector<double>& avoidance_solve_us() const { return avoidance_solve_us_; }
  const std::vector<double>& recovery_solve_us() const { return recovery_solve_us_; }
  const std::vector<double>& ibvs_us() const { return ibvs_us_; }
  int deadline_misses() const { return deadline_misses_; }
  double control_period_ms() const { return control_every_ * kPhysicsDt * 1e3; }
  const CollisionChecker& collision() const { return collision_; }
  const std::vector<PhysicsContact>& physics_contacts() const { return physics_contacts_; }
  const FlightComputer& onboard() const { return onboard_; }
  /// Every throw with its counterfactual: the miss had the drone stayed at its pose of the throw
  /// instant, over the rest of the run (at most a few seconds: a ball has passed by then).
  std::vector<ThrowRecord> throw_records() const {
    constexpr double kLongestFlight = 4.0;  // s
    std::vector<ThrowRecord> out;
    for (const ThrowInstant& th : throws_) {
      const double horizon = std::min(kLongestFlight, spec_.duration - th.t);
      ThrowRecord r;
      r.event = th.event;
      r.name = th.name;
      r.t = th.t;
      r.speed_mps = th.ball.world_v.norm();
      r.undisturbed_miss_m = undisturbed_miss(th, asset_.model, spec_.targets, horizon);
      measure_dodge(th, &r);
      out.push_back(r);
    }
    return out;
  }

  // The peak displacement from the throw-instant position in the window after the throw.
  void measure_dodge(const ThrowInstant& th, ThrowRecord* r) const {
    const Eigen::Vector3d p0 = th.world_T_drone.translation();
    for (std::size_t i = 0; i < record_.world_position.size(); ++i) {
      const double t = record_.position_error[i].first;
      if (t < th.t || t > th.t + ThrowRecord::kDodgeWindow) continue;
      const Eigen::Vector3d d = record_.world_position[i] - p0;
      if (d.norm() > r->dodge_world_m.norm()) r->dodge_world_m = d;
    }
    r->dodge_body_m = th.world_T_drone.linear().transpose() * r->dodge_world_m;
    static const char* kDirections[3][2] = {{"forward", "backward"}, {"right", "left"}, {"down", "up"}};
    Eigen::Index axis = 0;
    r->dodge_body_m.cwiseAbs().maxCoeff(&axis);
    r->dodge_direction = r->dodge_world_m.norm() > 0.0 ? kDirections[axis][r->dodge_body_m[axis] < 0.0] : "none";
  }
  /// m, the largest true position error over the run (0 before the goal is set).
  double max_position_error() const { return max_error_; }

  /// The telemetry row for now.
  void telemetry_row(std::vector<double>* row) const {
    row->clear();
    const QuadrotorState q = world_.quadrotor_state();
    const Eigen::Matrix3d R = q.world_T_body.linear();
    const Eigen::Quaterniond quat(R);
    const auto truth = true_state();
    const auto& st = onboard_.status();
    auto push3 = [&](const Eigen::Vector3d& v) { row->insert(row->end(), {v.x(), v.y(), v.z()}); };
    row->push_back(time());
    push3(q.world_T_body.translation());
    push3(q.world_v);
    row->insert(row->end(), {quat.w(), quat.x(), quat.y(), quat.z()});
    push3(q.body_rate);
    for (Part p : {Part::kP, Part::kV, Part::kG, Part::kR, Part::kPObs}) push3(truth[p]);
    for (Part p : {Part::kP, Part::kV, Part::kG, Part::kR, Part::kPObs}) push3(st.estimate[p]);
    row->push_back(st.covariance_trace);
    const RateThrustCommand& cmd = plant_.command();
    push3(cmd.body_rate);
    row->push_back(cmd.thrust_acc);
    for (double f : plant_.motor_thrusts()) row->push_back(f);
    row->push_back(true_position_error());
    row->push_back(true_direction_error());
    double clearance = 1e9;
    for (const auto& b : collision_.balls()) clearance = std::min(clearance, b.clearance);
    row->push_back(clearance);
    row->push_back(collision_.min_clearance());
    row->push_back(st.mpc.iterations);
    row->push_back(st.mpc.qp_iterations);
    row->push_back(st.mpc.cost);
    row->push_back(st.obstacle_tracked ? 1.0 : 0.0);
    push3(st.p_h);
    // What the last delivered frame showed (camera or oracle): targets measured, obstacle measured.
    int targets_seen = 0, obstacle_seen = 0;
    for (int i = 0; i < st.last_observations.count; ++i) {
      const int id = st.last_observations.observations[i].id;
      targets_seen += id >= 0 && id < kMaxTargets;
      obstacle_seen += id == kObstacleId;
    }
    row->push_back(targets_seen);
    row->push_back(obstacle_seen);
    fault_columns(row);
  }

 private:
  static std::string resolve(const std::string& path) {
    if (std::filesystem::path(path).is_absolute() || std::filesystem::exists(path)) return path;
    return std::string(RVS_SOURCE_DIR) + "/" + path;
  }
  static QuadrotorParams airframe(QuadrotorParams p, const Asset& asset) {
    p.mass = asset.mass.mass_kg;  // the manifest is the source of mass properties
    p.inertia = asset.mass.inertia_kg_m2;
    return p;
  }
  static Eigen::Isometry3d body_T_camera(const FlightComputerSettings& s) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = s.body_R_camera;
    T.translation() = s.body_p_camera;
    return T;
  }
  Eigen::Isometry3d start_pose() const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = so3::Exp(Eigen::Vector3d(0.0, 0.0, spec_.drone_yaw_deg * M_PI / 180.0));
    T.translation() = spec_.drone_world_p;
    return T;
  }
  // The rendered camera: the ball model is uploaded once; scene_ is refilled each frame.
  void setup_camera() {
    camera_ = std::make_unique<RgbdCamera>(spec_.camera, body_T_camera(spec_.onboard), rng_.fork());
    ball_asset_ = load_asset(resolve("assets/ball/manifest.json")).model;
    scene_.items.reserve(spec_.targets.size() + 8);
    const auto frames = static_cast<std::size_t>(spec_.duration * spec_.camera.rate_hz) + 4;
    render_ms_.reserve(frames);
    perception_ms_.reserve(frames);
  }

  // Perception at the camera rate: capture now, deliver after the latency (DESIGN §6).
  void sense(double t) {
    const bool frame_due = tick_ % camera_every_ == 0 && !frame_lost();
    if (!camera_) {
      if (frame_due) oracle_.capture(t, world_.quadrotor_state().world_T_body, objects_behind_depth_holes());
      TargetMeasurements z;
      while (oracle_.deliver(t, &z)) onboard_.on_measurements(z);
      return;
    }
    if (frame_due) {
      fill_scene();
      camera_->capture(t, world_.quadrotor_state().world_T_body, &scene_, active_depth_holes());
    }
    while (const RgbdFrame* frame = camera_->deliver(t)) {
      render_ms_.push_back(camera_->last_render_ms());
      const auto start = std::chrono::steady_clock::now();
      onboard_.on_rgbd_frame(*frame);
      perception_ms_.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
      if (video_ || keep_frames_) keep_for_video(*frame);
    }
  }

  // A frame drop (CameraSpec::frame_drop): the frame due now never reaches the flight computer.
  bool frame_lost() {
    if (!(spec_.camera.frame_drop > 0.0)) return false;
    const bool lost = drop_rng_.uniform(0.0, 1.0) < spec_.camera.frame_drop;
    frames_dropped_ += lost;
    return lost;
  }

  // ---- faults (issue 9): injection and the onboard response, apart from the flight code ----------

  // After every other stream: a scenario without faults draws exactly what it drew before.
  void setup_fault_streams() {
    imu_.set_fault_stream(rng_.fork());
    hole_rng_ = rng_.fork();
    if (camera_) camera_->set_fault_stream(hole_rng_.fork());
    faults_.filter_resets.reserve(64);  // nothing is allocated while stepping
  }

  bool depth_holes_active() const { return time() < holes_until_ && holes_.fraction > 0.0; }
  DepthHoles active_depth_holes() {
    if (!depth_holes_active()) return {};
    ++faults_.depth_hole_frames;
    return holes_;
  }
  // Oracle perception has no depth image: a hole over an object loses it, with the probability
  // that a block is missing.
  const std::vector<OracleObject>& objects_behind_depth_holes() {
    visible_objects();
    if (!depth_holes_active()) return objects_;
    ++faults_.depth_hole_frames;
    std::size_t kept = 0;
    for (std::size_t i = 0; i < objects_.size(); ++i) {
      if (!(hole_rng_.uniform() < holes_.fraction)) objects_[kept++] = objects_[i];
    }
    objects_.resize(kept);
    return objects_;
  }

  // What the flight controller receives must be finite and inside the task's bounds.
  void monitor_command(const RateThrustCommand& cmd) {
    const ImpcSettings& mpc = spec_.onboard.task_mpc();
    const Vec4 u(cmd.body_rate.x(), cmd.body_rate.y(), cmd.body_rate.z(), cmd.thrust_acc);
    ++faults_.commands;
    if (!u.allFinite()) {
      ++faults_.commands_non_finite;
      return;
    }
    constexpr double kSlack = 1e-9;  // bounds are compared in doubles
    faults_.commands_out_of_bounds += ((u - mpc.u_min).array() < -kSlack).any() || ((u - mpc.u_max).array() > kSlack).any();
    faults_.max_abs_command = faults_.max_abs_command.cwiseMax(u.cwiseAbs());
    track_estimate_error();
  }

  // ‖p̂ − p‖ right after a command: the estimate was just exported (at the newest IMU sample, at
  // most 3 ms old), so this is the filter's error, not the 50 Hz export's lag behind a pitching
  // drone (ω × p is 8 m/s at 3 rad/s and 2.5 m).
  void track_estimate_error() {
    auto& track = record_.estimate_error;
    if (!onboard_.status().initialised || track.size() == track.capacity()) return;
    const double e = (Vec3(onboard_.status().estimate[Part::kP]) - Vec3(true_state()[Part::kP])).norm();
    track.emplace_back(time(), e);
    faults_.max_estimate_error_m = std::max(faults_.max_estimate_error_m, e);
  }

  // Per tick: time in each degraded mode, and each re-initialisation with how long it took to fly
  // on the new filter again.
  void track_fault_response() {
    const OnboardFaultStatus& f = onboard_.status().faults;
    if (f.mode == OnboardMode::kPredictionOnly) faults_.prediction_only_s += kPhysicsDt;
    if (f.mode == OnboardMode::kDegradedImu) faults_.degraded_imu_s += kPhysicsDt;
    if (f.mode == OnboardMode::kReinitialising) faults_.reinitialising_s += kPhysicsDt;
    faults_.max_mean_nis = std::max(faults_.max_mean_nis, f.mean_nis);
    if (f.filter_resets > faults_.filter_reset_count) {
      faults_.filter_reset_count = f.filter_resets;
      if (faults_.filter_resets.size() < faults_.filter_resets.capacity()) {
        faults_.filter_resets.push_back({time(), to_string(f.last_reset_reason), -1.0});
      }
    }
    if (!faults_.filter_resets.empty() && faults_.filter_resets.back().recovered_after < 0.0 &&
        f.mode != OnboardMode::kReinitialising && onboard_.status().initialised) {
      faults_.filter_resets.back().recovered_after = time() - faults_.filter_resets.back().t;
    }
  }

  void fault_columns(std::vector<double>* row) const {
    const OnboardFaultStatus& f = onboard_.status().faults;
    row->push_back(static_cast<double>(static_cast<int>(f.mode)));
    row->push_back(f.filter_resets);
    row->push_back(f.imu_rejected.total());
    row->push_back(f.mean_nis);
    row->push_back(time() < imu_frozen_until_ ? 1.0 : 0.0);
    row->push_back(depth_holes_active() ? 1.0 : 0.0);
    row->push_back(onboard_.status().avoidance_engaged ? 1.0 : 0.0);  // not a fault; the last column
  }

 public:
  /// Injected counts (from the sensors) and the onboard response so far.
  FaultReport fault_report() const {
    FaultReport r = faults_;
    r.frames_dropped = frames_dropped_;
    r.imu_spikes = imu_.spikes_injected();
    r.imu_saturated = imu_.saturated_samples();
    r.imu_frozen = imu_.frozen_samples();
    const FlightComputerStatus& st = onboard_.status();
    r.frames_processed = st.frames_processed;
    r.measurements_rejected = st.measurements_rejected;
    r.imu_rejected = st.faults.imu_rejected;
    r.commands_repaired = st.faults.commands_repaired;
    return r;
  }

  int imu_freeze(double duration, const std::string& name) override {
    imu_frozen_until_ = std::max(imu_frozen_until_, time() + duration);
    imu_.freeze_until(imu_frozen_until_);
    return record_event("imu_freeze", name, time() + duration);
  }

  int depth_holes(const DepthHoles& holes, double duration, const std::string& name) override {
    holes_ = holes;
    holes_until_ = time() + duration;
    return record_event("depth_holes", name, time() + duration);
  }

 private:
  // What the onboard camera can see: the targets (unless hidden by a dropout) and the thrown balls.
  // The drone's own airframe is behind the camera and not drawn.
  void fill_scene() {
    scene_.items.clear();
    for (std::size_t i = 0; i < spec_.targets.size(); ++i) {
      if (target_hidden(static_cast<int>(i), time())) continue;
      SceneItem item;
      item.model = ball_model(spec_.targets[i].radius);
      item.world_T_item.translation() = spec_.targets[i].world_p;
      scene_.items.push_back(item);
    }
    for (int id : thrown_) {
      BallState b;
      if (!world_.ball_state(id, &b)) continue;
      SceneItem item;
      item.model = ball_model(ball_radius_.at(id));
      item.world_T_item = b.world_T_ball;
      scene_.items.push_back(item);
    }
  }

  // The last onboard image and what perception made of it, for the video.
  void keep_for_video(const RgbdFrame& frame) {
    frame.bgr.copyTo(video_onboard_);
    video_detections_.clear();
    const auto& p = onboard_.perception();
    for (const auto& b : p.blobs()) {
      VideoDetection d;
      d.pixel = b.pixel;
      d.radius_px = b.radius_px;
      d.has_depth = b.has_depth;
      for (int id = 0; id <= perception::TargetTracker::kObstacleId; ++id) {
        const auto& tr = p.tracker().track(id);
        if (tr.last_seen == frame.t_capture && (tr.pixel - b.pixel).norm() < 1e-9) d.id = id;
      }
      video_detections_.push_back(d);
    }
  }

  void write_video_frame() { video_->write(view_state(), video_onboard_, video_detections_); }

 public:
  /// What the episode video and the operator window draw now (true poses, onboard status).
  VideoState view_state() const {
    VideoState v;
    v.t = time();
    v.world_T_body = world_.quadrotor_state().world_T_body;
    for (const auto& t : spec_.targets) v.targets.emplace_back(t.world_p, t.radius);
    for (int id : thrown_) {
      BallState b;
      if (world_.ball_state(id, &b)) v.balls.emplace_back(b.world_T_ball, ball_radius_.at(id));
    }
    v.clearance = clearance();
    v.position_error = true_position_error();
    const auto& st = onboard_.status();
    const std::string law = spec_.onboard.control_law == ControlLaw::kIbvs
                                ? " IBVS (moments + attitude cascade)"
                                : " iMPC N=" + std::to_string(spec_.onboard.task_mpc().horizon);
    v.controller = std::string(to_string(spec_.onboard.task)) + law + (st.goal_set ? "" : " (acquiring targets)");
    v.obstacle_tracked = st.obstacle_tracked;
    v.obstacle_distance = Vec3(st.estimate[Part::kPObs]).norm();
    v.safe_distance = spec_.onboard.task == Task::kAvoid ? spec_.onboard.avoid_mpc.safe_distance : 0.0;
    return v;
  }

  // Starts the episode video (RunOptions::video): a fixed third-person camera behind, right of and
  // above the drone's start, looking between the drone and the targets.
  void enable_video(const VideoSpec& spec) {
    Eigen::Vector3d targets = Eigen::Vector3d::Zero();
    for (const auto& t : spec_.targets) targets += t.world_p / static_cast<double>(spec_.targets.size());
    const Eigen::Vector3d from = spec_.drone_world_p + Eigen::Vector3d(-1.5, 1.3, -0.5);
    const Eigen::Vector3d at = 0.7 * spec_.drone_world_p + 0.3 * targets;
    const Model ball = load_asset(resolve("assets/ball/manifest.json")).model;
    video_ = std::make_unique<EpisodeVideo>(spec, spec_.camera.intrinsics(), asset_.model, ball, from, at);
  }
  EpisodeVideo* video() { return video_.get(); }
  /// Keeps the last onboard image and its detections (as for the video) for onboard_image().
  void keep_onboard_frames() { keep_frames_ = true; }
  const cv::Mat& onboard_image() const { return video_onboard_; }
  const std::vector<VideoDetection>& onboard_detections() const { return video_detections_; }
  int control_every() const { return control_every_; }
  double position_error() const { return true_position_error(); }
  const Model& drone_model() const { return asset_.model; }

 private:
  // The ball mesh scaled to a radius, uploaded the first time that radius is drawn.
  int ball_model(double radius) {
    for (const auto& [r, handle] : ball_models_)
      if (r == radius) return handle;
    ball_models_.emplace_back(radius, camera_->add_model(ball_asset_.scaled_to_radius(radius)));
    return ball_models_.back().second;
  }

  ImuTruth imu_truth() const {
    const QuadrotorState q = world_.quadrotor_state();
    ImuTruth truth;
    truth.t = time();
    truth.world_R_body = q.world_T_body.linear();
    truth.world_v = q.world_v;
    truth.body_rate = q.body_rate;
    return truth;
  }

  // The spec's own events, then the script's (which may fire more through SimulationControl).
  void fire_events(double t) {
    auto due = [&](double te) { return std::llround(te / kPhysicsDt) == tick_; };
    for (const auto& th : spec_.throws) {
      if (due(th.t)) throw_ball(th, "");
    }
    for (const auto& p : spec_.pushes) {
      if (due(p.t)) push(p.force, "");
    }
    for (const auto& s : spec_.spins) {
      if (due(s.t)) spin(s.body_delta_omega, "");
    }
    if (script_) script_->on_tick(t, *this);
  }

  int record_event(const char* kind, const std::string& name, double t_end) {
    const double t = time();
    events_.push_back({static_cast<int>(events_.size()) + 1, kind, name, t, t_end});
    record_.last_event_end = std::max(record_.last_event_end, t_end);
    return events_.back().index;
  }

  const std::vector<OracleObject>& visible_objects() {
    objects_.clear();
    for (std::size_t i = 0; i < spec_.targets.size(); ++i) {
      if (!target_hidden(static_cast<int>(i), time())) objects_.push_back({static_cast<int>(i), spec_.targets[i].world_p});
    }
    if (!thrown_.empty()) {
      BallState b;
      if (world_.ball_state(thrown_.back(), &b)) objects_.push_back({kObstacleId, b.world_T_ball.translation()});
    }
    return objects_;
  }

  void ball_motions() {
    motions_.clear();
    for (std::size_t i = 0; i < spec_.targets.size(); ++i) {
      const int id = kTargetCollisionId + static_cast<int>(i);
      motions_.push_back({id, spec_.targets[i].world_p, spec_.targets[i].world_p});
    }
    for (int id : thrown_) {
      BallState b;
      if (!world_.ball_state(id, &b)) continue;
      const Eigen::Vector3d p = b.world_T_ball.translation();
      auto it = last_ball_p_.find(id);
      const Eigen::Vector3d prev = it == last_ball_p_.end() ? p : it->second;
      motions_.push_back({id, prev, p});
      last_ball_p_[id] = p;
    }
  }

  ManifoldState<AvoidLayout> true_state() const {
    const QuadrotorState q = world_.quadrotor_state();
    const Eigen::Matrix3d Rt = q.world_T_body.linear().transpose();
    const Eigen::Vector3d x = q.world_T_body.translation();
    ManifoldState<AvoidLayout> s;
    s[Part::kP] = Rt * (spec_.targets[0].world_p - x);
    s[Part::kV] = Rt * q.world_v;
    s[Part::kG] = Rt * spec_.imu.world_gravity;
    s[Part::kR] = spec_.targets.size() >= 2 ? Eigen::Vector3d(Rt * (spec_.targets[1].world_p - spec_.targets[0].world_p).normalized())
                                            : Eigen::Vector3d::UnitY();
    s[Part::kPObs] = Eigen::Vector3d(100.0, 0.0, 0.0);
    if (!thrown_.empty()) {
      BallState b;
      if (world_.ball_state(thrown_.back(), &b)) {
        s[Part::kPObs] = Rt * (b.world_T_ball.translation() - x);
        s[Part::kVObs] = Rt * (b.world_v - q.world_v);
      }
    }
    return s;
  }

  double true_position_error() const {
    const auto& st = onboard_.status();
    if (spec_.has_world_goal) return (world_.quadrotor_state().world_T_body.translation() - spec_.goal_world_p).norm();
    return st.goal_set ? (true_state()[Part::kP] - st.p_h).norm() : 0.0;
  }

  double true_direction_error() const {
    const auto& st = onboard_.status();
    return st.goal_set && spec_.targets.size() >= 2 ? s2::boxminus(true_state()[Part::kR], st.r_h).norm() : 0.0;
  }

  // Per tick: the altitude and the goal instant; at the telemetry rate, the errors from the goal on.
  void track_errors() {
    record_.min_altitude = std::min(record_.min_altitude, -world_.quadrotor_state().world_T_body.translation().z());
    if (record_.goal_time < 0.0 && onboard_.status().goal_set) record_.goal_time = time();
    if (tick_ % telemetry_every_ != 0) return;
    const double e = true_position_error();
    max_error_ = std::max(max_error_, e);
    if (record_.goal_time < 0.0 || record_.position_error.size() == record_.position_error.capacity()) return;
    record_.position_error.emplace_back(time(), e);
    record_.direction_error.push_back(true_direction_error());
    const QuadrotorState q = world_.quadrotor_state();
    record_.world_position.push_back(q.world_T_body.translation());
    record_.speed.push_back(q.world_v.norm());
  }

  // Bullet resolves a contact from a few millimetres away (its collision margins), so a ball can
  // bounce off the drone while the mesh check still measures a small positive clearance. Such a
  // touch moved the drone: it is a collision too. Each episode is recorded once, as it begins.
  void track_physics_contacts(double t, const Eigen::Isometry3d& world_T_body) {
    for (std::size_t i = 0; i < thrown_.size(); ++i) {
      const bool touching = world_.ball_touches_quadrotor(thrown_[i]);
      if (touching && !thrown_touching_[i] && physics_contacts_.size() < physics_contacts_.capacity()) {
        BallState b;
        world_.ball_state(thrown_[i], &b);
        const Eigen::Vector3d to_ball = b.world_T_ball.translation() - world_T_body.translation();
        const double r = ball_radius_.at(thrown_[i]);
        const Eigen::Vector3d contact = world_T_body.translation() + to_ball * std::max(0.0, 1.0 - r / std::max(to_ball.norm(), r));
        physics_contacts_.push_back({t, thrown_[i], contact, collision_.ball(thrown_[i]).clearance});
      }
      thrown_touching_[i] = touching;
    }
  }

  // One command's wall-clock time, counted from the goal on (before it nothing is solved), by the
  // law and the controller that produced it; a command slower than the control period is a miss.
  void record_command_time(double us) {
    const FlightComputerStatus& st = onboard_.status();
    if (!st.goal_set) return;
    if (us > control_period_ms() * 1e3) ++deadline_misses_;
    if (spec_.onboard.control_law == ControlLaw::kIbvs) {
      ibvs_us_.push_back(us);
      return;
    }
    solve_us_.push_back(us);
    if (spec_.onboard.task == Task::kAvoid) (st.avoidance_engaged ? avoidance_solve_us_ : recovery_solve_us_).push_back(us);
  }

  ScenarioSpec spec_;
  Random rng_;
  Asset asset_;
  QuadrotorParams params_;
  PhysicsWorld world_;
  QuadrotorPlant plant_;
  ImuModel imu_;
  OracleCamera oracle_;
  std::unique_ptr<RgbdCamera> camera_;  // null with oracle perception
  Random drop_rng_{1};
  int frames_dropped_ = 0;
  Random hole_rng_{2};
  DepthHoles holes_;
  double holes_until_ = -1.0, imu_frozen_until_ = -1.0;
  FaultReport faults_;
  std::unique_ptr<EpisodeVideo> video_;  // null without --video
  bool keep_frames_ = false;             // keep the onboard image without a video (rvs view)
  cv::Mat video_onboard_;
  std::vector<VideoDetection> video_detections_;
  SceneSnapshot scene_;
  Model ball_asset_;
  std::vector<std::pair<double, int>> ball_models_;  // radius (m) → renderer handle
  std::map<int, double> ball_radius_;                // thrown ball id → radius (m)
  std::vector<double> render_ms_, perception_ms_;
  CollisionChecker collision_;
  FlightComputer onboard_;
  std::int64_t tick_ = 0;
  int camera_every_ = 25, control_every_ = 20, telemetry_every_ = 10;
  std::vector<int> thrown_;
  std::vector<OracleObject> objects_;
  std::vector<BallMotion> motions_;
  std::map<int, Eigen::Vector3d> last_ball_p_;
  std::vector<double> solve_us_, avoidance_solve_us_, recovery_solve_us_;
  ExpectationRecord record_;
  std::vector<double> ibvs_us_;
  int deadline_misses_ = 0;
  std::vector<ThrowInstant> throws_;
  std::vector<std::uint8_t> thrown_touching_;     // per thrown ball: in contact with the drone in Bullet now
  std::vector<PhysicsContact> physics_contacts_;  // Bullet contact episodes with a thrown ball  // every throw as it left the hand, for its counterfactual
  ScenarioScript* script_ = nullptr;
  std::vector<EventRecord> events_;
  std::vector<double> hidden_until_;     // s, per target: dropouts
  Eigen::Isometry3d prev_pose_ = Eigen::Isometry3d::Identity();
  double max_error_ = 0.0;

 public:
  const std::vector<EventRecord>& events() const { return events_; }
  void set_script(ScenarioScript* script) { script_ = script; }
  const std::vector<double>& render_ms() const { return render_ms_; }
  int frames_dropped() const { return frames_dropped_; }
  const std::vector<double>& perception_ms() const { return perception_ms_; }
  std::string camera_platform() const { return camera_ ? camera_->platform_description() : std::string(); }

  /// Whether target `index` is hidden from the camera at time t (a dropout).
  bool target_hidden(int index, double t) const {
    return index >= 0 && static_cast<std::size_t>(index) < hidden_until_.size() && t < hidden_until_[index];
  }

  // SimulationControl: what the script sees.
  double time() const override { return tick_ * kPhysicsDt; }
  Eigen::Vector3d drone_position() const override { return world_.quadrotor_state().world_T_body.translation(); }
  Eigen::Vector3d drone_velocity() const override { return world_.quadrotor_state().world_v; }
  double clearance() const override {
    double c = std::numeric_limits<double>::infinity();
    for (const auto& b : collision_.balls()) c = std::min(c, b.clearance);
    return c;
  }

  int throw_ball(const ThrowSpec& th, const std::string& name) override {
    BallSpec ball = th.ball;
    ball.world_p = th.world_from;
    if (th.at_drone) {
      ball.world_v = aim_throw(th.world_from, drone_position(), th.speed, flight_of(ball));
    } else {
      ball.world_v = th.world_velocity;
    }
    const int id = world_.spawn_ball(ball);
    collision_.add_ball(id, ball.radius);
    thrown_.push_back(id);
    thrown_touching_.push_back(0);
    ball_radius_[id] = ball.radius;
    if (video_) video_->slow_down_from(time());
    const int event = record_event("throw", name, time());
    throws_.push_back({event, name, time(), ball, world_.quadrotor_state().world_T_body});
    return event;
  }

  int push(const ForceDisturbance& force, const std::string& name) override {
    if (!world_.apply_force(force)) throw std::invalid_argument(too_many_disturbances());
    return record_event("push", name, time() + force.duration);
  }

  int spin(const Eigen::Vector3d& body_delta_omega, const std::string& name) override {
    world_.apply_rate_impulse(body_delta_omega);
    return record_event("spin", name, time());
  }

  int torque(const TorqueDisturbance& torque, const std::string& name) override {
    if (!world_.apply_torque(torque)) throw std::invalid_argument(too_many_disturbances());
    return record_event("torque", name, time() + torque.duration);
  }

  int dropout(int index, double duration, const std::string& name) override {
    hidden_until_.resize(spec_.targets.size(), 0.0);
    for (std::size_t i = 0; i < hidden_until_.size(); ++i) {
      if (index < 0 || static_cast<std::size_t>(index) == i) hidden_until_[i] = std::max(hidden_until_[i], time() + duration);
    }
    // Ends when the target shows again: "recovered within T of the dropout" counts from there.
    return record_event("dropout", name, time() + duration);
  }

  int wind(const Eigen::Vector3d& world_force, double duration, const std::string& name) override {
    ForceDisturbance f;
    f.force = world_force;
    f.frame = Frame::kWorld;
    f.duration = duration > 0.0 ? duration : spec_.duration - time() + 1.0;  // steady: past the end
    if (!world_.apply_force(f)) throw std::invalid_argument(too_many_disturbances());
    return record_event("wind", name, time() + std::min(f.duration, spec_.duration - time()));
  }

 private:
  static std::string too_many_disturbances() {
    return "more than " + std::to_string(PhysicsWorld::kMaxDisturbances) +
           " pushes/torques/winds at once: let some end first";
  }
};

namespace {

RunSummary::SolveStats solve_stats(const std::vector<double>& us) {
  RunSummary::SolveStats st;
  st.solves = static_cast<int>(us.size());
  st.median = percentile(us, 0.5);
  st.p99 = percentile(us, 0.99);
  st.max = us.empty() ? 0.0 : *std::max_element(us.begin(), us.end());
  return st;
}

// The mesh check's contacts, and the physics' contacts it did not see (within 10 ms, same ball).
std::vector<CollisionRecord> collision_records(const CollisionChecker& checker, const std::vector<PhysicsContact>& physics) {
  std::vector<CollisionRecord> out;
  for (const auto& e : checker.events()) {
    out.push_back({e.t,
                   e.ball_id >= kTargetCollisionId ? "target " + std::to_string(e.ball_id - kTargetCollisionId)
                                                   : "ball " + std::to_string(e.ball_id),
                   e.world_p_contact});
  }
  for (const PhysicsContact& c : physics) {
    const bool seen = std::any_of(checker.events().begin(), checker.events().end(),
                                  [&](const ContactEvent& e) { return e.ball_id == c.ball_id && std::abs(e.t - c.t) < 0.01; });
    if (seen) continue;
    std::ostringstream name;
    name << "ball " << c.ball_id << " (a contact in the physics at a mesh clearance of " << std::lround(c.mesh_clearance * 1e3) << " mm)";
    out.push_back({c.t, name.str(), c.world_p});
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
  return out;
}

}  // namespace

struct LiveRun::State {
  State(const ScenarioSpec& spec, const RunOptions& options) : spec(spec), options(options), sim(spec) {}
  ScenarioSpec spec;
  RunOptions options;
  Simulation sim;
  RunSummary summary;
  std::unique_ptr<TelemetryWriter> telemetry;
  std::vector<double> row;
  std::int64_t total = 0;
  bool interrupted = false;  // ended before its duration: a scenario error or stop()
  bool stopped = false;      // stop(): from outside (Ctrl-C, the window closed)
  std::chrono::steady_clock::time_point wall_start;

  void write_row() {
    if (!telemetry) return;
    sim.telemetry_row(&row);
    telemetry->write_row(row.data(), row.size());
  }
};

LiveRun::LiveRun(const ScenarioSpec& spec, const RunOptions& options) {
  validate(spec);
  s_ = std::make_unique<State>(spec, options);
  Simulation& sim = s_->sim;
  RunSummary& summary = s_->summary;
  sim.set_script(options.script);
  summary.scenario = spec.name;
  summary.source = spec.source;
  summary.seed = spec.seed;
  summary.task = to_string(spec.onboard.task);
  summary.controller = to_string(spec.onboard.control_law);
  if (options.script) summary.parameters = options.script->parameters();
  for (const auto& t : spec.targets) summary.targets.push_back(t.world_p);
  const ImpcSettings& mpc = spec.onboard.task_mpc();
  summary.u_min = mpc.u_min;
  summary.u_max = mpc.u_max;
  summary.safe_distance_m = spec.onboard.task == Task::kAvoid ? mpc.safe_distance : 0.0;
  if (options.write_files) {
    std::error_code ec;
    std::filesystem::create_directories(options.out_dir, ec);
    if (ec) throw std::runtime_error("cannot create output directory '" + options.out_dir + "': " + ec.message());
    summary.telemetry_path = options.out_dir + "/telemetry.csv";
    summary.summary_path = options.out_dir + "/summary.json";
    s_->telemetry = std::make_unique<TelemetryWriter>(summary.telemetry_path, telemetry_columns());
    if (options.video.enabled) {
      VideoSpec video = options.video;
      if (video.path.empty()) video.path = options.out_dir + "/episode.mp4";
      sim.enable_video(video);
      summary.video_path = video.path;
    }
  }
  s_->total = static_cast<std::int64_t>(std::llround(spec.duration / kPhysicsDt));
  s_->row.reserve(telemetry_columns().size());
  s_->wall_start = std::chrono::steady_clock::now();
  s_->write_row();
}

LiveRun::~LiveRun() = default;

int LiveRun::step_ticks(int n) {
  int stepped = 0;
  Simulation& sim = s_->sim;
  while (stepped < n && !done()) {
    try {
      sim.step();
    } catch (const std::invalid_argument& e) {
      // A scenario error that shows only at run time (a throw that cannot reach the drone where it
      // now is): stop, keep the telemetry, and say when.
      std::ostringstream msg;
      msg << "at t = " << sim.time() << " s: " << e.what();
      s_->summary.error = msg.str();
      s_->interrupted = true;
      break;
    } catch (const RunInterrupted&) {
      s_->interrupted = s_->stopped = true;
      break;
    } catch (const std::exception& e) {
      // A failure of rvs itself (OpenCV, memory): the same, marked as internal, so that the
      // telemetry so far and an incomplete summary.json are still written.
      std::ostringstream msg;
      msg << "internal error at t = " << sim.time() << " s: " << e.what();
      s_->summary.error = msg.str();
      s_->summary.internal_error = true;
      s_->interrupted = true;
      break;
    }
    ++stepped;
    if (sim.tick() % sim.telemetry_every() == 0) s_->write_row();
  }
  return stepped;
}

void LiveRun::stop() {
  if (s_->sim.tick() < s_->total) s_->interrupted = s_->stopped = true;
}
bool LiveRun::done() const { return s_->interrupted || s_->sim.tick() >= s_->total; }
std::int64_t LiveRun::tick() const { return s_->sim.tick(); }
std::int64_t LiveRun::total_ticks() const { return s_->total; }
int LiveRun::control_period_ticks() const { return s_->sim.control_every(); }
double LiveRun::time() const { return s_->sim.time(); }
const ScenarioSpec& LiveRun::spec() const { return s_->spec; }
const std::string& LiveRun::error() const { return s_->summary.error; }
SimulationControl& LiveRun::control() { return s_->sim; }
VideoState LiveRun::view_state() const { return s_->sim.view_state(); }
void LiveRun::keep_onboard_frames() { s_->sim.keep_onboard_frames(); }
const cv::Mat& LiveRun::onboard_image() const { return s_->sim.onboard_image(); }
const std::vector<VideoDetection>& LiveRun::onboard_detections() const { return s_->sim.onboard_detections(); }
double LiveRun::position_error() const { return s_->sim.position_error(); }
const Model& LiveRun::drone_model() const { return s_->sim.drone_model(); }

RunSummary LiveRun::finish() {
  Simulation& sim = s_->sim;
  RunSummary& summary = s_->summary;
  if (s_->telemetry) s_->telemetry->flush();
  if (EpisodeVideo* video = sim.video()) {
    try {
      video->close();
    } catch (const std::exception& e) {  // the telemetry and summary.json still get written
      summary.error = std::string("internal error closing the video: ") + e.what();
      summary.internal_error = true;
      s_->interrupted = true;
    }
    summary.video_frames = video->frames();
  }
  summary.complete = !s_->interrupted;
  summary.sim_time_s = sim.time();
  summary.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - s_->wall_start).count();
  summary.real_time_factor = summary.wall_time_s > 0.0 ? summary.sim_time_s / summary.wall_time_s : 0.0;
  summary.perception = s_->spec.perception == PerceptionMode::kCamera ? "camera" : "oracle";
  summary.faults = sim.fault_report();
  summary.camera_platform = sim.camera_platform();
  summary.render_ms_median = percentile(sim.render_ms(), 0.5);
  summary.perception_ms_median = percentile(sim.perception_ms(), 0.5);
  summary.solve_us = solve_stats(sim.solve_us());
  summary.solve_us_median = summary.solve_us.median;
  summary.solve_us_p99 = summary.solve_us.p99;
  summary.solve_us_max = summary.solve_us.max;
  summary.solve_us_avoidance = solve_stats(sim.avoidance_solve_us());
  summary.solve_us_recovery = solve_stats(sim.recovery_solve_us());
  summary.ibvs_us = solve_stats(sim.ibvs_us());
  summary.deadline_misses = sim.deadline_misses();
  summary.control_period_ms = sim.control_period_ms();
  summary.telemetry_rows = s_->telemetry ? s_->telemetry->rows() : 0;
  summary.max_position_error_m = sim.max_position_error();
  const ExpectationRecord& record = sim.record();
  summary.final_position_error_m = record.position_error.empty() ? 0.0 : record.position_error.back().second;
  summary.collisions = collision_records(sim.collision(), sim.physics_contacts());
  summary.min_clearance_m = sim.collision().min_clearance();
  summary.events = sim.events();
  summary.throws = sim.throw_records();
  ExpectationRecord ended = record;
  ended.end_time = sim.time();
  const std::string run_error = summary.error;
  evaluate_expectations(s_->spec.expect, ended, &summary);
  if (!summary.complete) {
    summary.passed = false;
    // Stopped early (Ctrl-C): an event the run never reached is no script error.
    if (s_->stopped) summary.error = run_error;
  }
  if (s_->options.write_files) write_summary_json(summary, summary.summary_path);
  return summary;
}

RunSummary run_scenario(const ScenarioSpec& spec, const RunOptions& options) {
  LiveRun run(spec, options);
  const auto wall_start = std::chrono::steady_clock::now();
  while (!run.done()) {
    if (options.stop && options.stop->load()) {
      run.stop();
      break;
    }
    run.step_ticks(1);
    if (options.realtime && options.speed > 0.0) {
      std::this_thread::sleep_until(wall_start + std::chrono::duration<double>(run.time() / options.speed));
    }
  }
  return run.finish();
}

void validate_scenario(const ScenarioSpec& spec) { validate(spec); }

}  // namespace rvs::engine
