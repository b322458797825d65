// World assembly and ground truth of the game loop (see game_loop.hpp); the tick as its stages.
#include "engine/sim/game_loop.hpp"

#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "engine/core/units.hpp"

namespace rvs::engine {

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
    const Eigen::Matrix3d world_R_goal = Eigen::AngleAxisd(deg_to_rad(s.goal_yaw_deg), Eigen::Vector3d::UnitZ()).toRotationMatrix();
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

GameLoop::GameLoop(const ScenarioSpec& spec)
    : spec_(spec), rng_(spec.seed), asset_(load_asset(resolve(spec.quadrotor_manifest))),
      params_(airframe(spec.airframe, asset_)), world_(WorldSpec{}), plant_(params_, rng_.fork()),
      imu_(spec.imu, rng_.fork()), oracle_(spec.camera, body_T_camera(spec.onboard), rng_.fork()),
      collision_(asset_.model), onboard_(make_onboard_computer(onboard_settings(spec))) {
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
  pending_.reserve(32);
  hidden_until_.assign(spec_.targets.size(), 0.0);
  thrown_touching_.reserve(16);
  physics_contacts_.reserve(64);
  objects_.reserve(spec_.targets.size() + 4);
  motions_.reserve(spec_.targets.size() + 8);
  prev_pose_ = start;
  if (spec_.perception == PerceptionMode::kCamera) setup_camera();
  drop_rng_ = rng_.fork();  // last, so that other streams do not change with it
  setup_fault_streams();
}

void GameLoop::step() {
  const double t = time();
  events_stage(t);
  sense_stage(t);
  onboard_stage(t);
  actuate_stage();
  physics_stage();
  collide_stage(t);
  observe();
}

void GameLoop::observe() {
  track_errors();
  track_sightings();
  track_fault_response();
  if (video_ && video_->due(time())) write_video_frame();
}

std::string GameLoop::resolve(const std::string& path) {
  if (std::filesystem::path(path).is_absolute() || std::filesystem::exists(path)) return path;
  return std::string(RVS_SOURCE_DIR) + "/" + path;
}

QuadrotorParams GameLoop::airframe(QuadrotorParams p, const Asset& asset) {
  p.mass = asset.mass.mass_kg;  // the manifest is the source of mass properties
  p.inertia = asset.mass.inertia_kg_m2;
  return p;
}

Eigen::Isometry3d GameLoop::body_T_camera(const FlightComputerSettings& s) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = s.body_R_camera;
  T.translation() = s.body_p_camera;
  return T;
}

Eigen::Isometry3d GameLoop::start_pose() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(deg_to_rad(spec_.drone_yaw_deg), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = spec_.drone_world_p;
  return T;
}

ImuTruth GameLoop::imu_truth() const {
  const QuadrotorState q = world_.quadrotor_state();
  ImuTruth truth;
  truth.t = time();
  truth.world_R_body = q.world_T_body.linear();
  truth.world_v = q.world_v;
  truth.body_rate = q.body_rate;
  return truth;
}

RobocentricState GameLoop::true_state() const {
  const QuadrotorState q = world_.quadrotor_state();
  const Eigen::Matrix3d Rt = q.world_T_body.linear().transpose();
  const Eigen::Vector3d x = q.world_T_body.translation();
  RobocentricState s;
  s.p = Rt * (spec_.targets[0].world_p - x);
  s.v = Rt * q.world_v;
  s.g = Rt * spec_.imu.world_gravity;
  if (spec_.targets.size() >= 2) s.r = Rt * (spec_.targets[1].world_p - spec_.targets[0].world_p).normalized();
  if (!thrown_.empty()) {
    BallState b;
    if (world_.ball_state(thrown_.back(), &b)) {
      s.p_obs = Rt * (b.world_T_ball.translation() - x);
      s.v_obs = Rt * (b.world_v - q.world_v);
    }
  }
  return s;
}

double GameLoop::true_position_error() const {
  const OnboardView& st = onboard_->view();
  if (spec_.has_world_goal) return (world_.quadrotor_state().world_T_body.translation() - spec_.goal_world_p).norm();
  return st.goal_set ? (true_state().p - st.p_h).norm() : 0.0;
}

// The angle between the true and the goal target direction (rad): ‖r ⊟ r_h‖ on S².
double GameLoop::true_direction_error() const {
  const OnboardView& st = onboard_->view();
  if (!st.goal_set || spec_.targets.size() < 2) return 0.0;
  const Eigen::Vector3d r = true_state().r.normalized(), r_h = st.r_h.normalized();
  return std::atan2(r_h.cross(r).norm(), r_h.dot(r));
}

double GameLoop::clearance() const {
  double c = std::numeric_limits<double>::infinity();
  for (const auto& b : collision_.balls()) c = std::min(c, b.clearance);
  return c;
}

}  // namespace rvs::engine
