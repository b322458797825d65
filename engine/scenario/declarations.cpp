// The declarations of a scenario: scenario{}, drone{}, targets{}, controller{}, hover{},
// camera{}, imu{}, airframe{} (README.md has the keys, units and defaults).
#include "engine/scenario/scenario_dsl.hpp"

#include <algorithm>
#include <cmath>

#include "engine/core/units.hpp"
#include "engine/scenario/scenario_keys.hpp"

namespace rvs::engine {
namespace dsl {

void apply_scenario(Impl& self, Fields& f) {
  ScenarioSpec& s = self.spec;
  s.name = f.string("name", s.name);
  f.string("description", "");
  s.duration = f.number_up_to("duration", s.duration, Range::kPositive, kMaxDuration, "s");
  if (f.has("seed")) {
    // Seeds go up to 2^53, past the outer bound on other numbers.
    const int type = f.push("seed");
    const double seed = lua_tonumber(f.state(), -1);
    lua_pop(f.state(), 1);
    if (type != LUA_TNUMBER || !std::isfinite(seed) || seed < 0.0) f.bad("seed", "must be a whole number >= 0, e.g. seed = 7");
    if (seed != std::floor(seed) || seed > 9007199254740992.0) f.bad("seed", "= " + fmt(seed) + ": must be a whole number >= 0");
    if (!self.options.seed) {
      s.seed = static_cast<std::uint64_t>(seed);
      self.reseed(s.seed);
    }
  }
  parse_perception(f.choice("perception", to_string(s.perception), {"camera", "oracle"}), &s.perception);
  s.telemetry_rate_hz = f.number_in("telemetry_rate_hz", s.telemetry_rate_hz, kMinRate, kMaxRate, "Hz");
  // A sweep draws its throws at random and judges each run alone: `rvs test` leaves it to `rvs sweep`.
  s.kind = f.choice("kind", s.kind == ScenarioKind::kSweep ? "sweep" : "test", {"test", "sweep"}) == "sweep" ? ScenarioKind::kSweep
                                                                                                         : ScenarioKind::kTest;
}

void apply_drone(Impl& self, Fields& f) {
  ScenarioSpec& s = self.spec;
  s.drone_world_p = f.vec3_within("position", s.drone_world_p, "{x, y, z} (m, world NED: z < 0 is up)", kWorldExtent);
  if (!(s.drone_world_p.z() < 0.0)) {
    f.bad("position", "z = " + fmt(s.drone_world_p.z()) + " m is not above the ground: NED has z down, so use z < 0 (e.g. -1.5)");
  }
  s.drone_yaw_deg = f.number("yaw_deg", s.drone_yaw_deg, Range::kFinite, "deg");
}

void apply_camera(Impl& self, Fields& f) {
  CameraSpec& c = self.spec.camera;
  // At most the D455's largest depth stream (1280 x 720) with room: every frame is rendered, and
  // the episode video holds it beside the chase view.
  c.width = f.integer("width", c.width, 16, 1280, "px");
  c.height = f.integer("height", c.height, 16, 800, "px");
  c.hfov_deg = f.number("hfov_deg", c.hfov_deg, Range::kPositive, "deg");
  if (c.hfov_deg >= 180.0) f.bad("hfov_deg", "= " + fmt(c.hfov_deg) + " deg: must be below 180");
  c.rate_hz = f.number_in("rate_hz", c.rate_hz, kMinRate, kMaxCameraRate, "Hz");
  c.latency = f.number_in("latency", c.latency, 0.0, 1.0, "s");
  const double in_flight = static_cast<double>(c.width) * c.height * (std::ceil(c.latency * c.rate_hz) + 2.0);
  if (in_flight > kMaxPixelsInFlight) {
    f.bad(f.has("rate_hz") ? "rate_hz" : f.has("latency") ? "latency" : "width",
          "with width " + std::to_string(c.width) + ", height " + std::to_string(c.height) + ", rate_hz " + fmt(c.rate_hz) +
              " and latency " + fmt(c.latency) + " s keeps " + fmt(in_flight) + " pixels in flight; at most " +
              fmt(kMaxPixelsInFlight) + ": lower the rate, the latency or the resolution");
  }
  c.min_range = f.number_up_to("min_range", c.min_range, Range::kNonNegative, kWorldExtent, "m");
  c.max_range = f.number_up_to("max_range", c.max_range, Range::kPositive, kWorldExtent, "m");
  if (c.max_range <= c.min_range) f.bad("max_range", "= " + fmt(c.max_range) + " m: must exceed min_range = " + fmt(c.min_range) + " m");
  c.disparity_sigma = f.number("disparity_sigma", c.disparity_sigma, Range::kNonNegative, "px");
  c.baseline = f.number_up_to("baseline", c.baseline, Range::kPositive, 10.0, "m");
  c.speckle = f.number("speckle", c.speckle, Range::kNonNegative);
  if (c.speckle > 1.0) f.bad("speckle", "= " + fmt(c.speckle) + ": a fraction, from 0 to 1");
  c.pixel_sigma = f.number("pixel_sigma", c.pixel_sigma, Range::kNonNegative, "px");
  c.frame_drop = f.number("frame_drop", c.frame_drop, Range::kNonNegative);
  if (c.frame_drop >= 1.0) f.bad("frame_drop", "= " + fmt(c.frame_drop) + ": a probability, from 0 to below 1");
  self.spec.onboard.body_p_camera =
      f.vec3_within("position", self.spec.onboard.body_p_camera, "{x, y, z} (m, body FRD, from the CoM)", kBodyExtent);
  if (f.has("tilt_deg")) {
    // The optical axis pitched down from the body x axis (0: forward, the D455 mount; 90: straight
    // down, the virtual-camera IBVS setup). Image x stays along body y.
    const double tilt = f.number("tilt_deg", 0.0, Range::kFinite, "deg");
    if (tilt < 0.0 || tilt > 90.0) f.bad("tilt_deg", "= " + fmt(tilt) + " deg: from 0 (forward) to 90 (straight down)");
    const Eigen::Matrix3d forward = (Eigen::Matrix3d() << 0, 0, 1, 1, 0, 0, 0, 1, 0).finished();
    self.spec.onboard.body_R_camera = Eigen::AngleAxisd(-deg_to_rad(tilt), Eigen::Vector3d::UnitY()).toRotationMatrix() * forward;
  }
}

// imu{ spike_rate, spike_gyro, spike_accel }: single corrupted samples.
void apply_imu_faults(ImuSpec& m, Fields& f) {
  m.spike_rate = f.number("spike_rate", m.spike_rate, Range::kNonNegative, "spikes/s");
  if (m.spike_rate > m.rate_hz) {
    f.bad("spike_rate", "= " + fmt(m.spike_rate) + " spikes/s exceeds the sample rate " + fmt(m.rate_hz) +
                            " Hz: at most one spike per sample (e.g. spike_rate = 2)");
  }
  m.spike_gyro = f.number("spike_gyro", m.spike_gyro, Range::kNonNegative, "rad/s");
  m.spike_accel = f.number("spike_accel", m.spike_accel, Range::kNonNegative, "m/s^2");
  if (m.spike_rate > 0.0 && m.spike_gyro == 0.0 && m.spike_accel == 0.0) {
    f.bad("spike_rate", "is set but spike_gyro and spike_accel are 0: give a spike size, e.g. spike_gyro = 20 (rad/s)");
  }
}

void apply_imu(Impl& self, Fields& f) {
  ImuSpec& m = self.spec.imu;
  m.rate_hz = f.number_in("rate_hz", m.rate_hz, 1.0, kMaxRate, "Hz");
  m.gyro_noise_density = f.number("gyro_noise_density", m.gyro_noise_density, Range::kNonNegative, "rad/s/sqrt(Hz)");
  m.accel_noise_density = f.number("accel_noise_density", m.accel_noise_density, Range::kNonNegative, "m/s^2/sqrt(Hz)");
  m.gyro_random_walk = f.number("gyro_random_walk", m.gyro_random_walk, Range::kNonNegative, "rad/s^2/sqrt(Hz)");
  m.accel_random_walk = f.number("accel_random_walk", m.accel_random_walk, Range::kNonNegative, "m/s^3/sqrt(Hz)");
  m.gyro_turn_on_bias = f.number("gyro_turn_on_bias", m.gyro_turn_on_bias, Range::kNonNegative, "rad/s");
  m.accel_turn_on_bias = f.number("accel_turn_on_bias", m.accel_turn_on_bias, Range::kNonNegative, "m/s^2");
  m.gyro_range = f.number("gyro_range", m.gyro_range, Range::kPositive, "rad/s");
  m.accel_range = f.number("accel_range", m.accel_range, Range::kPositive, "m/s^2");
  apply_imu_faults(m, f);
}

// The flight controller's body-rate PID (engine/vehicle/rate_controller.hpp), per axis {roll, pitch,
// yaw}: how fast the rate loop follows the iMPC's commands.
void apply_rate_gains(RateGains& g, Fields& f) {
  g.kp = f.vec3("rate_kp", g.kp, "{roll, pitch, yaw} (1/s)");
  g.ki = f.vec3("rate_ki", g.ki, "{roll, pitch, yaw} (1/s^2)");
  g.kd = f.vec3("rate_kd", g.kd, "{roll, pitch, yaw}");
  if ((g.kp.array() <= 0.0).any()) f.bad("rate_kp", "must be positive on every axis");
  if ((g.ki.array() < 0.0).any()) f.bad("rate_ki", "must not be negative");
  if ((g.kd.array() < 0.0).any()) f.bad("rate_kd", "must not be negative");
}

void apply_airframe(Impl& self, Fields& f) {
  QuadrotorParams& a = self.spec.airframe;
  a.motor.time_constant = f.number("motor_time_constant", a.motor.time_constant, Range::kPositive, "s");
  a.motor.max_thrust = f.number("motor_max_thrust", a.motor.max_thrust, Range::kPositive, "N");
  a.yaw_moment_coefficient = f.number("yaw_moment_coefficient", a.yaw_moment_coefficient, Range::kNonNegative, "m");
  a.linear_drag = f.vec3("linear_drag", a.linear_drag, "{x, y, z} (N per m/s, body)");
  if ((a.linear_drag.array() < 0.0).any()) f.bad("linear_drag", "must not be negative");
  a.controller_gyro_noise = f.number("controller_gyro_noise", a.controller_gyro_noise, Range::kNonNegative, "rad/s");
  apply_rate_gains(a.rate, f);
}

void apply_controller(Impl& self, Fields& f, lua_State* L) {
  FlightComputerSettings& fc = self.spec.onboard;
  // The preset first: every other key given with it overrides the preset's value.
  if (f.has("preset")) {
    const std::string preset = f.choice("preset", to_string(fc.preset), {"rvs", "paper"});
    apply_controller_preset(preset == "paper" ? ControllerPreset::kPaper : ControllerPreset::kRvs, &fc);
  }
  const char* current = fc.task == Task::kAvoid ? "avoid" : fc.task == Task::kHoverTwoTargets ? "hover" : "hover-one";
  const std::string task = f.choice("task", current, {"avoid", "hover", "hover-one"});
  if (f.has("task")) self.task_where = self.key_where(caller_where(L), "task");
  fc.task = task == "avoid" ? Task::kAvoid : task == "hover" ? Task::kHoverTwoTargets : Task::kHoverOneTarget;
  // The MPC parameters belong to the task's controller (hover and avoid keep separate settings).
  ImpcSettings& m = fc.task_mpc();
  m.horizon = f.integer("horizon", m.horizon, 1, 200);
  m.max_iterations = f.integer("iterations", m.max_iterations, 1, 100);
  m.dt = f.number_in("dt", m.dt, kTick, 1.0, "s");  // the iMPC runs on whole physics ticks
  m.tolerance = f.number("tolerance", m.tolerance, Range::kNonNegative);
  m.line_search_halvings = f.integer("line_search", m.line_search_halvings, 0, 30);
  m.safe_distance = f.number("safe_distance", m.safe_distance, Range::kPositive, "m");
  m.obstacle_weight = f.number("obstacle_weight", m.obstacle_weight, Range::kNonNegative);
  m.miss_distance = f.number("miss_distance", m.miss_distance, Range::kNonNegative, "m");
  m.miss_weight = f.number("miss_weight", m.miss_weight, Range::kNonNegative);
  const std::string miss_model = f.choice("miss_model", to_string(m.miss_model), {"relative", "position", "ballistic"});
  for (auto model : {ImpcSettings::MissModel::kRelative, ImpcSettings::MissModel::kPosition, ImpcSettings::MissModel::kBallistic}) {
    if (miss_model == to_string(model)) m.miss_model = model;
  }
  const std::string miss_at = f.choice("miss_at", to_string(m.miss_at), {"horizon-end", "crossing"});
  m.miss_at = miss_at == "crossing" ? ImpcSettings::MissStage::kCrossing : ImpcSettings::MissStage::kHorizonEnd;
  const std::string terminal = f.choice("terminal", m.terminal == ImpcSettings::Terminal::kLqr ? "lqr" : "weights", {"lqr", "weights"});
  m.terminal = terminal == "lqr" ? ImpcSettings::Terminal::kLqr : ImpcSettings::Terminal::kWeights;
  m.lqr_horizon = f.number_in("lqr_horizon", m.lqr_horizon, 0.02, 1000.0, "s");
  const std::string reference =
      f.choice("reference", m.reference == ImpcSettings::Reference::kRollout ? "rollout" : "hover-point", {"rollout", "hover-point"});
  m.reference = reference == "rollout" ? ImpcSettings::Reference::kRollout : ImpcSettings::Reference::kHoverPoint;
  // Q and P_N: the paper's diagonal as one list (p, v, g, r: 3 + 3 + 2 + 2 = 10; one target: 8),
  // or by part, e.g. Q = { p = {125, 40, 45} }.
  for (const char* key : {"Q", "P_N"}) {
    TaskWeights& w = std::string(key) == "Q" ? m.Q : m.P_N;
    if (!f.has(key)) continue;
    f.push(key);
    const bool list = lua_type(L, -1) == LUA_TTABLE && lua_rawlen(L, -1) > 0;
    if (list) {
      const auto n = static_cast<Eigen::Index>(lua_rawlen(L, -1));
      if (n != 10 && n != 8) {
        f.bad(key, "must list the diagonal (p, v, g, r: 3 + 3 + 2 + 2 = 10 numbers; 8 without r), or name parts: " +
                       std::string(key) + " = { p = {…}, v = {…}, g = {…}, r = {…} }; got " + std::to_string(n) + " numbers");
      }
      const Eigen::VectorXd d = f.list_at(-1, key, n, "(the diagonal)");
      w.p = d.segment<3>(0);
      w.v = d.segment<3>(3);
      w.g = d.segment<2>(6);
      if (n == 10) w.r = d.segment<2>(8);
    } else {
      Fields parts(L, -1, f.section() + " " + key, task_weight_parts());
      w.p = parts.vec3("p", w.p, "(weights on the target position, B)");
      w.v = parts.vec3("v", w.v, "(weights on the velocity, B)");
      w.g = parts.vector("g", Eigen::VectorXd(w.g), "(weights on the gravity direction: roll, pitch)");
      w.r = parts.vector("r", Eigen::VectorXd(w.r), "(weights on the target direction: heading, tilt)");
    }
    lua_pop(L, 1);
    const bool negative = (w.p.array() < 0).any() || (w.v.array() < 0).any() || (w.g.array() < 0).any() || (w.r.array() < 0).any();
    if (negative) f.bad(key, "weights must not be negative");
  }
  m.R = f.vector("R", Eigen::VectorXd(m.R), "(omega_x, omega_y, omega_z, a_T)");
  if ((m.R.array() <= 0).any()) f.bad("R", "input weights must be positive (the QP needs R > 0)");
  m.R_change = f.vector("R_change", Eigen::VectorXd(m.R_change), "(omega_x, omega_y, omega_z, a_T)");
  if ((m.R_change.array() < 0).any()) f.bad("R_change", "input-change weights must be non-negative (0: off)");
  m.dive_limit = f.number("dive_limit", m.dive_limit, Range::kNonNegative, "m");
  m.dive_weight = f.number("dive_weight", m.dive_weight, Range::kNonNegative, "");
  m.dive_brake = f.number("dive_brake", m.dive_brake, Range::kNonNegative, "m/s^2");
  m.tilt_limit = f.number_in("tilt_limit", m.tilt_limit, 0.0, 3.14159, "rad");
  m.tilt_weight = f.number("tilt_weight", m.tilt_weight, Range::kNonNegative, "");
  m.climb_start = f.boolean("climb_start", m.climb_start);
  if (m.climb_start && m.reference != ImpcSettings::Reference::kRollout)
    f.bad("climb_start", "needs reference = \"rollout\" (a second start means nothing around the hover point)");
  m.step_damping = f.vector("step_damping", Eigen::VectorXd(m.step_damping), "(omega_x, omega_y, omega_z, a_T)");
  if ((m.step_damping.array() < 0).any()) f.bad("step_damping", "= a damping below 0: each of the four must be non-negative (0: full steps, the paper's; the rvs preset uses {100, 100, 100, 0})");
  m.u_min = f.vector("u_min", Eigen::VectorXd(m.u_min), "(rad/s, rad/s, rad/s, m/s^2)");
  m.u_max = f.vector("u_max", Eigen::VectorXd(m.u_max), "(rad/s, rad/s, rad/s, m/s^2)");
  if ((m.u_min.array() > m.u_max.array()).any()) f.bad("u_min", "must not exceed u_max in any component");
  fc.goal_delay = f.number("goal_delay", fc.goal_delay, Range::kNonNegative, "s");
  m.actuation_delay = f.number_in("actuation_delay", m.actuation_delay, 0.0, 0.2, "s");
  const bool hover_recovers = fc.recovery == FlightComputerSettings::Recovery::kHover;
  const std::string recovery = f.choice("recovery", hover_recovers ? "hover" : "avoid", {"hover", "avoid"});
  fc.recovery = recovery == "hover" ? FlightComputerSettings::Recovery::kHover : FlightComputerSettings::Recovery::kAvoid;
  if (std::string e = m.validate(); !e.empty()) fail(f.section() + ": " + e);
  if (f.has("law")) self.law_where = self.key_where(caller_where(L), "law");
  const std::string law = f.choice("law", to_string(fc.control_law), {"impc", "ibvs"});
  fc.control_law = law == "ibvs" ? ControlLaw::kIbvs : ControlLaw::kImpc;
  if (f.has("ibvs")) {
    f.push("ibvs");
    Fields g(L, -1, f.section() + " ibvs", scenario_key_names("controller.ibvs"));
    IbvsSettings& b = fc.ibvs;
    b.k_position = g.number("k_position", b.k_position, Range::kPositive, "1/s^2");
    b.k_velocity = g.number("k_velocity", b.k_velocity, Range::kPositive, "1/s");
    b.k_yaw = g.number("k_yaw", b.k_yaw, Range::kNonNegative, "1/s");
    b.k_attitude = g.number("k_attitude", b.k_attitude, Range::kPositive, "1/s");
    b.max_tilt = g.number("max_tilt", b.max_tilt, Range::kPositive, "rad");
    b.min_points = g.integer("min_points", b.min_points, 3, kMaxTargets);
    if (std::string e = b.validate(); !e.empty()) fail(g.section() + ": " + e);
    lua_pop(L, 1);
  }
}

void apply_hover(Impl& self, Fields& f) {
  self.spec.onboard.hover_offset = f.vec3_within("offset", self.spec.onboard.hover_offset, "{x, y, z} (m, body FRD: p_h = p0 + offset, p being target i as seen from the drone; {-0.5, 0, 0} moves the drone 0.5 m towards the targets)", kWorldExtent);
  self.spec.onboard.goal_delay = f.number("delay", self.spec.onboard.goal_delay, Range::kNonNegative, "s");
  if (f.has("goal")) {
    if (f.has("offset")) f.bad("goal", "and offset both given: the goal is either a world position or an offset from the first estimate");
    self.spec.has_world_goal = true;
    self.spec.goal_world_p =
        f.vec3_within("goal", self.spec.goal_world_p, "{x, y, z} (m, world NED: where to hover)", kWorldExtent);
    if (!(self.spec.goal_world_p.z() < 0.0)) {
      f.bad("goal", "z = " + fmt(self.spec.goal_world_p.z()) + " m is not above the ground: NED has z down, so use z < 0");
    }
  }
  self.spec.goal_yaw_deg = f.number("goal_yaw_deg", self.spec.goal_yaw_deg, Range::kFinite, "deg");
}

// The keys each declaration accepts are the key table's (scenario_keys.cpp), which --print and the
// README's table of keys read too.
const std::vector<std::string>& section_keys(const std::string& section) { return scenario_key_names(section); }

// Reads the table at `index` as section{…} into the spec.
void apply_section(Impl& self, lua_State* L, const std::string& section, int index) {
  Fields f(L, index, section + "{}", section_keys(section));
  if (section == "scenario") apply_scenario(self, f);
  else if (section == "drone") apply_drone(self, f);
  else if (section == "camera") apply_camera(self, f);
  else if (section == "imu") apply_imu(self, f);
  else if (section == "airframe") apply_airframe(self, f);
  else if (section == "hover") apply_hover(self, f);
  else apply_controller(self, f, L);
}


int l_drone_call(Impl& self, lua_State* L) {  // drone{…}: drone is a table with a __call
  self.declaring("drone{}");
  apply_section(self, L, "drone", 2);
  return 0;
}

int l_targets(Impl& self, lua_State* L) {
  self.declaring("targets{}");
  if (lua_type(L, 1) != LUA_TTABLE) fail("targets{} expects a list of targets, e.g. targets{ {position = {3, -0.25, -1.5}}, {position = {3, 0.25, -1.5}} }");
  const auto n = static_cast<int>(lua_rawlen(L, 1));
  lua_pushnil(L);
  int entries = 0;
  while (lua_next(L, 1)) {
    lua_pop(L, 1);
    ++entries;
  }
  if (entries != n) fail("targets{} expects a plain list of targets {…}, {…}; found named keys");
  if (n < 1 || n > kMaxTargets) {
    fail("targets{}: " + std::to_string(n) + " targets given; 1 to " + std::to_string(kMaxTargets) +
         " are supported (task hover-one needs 1, hover and avoid 2 or more)");
  }
  std::vector<TargetLayout> targets;
  for (int i = 1; i <= n; ++i) {
    lua_rawgeti(L, 1, i);
    Fields f(L, -1, "targets{} entry " + std::to_string(i), scenario_key_names("targets"));
    if (!f.has("position")) fail(f.section() + ": needs a position = {x, y, z} (m, world NED)");
    TargetLayout t;
    t.world_p = f.vec3_within("position", t.world_p, "{x, y, z} (m, world NED)", kWorldExtent);
    t.radius = f.number_up_to("radius", t.radius, Range::kPositive, 100.0, "m");
    targets.push_back(t);
    lua_pop(L, 1);
  }
  self.spec.targets = targets;
  self.targets_where = caller_where(L);
  return 0;
}

}  // namespace dsl
}  // namespace rvs::engine
