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
#include <nlohmann/json.hpp>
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
#include "engine/sim/oracle_camera.hpp"
#include "engine/sim/telemetry.hpp"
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
      solve_us_.push_back(us);
      if (spec_.onboard.task == Task::kAvoid && onboard_.status().goal_set) {  // an iMPC flew
        (onboard_.status().avoidance_engaged ? avoidance_solve_us_ : recovery_solve_us_).push_back(us);
      }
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
    prev_pose_ = pose;
    track_errors();
    track_fault_response();
    if (video_ && video_->due(time())) write_video_frame();
  }

  std::int64_t tick() const { return tick_; }
  int telemetry_every() const { return telemetry_every_; }
  double last_event_time() const { return last_event_t_; }
  /// When the flight computer set its goal and the controller started (s; < 0: never).
  double goal_time() const { return goal_time_; }
  const std::vector<double>& solve_us() const { return solve_us_; }
  /// Avoid task: the solves flown by the avoidance iMPC and by the hover recovery.
  const std::vector<double>& avoidance_solve_us() const { return avoidance_solve_us_; }
  const std::vector<double>& recovery_solve_us() const { return recovery_solve_us_; }
  const CollisionChecker& collision() const { return collision_; }
  const FlightComputer& onboard() const { return onboard_; }
  double max_position_error_after(double) const { return max_error_; }
  const std::vector<std::pair<double, double>>& error_track() const { return error_track_; }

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
    estimate_track_.reserve(static_cast<std::size_t>(spec_.duration * 1000.0 / control_every_) + 16);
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
    if (!onboard_.status().initialised || estimate_track_.size() == estimate_track_.capacity()) return;
    const double e = (Vec3(onboard_.status().estimate[Part::kP]) - Vec3(true_state()[Part::kP])).norm();
    estimate_track_.emplace_back(time(), e);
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
  const std::vector<std::pair<double, double>>& estimate_track() const { return estimate_track_; }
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
    last_event_t_ = std::max(last_event_t_, t_end);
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

  void track_errors() {
    min_altitude_ = std::min(min_altitude_, -world_.quadrotor_state().world_T_body.translation().z());
    if (tick_ % telemetry_every_ != 0) return;
    const double e = true_position_error();
    max_error_ = std::max(max_error_, e);
    if (goal_time_ < 0.0 && onboard_.status().goal_set) goal_time_ = time();
    if (error_track_.size() < error_track_.capacity() || error_track_.capacity() == 0) {
      if (error_track_.capacity() == 0) {
        const auto n = static_cast<std::size_t>(spec_.duration * spec_.telemetry_rate_hz) + 16;
        error_track_.reserve(n);
        direction_track_.reserve(n);
      }
      error_track_.emplace_back(time(), e);
      direction_track_.push_back(true_direction_error());
    }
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
  std::vector<std::pair<double, double>> estimate_track_;  // (s, m): ‖p̂ − p‖ at each command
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
  double goal_time_ = -1.0;
  std::vector<std::pair<double, double>> error_track_;
  std::vector<double> direction_track_;  // rad, at the times of error_track_
  ScenarioScript* script_ = nullptr;
  std::vector<EventRecord> events_;
  std::vector<double> hidden_until_;     // s, per target: dropouts
  Eigen::Isometry3d prev_pose_ = Eigen::Isometry3d::Identity();
  double last_event_t_ = -1.0;
  double max_error_ = 0.0;
  double min_altitude_ = 1e9;

 public:
  double min_altitude() const { return min_altitude_; }
  const std::vector<double>& direction_track() const { return direction_track_; }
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
    ball_radius_[id] = ball.radius;
    if (video_) video_->slow_down_from(time());
    return record_event("throw", name, time());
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

std::string describe(const EventRecord& e) {
  std::ostringstream s;
  s << "event " << e.index << " (" << e.kind;
  if (!e.name.empty()) s << " '" << e.name << "'";
  s << " at " << e.t << " s)";
  return s.str();
}

// The time a clause measures from (s): zero, or the end of the event it names. Empty `why` when
// found; otherwise why not (an event that never happened is a script error, not a failed run).
double reference_time(const ExpectClause& c, const Simulation& sim, std::string* why, std::string* label) {
  const auto& events = sim.events();
  auto never = [&](const std::string& which) {
    std::ostringstream s;
    s << "expect{} refers to " << which << ", which never happened (" << events.size() << " event"
      << (events.size() == 1 ? "" : "s") << " fired";
    for (const auto& e : events) s << (e.index == 1 ? ": " : ", ") << describe(e);
    s << ")";
    *why = s.str();
    return 0.0;
  };
  if (!c.after_event_name.empty()) {
    for (const auto& e : events) {
      if (e.name == c.after_event_name) {
        *label = describe(e);
        return e.t_end;
      }
    }
    return never("event '" + c.after_event_name + "'");
  }
  if (c.after_event > 0) {
    if (static_cast<std::size_t>(c.after_event) > events.size()) return never("event " + std::to_string(c.after_event));
    *label = describe(events[c.after_event - 1]);
    return events[c.after_event - 1].t_end;
  }
  if (c.kind == ExpectClause::Kind::kReached) {
    if (sim.goal_time() < 0.0) {
      *why = "expect{} reached: the flight computer never set its goal (the targets were never acquired)";
      return 0.0;
    }
    *label = "the goal being set";
    return sim.goal_time();
  }
  if (c.kind == ExpectClause::Kind::kRecovered) {
    if (events.empty()) return never("the last event");
    *label = "the last event";
    return sim.last_event_time();
  }
  return 0.0;
}

// Time from t0 until both errors are below their bounds for good (s; +inf: never).
double recovery_time(const Simulation& sim, double t0, double position_bound, double orientation_bound) {
  const auto& track = sim.error_track();
  const auto& dir = sim.direction_track();
  double since = -1.0;
  for (std::size_t i = 0; i < track.size(); ++i) {
    const double t = track[i].first;
    if (t < t0) continue;
    const bool inside = (position_bound < 0.0 || track[i].second < position_bound) &&
                        (orientation_bound < 0.0 || (i < dir.size() && dir[i] < orientation_bound));
    if (!inside) since = -1.0;
    else if (since < 0.0) since = t;
  }
  return since < 0.0 ? std::numeric_limits<double>::infinity() : since - t0;
}

// Time from t0 until the position error first falls below the bound (s; +inf: never).
double reach_time(const Simulation& sim, double t0, double position_bound) {
  for (const auto& [t, e] : sim.error_track()) {
    if (t >= t0 && e < position_bound) return t - t0;
  }
  return std::numeric_limits<double>::infinity();
}

// The fault clauses (issue 9): counts from the run's FaultReport and collisions.
void evaluate_fault_clause(const ExpectClause& c, const RunSummary& s, std::ostringstream* text, ExpectationResult* r) {
  using Kind = ExpectClause::Kind;
  const FaultReport& f = s.faults;
  switch (c.kind) {
    case Kind::kCommandsBounded:
      *text << "every command finite and inside [u_min, u_max] (" << f.commands << " commands)";
      r->value = f.commands_non_finite + f.commands_out_of_bounds;
      r->passed = r->value == 0.0 && f.commands > 0;
      break;
    case Kind::kMaxFilterResets:
      *text << "filter re-initialisations <= " << c.limit;
      r->value = f.filter_reset_count;
      r->passed = r->value <= c.limit;
      break;
    case Kind::kMinFilterResets:
      *text << "filter re-initialisations >= " << c.limit << " (the divergence was detected)";
      r->value = f.filter_reset_count;
      r->passed = r->value >= c.limit;
      break;
    case Kind::kMinCollisions:
      *text << "contacts >= " << c.limit;
      r->value = static_cast<double>(s.collisions.size());
      r->passed = r->value >= c.limit;
      break;
    case Kind::kMinImuRejected:
      *text << "IMU samples distrusted onboard (replaced or down-weighted) >= " << c.limit;
      r->value = f.imu_rejected.total();
      r->passed = r->value >= c.limit;
      break;

    default: break;
  }
}

void evaluate_clause(const ExpectClause& c, const Simulation& sim, RunSummary* out) {
  using Kind = ExpectClause::Kind;
  std::string why, label;
  const double t_ref = reference_time(c, sim, &why, &label);
  std::ostringstream text;
  ExpectationResult r;
  r.where = c.where;
  r.limit = c.limit;
  auto from = [&] {
    std::ostringstream f;
    if (label.empty()) f << "from t = " << c.after << " s";
    else if (c.after > 0.0) f << c.after << " s after " << label;
    else f << "after " << label;
    return f.str();
  };
  auto max_after = [&](bool direction) {
    double worst = 0.0;
    const auto& track = sim.error_track();
    for (std::size_t i = 0; i < track.size(); ++i) {
      if (track[i].first < t_ref + c.after) continue;
      worst = std::max(worst, direction ? sim.direction_track()[i] : track[i].second);
    }
    return worst;
  };
  switch (c.kind) {
    case Kind::kNoCollision:
      text << "no collision";
      r.value = static_cast<double>(out->collisions.size());
      r.passed = out->collisions.empty();
      break;
    case Kind::kMinClearance:
      text << "minimum clearance >= " << c.limit << " m";
      r.value = out->min_clearance_m;
      r.passed = r.value >= c.limit;
      break;
    case Kind::kMinAltitude:
      text << "altitude >= " << c.limit << " m all run";
      r.value = sim.min_altitude();
      r.passed = r.value >= c.limit;
      break;
    case Kind::kPositionError:
      text << "position error < " << c.limit << " m " << from();
      r.value = max_after(false);
      r.passed = r.value < c.limit;
      break;
    case Kind::kOrientationError:
      text << "orientation error < " << c.limit << " rad " << from();
      r.value = max_after(true);
      r.passed = r.value < c.limit;
      break;
    case Kind::kRecovered:
      text << "recovered (";
      if (c.position_bound >= 0.0) text << "position error < " << c.position_bound << " m";
      if (c.position_bound >= 0.0 && c.orientation_bound >= 0.0) text << ", ";
      if (c.orientation_bound >= 0.0) text << "orientation error < " << c.orientation_bound << " rad";
      text << ") within " << c.limit << " s of " << (label.empty() ? "the last event" : label);
      r.value = recovery_time(sim, t_ref, c.position_bound, c.orientation_bound);
      r.passed = r.value <= c.limit;
      break;
    case Kind::kReached:
      text << "position error < " << c.position_bound << " m within " << c.limit << " s of " << label;
      r.value = reach_time(sim, t_ref, c.position_bound);
      r.passed = r.value <= c.limit;
      break;
    case Kind::kMaxSolveTime:
      text << "slowest iMPC solve <= " << c.limit << " ms";
      r.value = out->solve_us_max * 1e-3;
      r.passed = r.value <= c.limit;
      break;
    case Kind::kCommandsBounded:
    case Kind::kMaxFilterResets:
    case Kind::kMinFilterResets:
    case Kind::kMinCollisions:
    case Kind::kMinImuRejected:
      evaluate_fault_clause(c, *out, &text, &r);
      break;
    case Kind::kMaxEstimateError:
      text << "estimate error ||p^ - p|| < " << c.limit << " m " << from();
      r.value = 0.0;
      for (const auto& [t, e] : sim.estimate_track()) {
        if (t >= t_ref + c.after) r.value = std::max(r.value, e);
      }
      r.passed = r.value < c.limit;
      break;
  }
  if (!why.empty()) {
    r.passed = false;
    text << " — " << why;
    if (out->error.empty()) out->error = (c.where.empty() ? "" : c.where + ": ") + why;
  }
  r.text = text.str();
  out->expectations.push_back(r);
}

void evaluate(const ScenarioSpec& spec, const Simulation& sim, RunSummary* out) {
  const auto& ex = spec.expect;
  const auto& events = sim.collision().events();
  for (const auto& e : events) {
    out->collisions.push_back({e.t,
                               e.ball_id >= kTargetCollisionId ? "target " + std::to_string(e.ball_id - kTargetCollisionId)
                                                               : "ball " + std::to_string(e.ball_id),
                               e.world_p_contact});
  }
  out->min_clearance_m = sim.collision().min_clearance();
  if (ex.no_collision) {
    out->expectations.push_back({"no collision", events.empty(), static_cast<double>(events.size()), 0.0, ""});
  }
  if (ex.min_altitude >= 0.0) {
    out->expectations.push_back({"altitude >= " + std::to_string(ex.min_altitude).substr(0, 4) + " m all run",
                                 sim.min_altitude() >= ex.min_altitude, sim.min_altitude(), ex.min_altitude, ""});
  }
  if (ex.min_clearance >= 0.0) {
    out->expectations.push_back({"minimum clearance >= " + std::to_string(ex.min_clearance) + " m",
                                 out->min_clearance_m >= ex.min_clearance, out->min_clearance_m, ex.min_clearance, ""});
  }
  if (ex.recovered_error > 0.0 && ex.recovered_within > 0.0) {
    // Time after the last event until the true error falls below the bound for good.
    const double te = std::max(sim.last_event_time(), 0.0);
    double since = -1.0;
    for (const auto& [t, e] : sim.error_track()) {
      if (t < te) continue;
      if (e >= ex.recovered_error) since = -1.0;
      else if (since < 0.0) since = t;
    }
    const double value = since < 0.0 ? 1e9 : since - te;
    std::ostringstream text;
    text << "position error < " << ex.recovered_error << " m within " << ex.recovered_within << " s of the last event";
    out->expectations.push_back({text.str(), value <= ex.recovered_within, value, ex.recovered_within, ""});
  }
  for (const auto& c : ex.clauses) evaluate_clause(c, sim, out);
  out->events = sim.events();
  out->passed = std::all_of(out->expectations.begin(), out->expectations.end(), [](const auto& e) { return e.passed; });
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
  bool interrupted = false;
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
      s_->interrupted = true;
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
  if (s_->sim.tick() < s_->total) s_->interrupted = true;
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
  summary.frames_dropped = sim.frames_dropped();
  summary.frames_processed = sim.onboard().status().frames_processed;
  summary.measurements_rejected = sim.onboard().status().measurements_rejected;
  summary.faults = sim.fault_report();
  summary.camera_platform = sim.camera_platform();
  summary.render_ms_median = percentile(sim.render_ms(), 0.5);
  summary.perception_ms_median = percentile(sim.perception_ms(), 0.5);
  auto stats = [](const std::vector<double>& us) {
    RunSummary::SolveStats st;
    st.solves = static_cast<int>(us.size());
    st.median = percentile(us, 0.5);
    st.p99 = percentile(us, 0.99);
    st.max = us.empty() ? 0.0 : *std::max_element(us.begin(), us.end());
    return st;
  };
  const RunSummary::SolveStats all_solves = stats(sim.solve_us());
  summary.solve_us_median = all_solves.median;
  summary.solve_us_p99 = all_solves.p99;
  summary.solve_us_max = all_solves.max;
  summary.solve_us_avoidance = stats(sim.avoidance_solve_us());
  summary.solve_us_recovery = stats(sim.recovery_solve_us());
  summary.telemetry_rows = s_->telemetry ? s_->telemetry->rows() : 0;
  summary.max_position_error_m = sim.max_position_error_after(0.0);
  summary.final_position_error_m = sim.error_track().empty() ? 0.0 : sim.error_track().back().second;
  evaluate(s_->spec, sim, &summary);
  if (!summary.complete) summary.passed = false;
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

namespace {

// summary.json "faults": what was injected, then how the onboard stack responded.
nlohmann::ordered_json faults_json(const FaultReport& f) {
  nlohmann::ordered_json j;
  j["frames_dropped"] = f.frames_dropped;
  j["frames_processed"] = f.frames_processed;
  j["measurements_rejected"] = f.measurements_rejected;
  j["injected"] = {{"imu_spikes", f.imu_spikes}, {"imu_saturated_samples", f.imu_saturated},
                   {"imu_frozen_samples", f.imu_frozen}, {"depth_hole_frames", f.depth_hole_frames}};
  const ImuSanityCounts& r = f.imu_rejected;
  j["imu_rejected"] = {{"total", r.total()}, {"non_finite", r.non_finite}, {"saturated", r.saturated},
                       {"spikes", r.spikes}, {"frozen", r.frozen}, {"replaced_by_command", r.replaced_by_command}};
  j["filter_resets"] = f.filter_reset_count;
  j["filter_reset_events"] = nlohmann::json::array();
  for (const auto& e : f.filter_resets) {
    nlohmann::ordered_json x = {{"t", e.t}, {"reason", e.reason}};
    if (e.recovered_after >= 0.0) x["recovered_after_s"] = e.recovered_after;
    else x["recovered_after_s"] = nullptr;
    j["filter_reset_events"].push_back(x);
  }
  j["time_in_mode_s"] = {{"prediction_only", f.prediction_only_s}, {"degraded_imu", f.degraded_imu_s},
                         {"reinitialising", f.reinitialising_s}};
  j["max_mean_nis"] = f.max_mean_nis;
  j["max_estimate_error_m"] = f.max_estimate_error_m;
  const Vec4& m = f.max_abs_command;
  j["commands"] = {{"count", f.commands}, {"non_finite", f.commands_non_finite}, {"out_of_bounds", f.commands_out_of_bounds},
                   {"repaired_onboard", f.commands_repaired}, {"max_abs", {m[0], m[1], m[2], m[3]}}};
  return j;
}

}  // namespace

void write_summary_json(const RunSummary& s, const std::string& path) {
  nlohmann::ordered_json j;
  j["scenario"] = s.scenario;
  j["source"] = s.source;
  j["seed"] = s.seed;
  j["passed"] = s.passed;
  j["complete"] = s.complete;
  j["sim_time_s"] = s.sim_time_s;
  j["wall_time_s"] = s.wall_time_s;
  j["real_time_factor"] = s.real_time_factor;
  j["collisions"] = nlohmann::json::array();
  for (const auto& c : s.collisions) {
    j["collisions"].push_back({{"t", c.t}, {"object", c.object}, {"world_p_m", {c.world_p.x(), c.world_p.y(), c.world_p.z()}}});
  }
  j["min_clearance_m"] = s.min_clearance_m;
  j["max_position_error_m"] = s.max_position_error_m;
  j["final_position_error_m"] = s.final_position_error_m;
  j["expectations"] = nlohmann::json::array();
  for (const auto& e : s.expectations) {
    nlohmann::ordered_json x = {{"text", e.text}, {"passed", e.passed}, {"value", e.value}, {"limit", e.limit}};
    if (!e.where.empty()) x["where"] = e.where;
    j["expectations"].push_back(x);
  }
  j["events"] = nlohmann::json::array();
  for (const auto& e : s.events) {
    j["events"].push_back({{"index", e.index}, {"kind", e.kind}, {"name", e.name}, {"t", e.t}, {"t_end", e.t_end}});
  }
  j["impc_solve_us"] = {{"median", s.solve_us_median}, {"p99", s.solve_us_p99}, {"max", s.solve_us_max}};
  if (s.solve_us_avoidance.solves + s.solve_us_recovery.solves > 0) {
    auto stats = [](const RunSummary::SolveStats& st) {
      return nlohmann::ordered_json{{"solves", st.solves}, {"median", st.median}, {"p99", st.p99}, {"max", st.max}};
    };
    j["impc_solve_us"]["by_controller"] = {{"avoidance", stats(s.solve_us_avoidance)}, {"recovery", stats(s.solve_us_recovery)}};
  }
  j["task"] = s.task;
  j["controller"] = s.controller;
  j["parameters"] = nlohmann::ordered_json::object();
  for (const auto& [name, value] : s.parameters) j["parameters"][name] = value;
  j["targets"] = nlohmann::json::array();
  for (const auto& p : s.targets) j["targets"].push_back({p.x(), p.y(), p.z()});
  auto vec4 = [](const Vec4& v) { return nlohmann::json{v[0], v[1], v[2], v[3]}; };
  j["limits"] = {{"u_min", vec4(s.u_min)}, {"u_max", vec4(s.u_max)}};
  if (s.safe_distance_m > 0.0) j["limits"]["safe_distance_m"] = s.safe_distance_m;
  j["perception"] = s.perception;
  j["faults"] = faults_json(s.faults);
  if (!s.video_path.empty()) j["video"] = {{"path", s.video_path}, {"frames", s.video_frames}};
  if (s.perception == "camera") {
    j["camera"] = {{"platform", s.camera_platform}, {"render_ms_median", s.render_ms_median},
                   {"perception_ms_median", s.perception_ms_median}};
  }
  j["telemetry_rows"] = s.telemetry_rows;
  if (!s.error.empty()) j["error"] = s.error;
  if (s.internal_error) j["internal_error"] = true;
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write '" + path + "'");
  // Names and paths come from the user: bytes that are not UTF-8 become U+FFFD instead of an
  // exception from the writer.
  out << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
}

}  // namespace rvs::engine
