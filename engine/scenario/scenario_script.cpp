// The scenario DSL on the sandboxed Lua state (see scenario_script.hpp and README.md). Each DSL
// function is a C callback that reads its table through `Fields` (lua_fields.hpp), which checks
// every key against the section's known keys (with a suggestion for a misspelt one), every type
// and every range.
// Mistakes are C++ UserError exceptions inside a callback, turned into a Lua error that carries the
// calling line (luaL_where) only after every C++ object of the callback is gone: Lua unwinds with
// longjmp, which must not cross live destructors.
#include "engine/scenario/scenario_script.hpp"

#include <lua.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>

#include "engine/core/random.hpp"
#include "engine/scenario/lua_fields.hpp"
#include "engine/sim/ballistics.hpp"

namespace rvs::engine {
namespace {

using namespace lua_fields;

constexpr double kTick = 1e-3;  // s: the simulation's step; events fire on whole ticks
constexpr double kMaxDuration = 3600.0;       // s: the longest run (and the latest event)
constexpr double kMaxRate = 1.0 / kTick;      // Hz: no sensor or output faster than the physics
constexpr double kMinRate = 0.01;             // Hz: a period the tick counters can hold
constexpr double kWorldExtent = 1000.0;       // m: every position within ±this of the origin
constexpr double kBodyExtent = 10.0;          // m: a point on the drone, from its centre of mass
constexpr std::size_t kMaxScriptBytes = 1u << 20;  // a scenario file
// The camera's frames in flight (capture to delivery) are allocated up front; this many pixels
// over all of them keeps that within a few hundred MB.
constexpr double kMaxPixelsInFlight = 8e6;
// Hz: every frame is rendered and processed; RGB-D cameras stop at about 90 frames per second.
constexpr double kMaxCameraRate = 100.0;
// Event calls in one tick: an event that schedules another for the same tick (at(sim.time(), f))
// could otherwise chain without end, each link a new entry.
constexpr std::size_t kMaxCallsPerTick = 100000;

const std::vector<std::string> kSections = {"scenario", "drone", "controller", "hover", "camera", "imu", "airframe"};

}  // namespace

struct ScenarioScriptLua::Impl {
  explicit Impl(const ScenarioLoadOptions& o)
      : load_limit_text(fmt(o.limits.load_seconds) + " s of Lua at load"),
        tick_limit_text(fmt(o.limits.tick_event_seconds) + " s of Lua in the events of one simulated tick"),
        run_limit_text(fmt(o.limits.run_event_seconds) + " s of Lua in the events of a whole run"),
        lua(o.limits),
        options(o) {}

  struct Timed {
    std::int64_t tick = 0;         // when it fires next
    std::int64_t every_ticks = 0;  // 0: once (at)
    int fn = LUA_NOREF;
    std::string where;
    bool done = false;
  };
  struct When {
    int predicate = LUA_NOREF, fn = LUA_NOREF;
    std::string where;
    bool done = false;
  };
  struct Override {
    std::string section, key, value, text;
  };

  // The deadlines' texts, which the sandbox refers to (so declared before it, destroyed after it).
  const std::string load_limit_text, tick_limit_text, run_limit_text;
  LuaSandbox lua;
  ScenarioLoadOptions options;
  ScenarioSpec spec;
  std::string chunk;
  std::vector<std::string> source_lines;  // of the chunk, to find a key's own line
  std::string law_where;                  // file:line of controller{ law = … }, for cross-section errors
  Random rng{0};
  bool loading = true;
  SimulationControl* sim = nullptr;  // set during event calls
  std::vector<Timed> timed;
  std::vector<When> whens;
  std::vector<Override> overrides;
  std::vector<RandomDraw> draws;
  std::size_t pending = 0;          // at/every/when not yet done
  std::size_t finished = 0;         // done entries still in `timed` and `whens`
  std::size_t calls_this_tick = 0;
  double event_seconds_used = 0.0;  // Lua wall time of all event calls so far

  // Records a load-time draw. An optional string argument after the numbers names it for sweeps
  // (random.uniform(4, 12, "speed")).
  double drawn(lua_State* L, const char* call, double value, int name_arg) {
    if (!loading) return value;
    std::string name;
    if (lua_gettop(L) >= name_arg) {
      if (lua_type(L, name_arg) != LUA_TSTRING) {
        fail(std::string(call) + ": argument " + std::to_string(name_arg) + " names the draw and must be a string; got " +
             describe_value(L, name_arg));
      }
      std::size_t n = 0;
      const char* text = lua_tolstring(L, name_arg, &n);
      if (n > kMaxText || !is_clean_text(text, n)) {
        fail(std::string(call) + ": the draw's name must be text (valid UTF-8, no NUL byte, at most " + std::to_string(kMaxText) +
             " bytes)");
      }
      name.assign(text, n);
    }
    draws.push_back({caller_where(L), call, value, name});
    return value;
  }

  void load(const std::string& text, const std::string& chunk_name);
  void install();
  void parse_overrides();
  void apply_overrides();
  void check_after_load();
  void call_event(int fn, int nresults, const std::string& where, const LuaSandbox::Deadline& deadline);
  LuaSandbox::Deadline tick_deadline() const;
  void retire(int* ref);
  void compact_events();
  std::string key_where(const std::string& call_where, const std::string& key) const;
  LuaSandbox::Deadline load_deadline() const { return LuaSandbox::deadline_in(options.limits.load_seconds, load_limit_text); }
  void reseed(std::uint64_t seed) { rng = Random(seed ^ 0x5c3e7a91d2b4f068ULL); }  // its own stream

  SimulationControl& running(const char* what) {
    if (!sim) fail(std::string(what) + " acts on the running simulation: call it inside an event, e.g. at(3.0, function() " + what + " end)");
    return *sim;
  }
  bool declared = false;  // any declaration at all: a file without one is not a scenario
  void declaring(const char* what) {
    declared = true;
    if (!loading) fail(std::string(what) + " declares the scenario: call it at the top level of the script, not inside an event");
  }
};

namespace {

using Impl = ScenarioScriptLua::Impl;
using Method = int (*)(Impl&, lua_State*);

// The C boundary: runs a DSL function and turns a UserError (or an impossible action) into a Lua
// error naming the calling line.
template <Method M>
int thunk(lua_State* L) {
  Impl& self = *static_cast<Impl*>(lua_touserdata(L, lua_upvalueindex(1)));
  char message[2048], where[512];
  try {
    return M(self, L);
  } catch (const UserError& e) {
    std::snprintf(message, sizeof message, "%s", e.message.c_str());
    std::snprintf(where, sizeof where, "%s", self.key_where(caller_where(L), e.key).c_str());
  } catch (const std::exception& e) {  // an impossible action (a throw that cannot reach), …
    std::snprintf(message, sizeof message, "%s", e.what());
    std::snprintf(where, sizeof where, "%s", caller_where(L).c_str());
  }
  lua_pushfstring(L, "%s%s%s", where, where[0] ? ": " : "", message);
  return lua_error(L);
}

// ---- declarations -------------------------------------------------------------------------------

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
  const std::string p = f.choice("perception", s.perception == PerceptionMode::kCamera ? "camera" : "oracle", {"camera", "oracle"});
  s.perception = p == "camera" ? PerceptionMode::kCamera : PerceptionMode::kOracle;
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
  c.width = f.integer("width", c.width, 16, 1280);
  c.height = f.integer("height", c.height, 16, 800);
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
    self.spec.onboard.body_R_camera = Eigen::AngleAxisd(-tilt * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix() * forward;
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

void apply_airframe(Impl& self, Fields& f) {
  QuadrotorParams& a = self.spec.airframe;
  a.motor.time_constant = f.number("motor_time_constant", a.motor.time_constant, Range::kPositive, "s");
  a.motor.max_thrust = f.number("motor_max_thrust", a.motor.max_thrust, Range::kPositive, "N");
  a.yaw_moment_coefficient = f.number("yaw_moment_coefficient", a.yaw_moment_coefficient, Range::kNonNegative, "m");
  a.linear_drag = f.vec3("linear_drag", a.linear_drag, "{x, y, z} (N per m/s, body)");
  if ((a.linear_drag.array() < 0.0).any()) f.bad("linear_drag", "must not be negative");
  a.controller_gyro_noise = f.number("controller_gyro_noise", a.controller_gyro_noise, Range::kNonNegative, "rad/s");
}

void apply_controller(Impl& self, Fields& f, lua_State* L) {
  FlightComputerSettings& fc = self.spec.onboard;
  const char* current = fc.task == Task::kAvoid ? "avoid" : fc.task == Task::kHoverTwoTargets ? "hover" : "hover-one";
  const std::string task = f.choice("task", current, {"avoid", "hover", "hover-one"});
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
  const std::string terminal = f.choice("terminal", m.terminal == ImpcSettings::Terminal::kLqr ? "lqr" : "weights", {"lqr", "weights"});
  m.terminal = terminal == "lqr" ? ImpcSettings::Terminal::kLqr : ImpcSettings::Terminal::kWeights;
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
      Fields parts(L, -1, f.section() + " " + key, {"p", "v", "g", "r"});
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
  m.u_min = f.vector("u_min", Eigen::VectorXd(m.u_min), "(rad/s, rad/s, rad/s, m/s^2)");
  m.u_max = f.vector("u_max", Eigen::VectorXd(m.u_max), "(rad/s, rad/s, rad/s, m/s^2)");
  if ((m.u_min.array() > m.u_max.array()).any()) f.bad("u_min", "must not exceed u_max in any component");
  fc.goal_delay = f.number("goal_delay", fc.goal_delay, Range::kNonNegative, "s");
  fc.actuation_delay = f.number("actuation_delay", fc.actuation_delay, Range::kNonNegative, "s");
  const bool hover_recovers = fc.recovery == FlightComputerSettings::Recovery::kHover;
  const std::string recovery = f.choice("recovery", hover_recovers ? "hover" : "avoid", {"hover", "avoid"});
  fc.recovery = recovery == "hover" ? FlightComputerSettings::Recovery::kHover : FlightComputerSettings::Recovery::kAvoid;
  if (std::string e = m.validate(); !e.empty()) fail(f.section() + ": " + e);
  if (f.has("law")) self.law_where = self.key_where(caller_where(L), "law");
  const std::string law = f.choice("law", to_string(fc.control_law), {"impc", "ibvs"});
  fc.control_law = law == "ibvs" ? ControlLaw::kIbvs : ControlLaw::kImpc;
  if (f.has("ibvs")) {
    f.push("ibvs");
    Fields g(L, -1, f.section() + " ibvs", {"k_position", "k_velocity", "k_yaw", "k_attitude", "max_tilt", "min_points"});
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

const std::vector<std::string> kControllerKeys = {"task", "horizon", "iterations", "dt", "tolerance", "line_search", "safe_distance",
                                                  "obstacle_weight", "terminal", "reference", "Q", "P_N", "R",
                                                  "u_min", "u_max", "goal_delay", "actuation_delay", "recovery", "law", "ibvs"};

void apply_hover(Impl& self, Fields& f) {
  self.spec.onboard.hover_offset = f.vec3_within("offset", self.spec.onboard.hover_offset, "{x, y, z} (m, body: p_h = p0 + offset)", kWorldExtent);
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

const std::vector<std::string>& section_keys(const std::string& section) {
  static const std::vector<std::string> scenario = {"name", "description", "duration", "seed", "perception", "telemetry_rate_hz", "kind"};
  static const std::vector<std::string> drone = {"position", "yaw_deg"};
  static const std::vector<std::string> camera = {"width", "height", "hfov_deg", "rate_hz", "latency", "min_range", "max_range",
                                                  "disparity_sigma", "baseline", "speckle", "pixel_sigma", "frame_drop", "position",
                                                  "tilt_deg"};
  static const std::vector<std::string> imu = {"rate_hz", "gyro_noise_density", "accel_noise_density", "gyro_random_walk",
                                               "accel_random_walk", "gyro_turn_on_bias", "accel_turn_on_bias", "gyro_range",
                                               "accel_range", "spike_rate", "spike_gyro", "spike_accel"};
  static const std::vector<std::string> airframe = {"motor_time_constant", "motor_max_thrust", "yaw_moment_coefficient",
                                                    "linear_drag", "controller_gyro_noise"};
  static const std::vector<std::string> hover = {"offset", "delay", "goal", "goal_yaw_deg"};
  if (section == "scenario") return scenario;
  if (section == "drone") return drone;
  if (section == "camera") return camera;
  if (section == "imu") return imu;
  if (section == "airframe") return airframe;
  if (section == "hover") return hover;
  return kControllerKeys;
}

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

template <const char* kName>
int l_section(Impl& self, lua_State* L) {
  self.declaring((std::string(kName) + "{}").c_str());
  apply_section(self, L, kName, 1);
  return 0;
}
constexpr char kScenario[] = "scenario", kController[] = "controller", kHover[] = "hover", kCamera[] = "camera",
               kImu[] = "imu", kAirframe[] = "airframe";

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
    Fields f(L, -1, "targets{} entry " + std::to_string(i), {"position", "radius"});
    if (!f.has("position")) fail(f.section() + ": needs a position = {x, y, z} (m, world NED)");
    TargetLayout t;
    t.world_p = f.vec3_within("position", t.world_p, "{x, y, z} (m, world NED)", kWorldExtent);
    t.radius = f.number_up_to("radius", t.radius, Range::kPositive, 100.0, "m");
    targets.push_back(t);
    lua_pop(L, 1);
  }
  self.spec.targets = targets;
  return 0;
}

// after_event = 2 or after_event = "shove"
void read_event_reference(Fields& f, lua_State* L, ExpectClause* c) {
  if (!f.has("after_event")) return;
  const int type = f.push("after_event");
  if (type == LUA_TSTRING) {
    c->after_event_name = lua_tostring(L, -1);
    lua_pop(L, 1);
    return;
  }
  lua_pop(L, 1);
  if (type != LUA_TNUMBER) f.bad("after_event", "must be an event number (1 for the first event that fires) or an event's name");
  c->after_event = f.integer("after_event", 0, 1, 1000000);
}

// expect{ commands_bounded = true, max_filter_resets = n, min_filter_resets = n, min_collisions = n,
// min_imu_rejected = n }; max_estimate_error goes with position_error (a bound, or
// {below, after, after_event}).
void read_fault_expectations(Fields& f, const ExpectClause& base, std::vector<ExpectClause>* out) {
  using Kind = ExpectClause::Kind;
  if (f.has("commands_bounded")) {
    if (!f.boolean("commands_bounded", true)) {
      f.bad("commands_bounded", "= false checks nothing; leave it out, or write commands_bounded = true");
    }
    ExpectClause c = base;
    c.kind = Kind::kCommandsBounded;
    out->push_back(c);
  }
  for (auto [key, kind] : {std::pair{"max_filter_resets", Kind::kMaxFilterResets}, std::pair{"min_filter_resets", Kind::kMinFilterResets},
                           std::pair{"min_collisions", Kind::kMinCollisions}, std::pair{"min_imu_rejected", Kind::kMinImuRejected}}) {
    if (!f.has(key)) continue;
    ExpectClause c = base;
    c.kind = kind;
    c.limit = f.integer(key, 0, 0, 100000000);
    out->push_back(c);
  }
}

int l_expect(Impl& self, lua_State* L) {
  self.declaring("expect{}");
  Fields f(L, 1, "expect{}",
           {"no_collision", "min_clearance", "min_altitude", "position_error", "orientation_error", "recovered", "reached",
            "max_solve_ms", "commands_bounded", "max_filter_resets", "min_filter_resets", "min_collisions",
            "min_imu_rejected", "max_estimate_error", "would_hit", "max_speed", "max_drift"});
  ExpectClause base;
  base.where = caller_where(L);
  std::vector<ExpectClause>& out = self.spec.expect.clauses;
  using Kind = ExpectClause::Kind;
  if (f.has("no_collision")) {
    if (!f.boolean("no_collision", true)) f.bad("no_collision", "= false checks nothing; leave it out, or write no_collision = true");
    ExpectClause c = base;
    c.kind = Kind::kNoCollision;
    out.push_back(c);
  }
  for (auto [key, kind, unit] : {std::tuple{"min_clearance", Kind::kMinClearance, "m"}, std::tuple{"min_altitude", Kind::kMinAltitude, "m"},
                                 std::tuple{"max_solve_ms", Kind::kMaxSolveTime, "ms"}}) {
    if (!f.has(key)) continue;
    ExpectClause c = base;
    c.kind = kind;
    c.limit = f.number(key, 0.0, kind == Kind::kMaxSolveTime ? Range::kPositive : Range::kNonNegative, unit);
    out.push_back(c);
  }
  for (auto [key, kind, unit] : {std::tuple{"position_error", Kind::kPositionError, "m"},
                                 std::tuple{"orientation_error", Kind::kOrientationError, "rad"},
                                 std::tuple{"max_estimate_error", Kind::kMaxEstimateError, "m"},
                                 std::tuple{"max_speed", Kind::kMaxSpeed, "m/s"}, std::tuple{"max_drift", Kind::kMaxDrift, "m"}}) {
    if (!f.has(key)) continue;
    ExpectClause c = base;
    c.kind = kind;
    if (f.push(key) == LUA_TNUMBER) {  // position_error = 0.3: the whole run
      lua_pop(L, 1);
      c.limit = f.number(key, 0.0, Range::kPositive, unit);
    } else {
      Fields g(L, -1, std::string("expect{} ") + key, {"below", "after", "after_event"});
      if (!g.has("below")) g.bad("below", std::string("is missing: the bound, e.g. ") + key + " = {below = 0.15, after = 2.5}");
      c.limit = g.number("below", 0.0, Range::kPositive, unit);
      c.after = g.number("after", 0.0, Range::kNonNegative, "s");
      read_event_reference(g, L, &c);
      lua_pop(L, 1);
    }
    out.push_back(c);
  }
  read_fault_expectations(f, base, &out);
  if (f.has("would_hit")) {  // would_hit = true (every throw) or would_hit = "name"
    ExpectClause c = base;
    c.kind = Kind::kWouldHit;
    if (f.push("would_hit") == LUA_TSTRING) {
      c.after_event_name = lua_tostring(L, -1);
      lua_pop(L, 1);
    } else {
      lua_pop(L, 1);
      if (!f.boolean("would_hit", true)) f.bad("would_hit", "= false checks nothing; leave it out, or write would_hit = true (every throw) or would_hit = \"name\"");
    }
    out.push_back(c);
  }
  if (f.has("recovered")) {
    f.push("recovered");
    Fields g(L, -1, "expect{} recovered", {"position_error", "orientation_error", "within", "after_event"});
    ExpectClause c = base;
    c.kind = Kind::kRecovered;
    if (!g.has("within")) g.bad("within", "is missing: the time allowed (s), e.g. recovered = {position_error = 0.3, within = 5}");
    c.limit = g.number("within", 0.0, Range::kPositive, "s");
    c.position_bound = g.number("position_error", -1.0, Range::kPositive, "m");
    c.orientation_bound = g.number("orientation_error", -1.0, Range::kPositive, "rad");
    if (c.position_bound < 0.0 && c.orientation_bound < 0.0) {
      g.bad("position_error", "or orientation_error is needed: the bound to recover to");
    }
    read_event_reference(g, L, &c);
    lua_pop(L, 1);
    out.push_back(c);
  }
  if (f.has("reached")) {  // reached = {position_error = 0.2, within = 3.8}: from the goal being set
    f.push("reached");
    Fields g(L, -1, "expect{} reached", {"position_error", "within", "after_event"});
    ExpectClause c = base;
    c.kind = Kind::kReached;
    if (!g.has("within")) g.bad("within", "is missing: the time allowed (s), e.g. reached = {position_error = 0.2, within = 3.8}");
    if (!g.has("position_error")) g.bad("position_error", "is missing: the distance to reach (m), e.g. reached = {position_error = 0.2, within = 3.8}");
    c.limit = g.number("within", 0.0, Range::kPositive, "s");
    c.position_bound = g.number("position_error", -1.0, Range::kPositive, "m");
    read_event_reference(g, L, &c);
    lua_pop(L, 1);
    out.push_back(c);
  }
  return 0;
}

// ---- scheduling ---------------------------------------------------------------------------------

std::int64_t now_tick(const Impl& self) { return self.sim ? std::llround(self.sim->time() / kTick) : 0; }

int function_ref(lua_State* L, int index, const char* what) {
  if (lua_type(L, index) != LUA_TFUNCTION) {
    fail(std::string(what) + " must be a function, e.g. function() throw{…} end; got " + describe_value(L, index));
  }
  lua_pushvalue(L, index);
  return luaL_ref(L, LUA_REGISTRYINDEX);
}

double time_argument(lua_State* L, int index, const char* call) {
  if (lua_type(L, index) != LUA_TNUMBER) fail(std::string(call) + ": the first argument must be a time in seconds; got " + describe_value(L, index));
  const double t = lua_tonumber(L, index);
  if (!std::isfinite(t)) fail(std::string(call) + ": the time is " + fmt(t) + "; it must be a finite number of seconds");
  if (t > kMaxDuration) {
    fail(std::string(call) + ": the time is " + fmt(t) + " s, after the end of any run (a run lasts at most " + fmt(kMaxDuration) +
         " s); use a time within scenario{duration}");
  }
  return t;
}

// Refuses one more at/every/when when too many are pending: every one is called each tick it is due
// (a `when` every tick), and their Lua time per tick is bounded.
void schedule_check(const Impl& self) {
  const std::size_t most = self.options.limits.max_pending_events;
  if (self.pending >= most) {
    fail("too many events scheduled: " + std::to_string(self.pending) + " at/every/when are pending, at most " +
         std::to_string(most) + "; schedule fewer, or let an every() return false to stop");
  }
}

int l_at(Impl& self, lua_State* L) {
  schedule_check(self);
  const double t = time_argument(L, 1, "at(t, fn)");
  const std::int64_t tick = std::llround(t / kTick);
  if (t < 0.0 || tick < now_tick(self)) {
    fail("at(" + fmt(t) + ", …) is in the past (now t = " + fmt(now_tick(self) * kTick) +
         " s): events run forward in time; use at(sim.time() + dt, …) inside an event");
  }
  Impl::Timed e;
  e.tick = tick;
  e.where = caller_where(L);
  e.fn = function_ref(L, 2, "at(t, fn): fn");
  self.timed.push_back(e);
  ++self.pending;
  return 0;
}

int l_every(Impl& self, lua_State* L) {
  schedule_check(self);
  const double dt = time_argument(L, 1, "every(dt, fn)");
  if (dt < kTick) fail("every(" + fmt(dt) + ", …): the period must be at least the simulation step, 0.001 s");
  Impl::Timed e;
  e.every_ticks = std::llround(dt / kTick);
  e.tick = now_tick(self) + e.every_ticks;
  e.where = caller_where(L);
  e.fn = function_ref(L, 2, "every(dt, fn): fn");
  self.timed.push_back(e);
  ++self.pending;
  return 0;
}

int l_when(Impl& self, lua_State* L) {
  schedule_check(self);
  Impl::When w;
  w.where = caller_where(L);
  w.predicate = function_ref(L, 1, "when(predicate, fn): predicate");
  w.fn = function_ref(L, 2, "when(predicate, fn): fn");
  self.whens.push_back(w);
  ++self.pending;
  return 0;
}

// ---- actions --------------------------------------------------------------------------------------

std::string event_name(Fields& f) { return f.string("name", ""); }

int l_throw(Impl& self, lua_State* L) {
  SimulationControl& sim = self.running("throw{…}");
  Fields f(L, 1, "throw{}", {"from", "at", "speed", "velocity", "radius", "mass", "drag", "drag_coefficient", "restitution", "name"});
  ThrowSpec th;
  if (!f.has("from")) f.bad("from", "is missing: the launch point {x, y, z} (m, world NED)");
  th.world_from = f.vec3_within("from", th.world_from, "{x, y, z} (m, world NED)", kWorldExtent);
  th.ball.radius = f.number_up_to("radius", th.ball.radius, Range::kPositive, 10.0, "m");
  th.ball.mass = f.number_up_to("mass", th.ball.mass, Range::kPositive, 1000.0, "kg");
  th.ball.air_drag = f.boolean("drag", th.ball.air_drag);
  th.ball.drag_coefficient = f.number("drag_coefficient", th.ball.drag_coefficient, Range::kNonNegative);
  th.ball.restitution = f.number("restitution", th.ball.restitution, Range::kNonNegative);
  if (f.has("velocity")) {
    if (f.has("at") || f.has("speed")) f.bad("velocity", "and at/speed both given: give either velocity = {vx, vy, vz} or at = \"drone\" with a speed");
    th.at_drone = false;
    th.world_velocity = f.vec3("velocity", th.world_velocity, "{vx, vy, vz} (m/s, world NED)");
  } else {
    if (!f.has("speed")) f.bad("speed", "is missing: throw{ from = {…}, at = \"drone\", speed = 7.4 } (m/s), or give velocity = {vx, vy, vz}");
    th.speed = f.number_up_to("speed", th.speed, Range::kPositive, 1000.0, "m/s");
    if (f.push("at") == LUA_TTABLE) {  // at a fixed point: aim here, the same way as at the drone
      lua_pop(L, 1);
      const Eigen::Vector3d to = f.vec3_within("at", Eigen::Vector3d::Zero(), "{x, y, z} (m, world NED), or \"drone\"", kWorldExtent);
      BallFlight flight;
      flight.radius = th.ball.radius;
      flight.mass = th.ball.mass;
      flight.air_drag = th.ball.air_drag;
      flight.drag_coefficient = th.ball.drag_coefficient;
      flight.air_density = th.ball.air_density;
      th.at_drone = false;
      th.world_velocity = aim_throw(th.world_from, to, th.speed, flight);
    } else {
      lua_pop(L, 1);
      f.choice("at", "drone", {"drone"});
      th.at_drone = true;
    }
  }
  lua_pushinteger(L, sim.throw_ball(th, event_name(f)));
  return 1;
}

int l_push(Impl& self, lua_State* L) {
  SimulationControl& sim = self.running("push{…}");
  Fields f(L, 1, "push{}", {"force", "frame", "point", "duration", "name"});
  if (!f.has("force")) f.bad("force", "is missing: {fx, fy, fz} (N)");
  if (!f.has("duration")) f.bad("duration", "is missing: how long the force acts (s)");
  ForceDisturbance d;
  d.force = f.vec3("force", d.force, "{fx, fy, fz} (N)");
  d.frame = f.choice("frame", "world", {"world", "body"}) == "world" ? Frame::kWorld : Frame::kBody;
  d.body_point = f.vec3_within("point", d.body_point, "{x, y, z} (m, body, from the CoM)", kBodyExtent);
  d.duration = f.number_up_to("duration", 0.0, Range::kPositive, kMaxDuration, "s");
  lua_pushinteger(L, sim.push(d, event_name(f)));
  return 1;
}

int l_spin(Impl& self, lua_State* L) {
  SimulationControl& sim = self.running("spin{…}");
  Fields f(L, 1, "spin{}", {"rate", "rate_deg", "torque", "frame", "duration", "name"});
  const int given = f.has("rate") + f.has("rate_deg") + f.has("torque");
  if (given != 1) {
    fail("spin{} needs exactly one of rate = {…} (rad/s added to the body rate), rate_deg = {…} (deg/s), or torque = {…} "
         "(N m, with a duration)");
  }
  if (f.has("torque")) {
    if (!f.has("duration")) f.bad("duration", "is missing: how long the torque acts (s)");
    TorqueDisturbance d;
    d.torque = f.vec3("torque", d.torque, "{tx, ty, tz} (N m)");
    d.frame = f.choice("frame", "body", {"world", "body"}) == "world" ? Frame::kWorld : Frame::kBody;
    d.duration = f.number_up_to("duration", 0.0, Range::kPositive, kMaxDuration, "s");
    lua_pushinteger(L, sim.torque(d, event_name(f)));
    return 1;
  }
  if (f.has("duration") || f.has("frame")) fail("spin{}: duration and frame go with torque; a rate impulse is instantaneous and in the body frame");
  const Eigen::Vector3d rate = f.has("rate") ? f.vec3("rate", Eigen::Vector3d::Zero(), "{wx, wy, wz} (rad/s, body)")
                                             : Eigen::Vector3d(f.vec3("rate_deg", Eigen::Vector3d::Zero(), "{wx, wy, wz} (deg/s, body)") * M_PI / 180.0);
  lua_pushinteger(L, sim.spin(rate, event_name(f)));
  return 1;
}

int l_dropout(Impl& self, lua_State* L) {
  SimulationControl& sim = self.running("dropout{…}");
  Fields f(L, 1, "dropout{}", {"target", "duration", "name"});
  if (!f.has("duration")) f.bad("duration", "is missing: how long the target stays hidden (s)");
  int index = -1;
  if (f.has("target")) {
    if (f.push("target") == LUA_TSTRING) {
      lua_pop(L, 1);
      f.choice("target", "all", {"all"});
    } else {
      lua_pop(L, 1);
      const int n = static_cast<int>(self.spec.targets.size());
      index = f.integer("target", 1, 1, n) - 1;
    }
  }
  const double duration = f.number_up_to("duration", 0.0, Range::kPositive, kMaxDuration, "s");
  lua_pushinteger(L, sim.dropout(index, duration, event_name(f)));
  return 1;
}

int l_wind(Impl& self, lua_State* L) {
  SimulationControl& sim = self.running("wind{…}");
  Fields f(L, 1, "wind{}", {"force", "duration", "name"});
  if (!f.has("force")) f.bad("force", "is missing: {fx, fy, fz} (N on the drone, world NED)");
  const Eigen::Vector3d force = f.vec3("force", Eigen::Vector3d::Zero(), "{fx, fy, fz} (N, world NED)");
  const double duration = f.number_up_to("duration", 0.0, Range::kPositive, kMaxDuration, "s");  // absent: steady
  lua_pushinteger(L, sim.wind(force, duration, event_name(f)));
  return 1;
}

// imu_freeze{ duration = s }: the IMU driver repeats its last sample.
int l_imu_freeze(Impl& self, lua_State* L) {
  SimulationControl& sim = self.running("imu_freeze{…}");
  Fields f(L, 1, "imu_freeze{}", {"duration", "name"});
  if (!f.has("duration")) f.bad("duration", "is missing: how long the IMU driver repeats its last sample (s)");
  const double duration = f.number_up_to("duration", 0.0, Range::kPositive, kMaxDuration, "s");
  lua_pushinteger(L, sim.imu_freeze(duration, event_name(f)));
  return 1;
}

// depth_holes{ duration = s, fraction = p, size = px }: blocks of the depth image go missing.
int l_depth_holes(Impl& self, lua_State* L) {
  SimulationControl& sim = self.running("depth_holes{…}");
  Fields f(L, 1, "depth_holes{}", {"duration", "fraction", "size", "name"});
  if (!f.has("duration")) f.bad("duration", "is missing: how long frames lose depth (s)");
  if (!f.has("fraction")) f.bad("fraction", "is missing: the probability that a block of the depth image is lost, e.g. 0.3");
  DepthHoles holes;
  const double duration = f.number_up_to("duration", 0.0, Range::kPositive, kMaxDuration, "s");
  holes.fraction = f.number("fraction", 0.0, Range::kNonNegative);
  if (holes.fraction > 1.0) f.bad("fraction", "= " + fmt(holes.fraction) + ": a probability, from 0 to 1");
  holes.size_px = f.integer("size", holes.size_px, 1, 4096);
  lua_pushinteger(L, sim.depth_holes(holes, duration, event_name(f)));
  return 1;
}

// ---- queries and random ---------------------------------------------------------------------------

void push_vec3(lua_State* L, const Eigen::Vector3d& v) {
  lua_createtable(L, 3, 0);
  for (int i = 0; i < 3; ++i) {
    lua_pushnumber(L, v[i]);
    lua_rawseti(L, -2, i + 1);
  }
}

int l_time(Impl& self, lua_State* L) {
  lua_pushnumber(L, self.running("sim.time()").time());
  return 1;
}
int l_position(Impl& self, lua_State* L) {
  push_vec3(L, self.running("drone.position()").drone_position());
  return 1;
}
int l_velocity(Impl& self, lua_State* L) {
  push_vec3(L, self.running("drone.velocity()").drone_velocity());
  return 1;
}
int l_clearance(Impl& self, lua_State* L) {
  lua_pushnumber(L, self.running("clearance()").clearance());
  return 1;
}

double number_argument(lua_State* L, int index, const char* call) {
  if (lua_type(L, index) != LUA_TNUMBER || !std::isfinite(lua_tonumber(L, index))) {
    fail(std::string(call) + ": argument " + std::to_string(index) + " must be a finite number; got " + describe_value(L, index));
  }
  return lua_tonumber(L, index);
}

int l_uniform(Impl& self, lua_State* L) {
  const double lo = number_argument(L, 1, "random.uniform(lo, hi)"), hi = number_argument(L, 2, "random.uniform(lo, hi)");
  if (hi < lo) fail("random.uniform(" + fmt(lo) + ", " + fmt(hi) + "): need lo <= hi");
  lua_pushnumber(L, self.drawn(L, "random.uniform", self.rng.uniform(lo, hi), 3));
  return 1;
}

int l_normal(Impl& self, lua_State* L) {
  const double mean = number_argument(L, 1, "random.normal(mean, sigma)"), sigma = number_argument(L, 2, "random.normal(mean, sigma)");
  if (sigma < 0.0) fail("random.normal(" + fmt(mean) + ", " + fmt(sigma) + "): sigma must not be negative");
  lua_pushnumber(L, self.drawn(L, "random.normal", self.rng.normal(mean, sigma), 3));
  return 1;
}

// A whole number in [lo, hi], uniformly (rejection keeps it unbiased).
lua_Integer draw_integer(Random& rng, lua_Integer lo, lua_Integer hi) {
  const std::uint64_t span = static_cast<std::uint64_t>(hi) - static_cast<std::uint64_t>(lo) + 1;
  if (span == 0) return static_cast<lua_Integer>(rng.next_u64());
  const std::uint64_t limit = UINT64_MAX - UINT64_MAX % span;
  std::uint64_t x;
  do x = rng.next_u64();
  while (x >= limit);
  return static_cast<lua_Integer>(static_cast<std::uint64_t>(lo) + x % span);
}

// Draws are recorded as doubles (summary.json, sweeps), so the integers are those a double holds
// exactly: within ±2^53.
constexpr lua_Integer kMaxDrawnInteger = lua_Integer{1} << 53;

lua_Integer integer_argument(lua_State* L, int index, const char* call) {
  lua_Integer i = 0;
  if (!lua_isinteger(L, index)) {
    const double v = number_argument(L, index, call);
    if (v != std::floor(v)) fail(std::string(call) + ": argument " + std::to_string(index) + " = " + fmt(v) + " must be a whole number");
    if (std::abs(v) > static_cast<double>(kMaxDrawnInteger)) i = kMaxDrawnInteger + 1;
    else i = static_cast<lua_Integer>(v);
  } else {
    i = lua_tointeger(L, index);
  }
  if (i > kMaxDrawnInteger || i < -kMaxDrawnInteger) {
    fail(std::string(call) + ": argument " + std::to_string(index) + " is out of range; random integers are drawn within ±2^53 (" +
         std::to_string(kMaxDrawnInteger) + ")");
  }
  return i;
}

int l_integer(Impl& self, lua_State* L) {
  const lua_Integer lo = integer_argument(L, 1, "random.integer(lo, hi)"), hi = integer_argument(L, 2, "random.integer(lo, hi)");
  if (hi < lo) fail("random.integer(" + std::to_string(lo) + ", " + std::to_string(hi) + "): need lo <= hi");
  lua_pushinteger(L, static_cast<lua_Integer>(self.drawn(L, "random.integer", static_cast<double>(draw_integer(self.rng, lo, hi)), 3)));
  return 1;
}

// math.random with Lua's signature, drawn from the scenario's seeded generator.
int l_math_random(Impl& self, lua_State* L) {
  const int n = lua_gettop(L);
  if (n == 0) {
    lua_pushnumber(L, self.drawn(L, "math.random", self.rng.uniform(), 99));
    return 1;
  }
  const lua_Integer lo = n >= 2 ? integer_argument(L, 1, "math.random(m, n)") : 1;
  const lua_Integer hi = integer_argument(L, n >= 2 ? 2 : 1, "math.random(m, n)");
  if (hi < lo) fail("math.random: interval is empty");
  lua_pushinteger(L, static_cast<lua_Integer>(self.drawn(L, "math.random", static_cast<double>(draw_integer(self.rng, lo, hi)), 99)));
  return 1;
}

// (section, value table, "--set text") → the section's checks, with the override named.
int l_apply_override(Impl& self, lua_State* L) {
  const std::string section = lua_tostring(L, 1), text = lua_tostring(L, 3);
  try {
    apply_section(self, L, section, 2);
  } catch (const UserError& e) {
    fail("--set " + text + ": " + e.message);
  }
  return 0;
}

void set_function(lua_State* L, Impl& self, const char* name, lua_CFunction f) {
  lua_pushlightuserdata(L, &self);
  lua_pushcclosure(L, f, 1);
  lua_setfield(L, -2, name);
}

// __index of the query tables (drone, sim, random): reading a query that does not exist is an
// error with a suggestion, as for declaration keys (drone.positon() would be "call a nil value").
// Upvalues: the table's name and its queries, comma-separated.
int strict_query_index(lua_State* L) {
  char message[512];
  {
    const std::string table = lua_tostring(L, lua_upvalueindex(1));
    const std::string known = lua_tostring(L, lua_upvalueindex(2));
    std::vector<std::string> queries;
    for (std::size_t start = 0; start < known.size();) {
      const std::size_t end = std::min(known.find(", ", start), known.size());
      std::string q = known.substr(start, end - start);
      if (q.size() > 2 && q.compare(q.size() - 2, 2, "()") == 0) q.resize(q.size() - 2);
      queries.push_back(q);
      start = end + 2;
    }
    const char* raw = lua_type(L, 2) == LUA_TSTRING ? lua_tostring(L, 2) : nullptr;
    const std::string key = raw ? std::string(raw).substr(0, 64) : std::string("?");
    const std::string hint = raw ? did_you_mean(key, queries) : std::string();
    std::snprintf(message, sizeof message, "%s.%s: no such query%s; %s has %s", table.c_str(), key.c_str(), hint.c_str(),
                  table.c_str(), known.c_str());
  }
  return luaL_error(L, "%s", message);
}

// Sets __index = strict_query_index on the metatable at the top of the stack.
void set_strict_index(lua_State* L, const char* table, const char* queries) {
  lua_pushstring(L, table);
  lua_pushstring(L, queries);
  lua_pushcclosure(L, strict_query_index, 2);
  lua_setfield(L, -2, "__index");
}

}  // namespace

void Impl::install() {
  lua_State* L = lua.state();
  lua_pushglobaltable(L);
  set_function(L, *this, "scenario", thunk<l_section<kScenario>>);
  set_function(L, *this, "controller", thunk<l_section<kController>>);
  set_function(L, *this, "hover", thunk<l_section<kHover>>);
  set_function(L, *this, "camera", thunk<l_section<kCamera>>);
  set_function(L, *this, "imu", thunk<l_section<kImu>>);
  set_function(L, *this, "airframe", thunk<l_section<kAirframe>>);
  set_function(L, *this, "targets", thunk<l_targets>);
  set_function(L, *this, "expect", thunk<l_expect>);
  set_function(L, *this, "at", thunk<l_at>);
  set_function(L, *this, "every", thunk<l_every>);
  set_function(L, *this, "when", thunk<l_when>);
  set_function(L, *this, "throw", thunk<l_throw>);
  set_function(L, *this, "push", thunk<l_push>);
  set_function(L, *this, "spin", thunk<l_spin>);
  set_function(L, *this, "dropout", thunk<l_dropout>);
  set_function(L, *this, "wind", thunk<l_wind>);
  set_function(L, *this, "imu_freeze", thunk<l_imu_freeze>);
  set_function(L, *this, "depth_holes", thunk<l_depth_holes>);
  set_function(L, *this, "clearance", thunk<l_clearance>);
  // drone{…} declares the start; drone.position() / drone.velocity() query the running drone.
  lua_newtable(L);
  set_function(L, *this, "position", thunk<l_position>);
  set_function(L, *this, "velocity", thunk<l_velocity>);
  lua_newtable(L);
  set_function(L, *this, "__call", thunk<l_drone_call>);
  set_strict_index(L, "drone", "position(), velocity()");
  lua_setmetatable(L, -2);
  lua_setfield(L, -2, "drone");
  lua_newtable(L);
  set_function(L, *this, "time", thunk<l_time>);
  lua_newtable(L);
  set_strict_index(L, "sim", "time()");
  lua_setmetatable(L, -2);
  lua_setfield(L, -2, "sim");
  lua_newtable(L);
  set_function(L, *this, "uniform", thunk<l_uniform>);
  set_function(L, *this, "normal", thunk<l_normal>);
  set_function(L, *this, "integer", thunk<l_integer>);
  lua_newtable(L);
  set_strict_index(L, "random", "uniform(), normal(), integer()");
  lua_setmetatable(L, -2);
  lua_setfield(L, -2, "random");
  lua_getfield(L, -1, LUA_MATHLIBNAME);
  set_function(L, *this, "random", thunk<l_math_random>);
  lua_pop(L, 1);
  lua_pop(L, 1);
  for (const char* name : {"scenario", "controller", "hover", "camera", "imu", "airframe", "targets", "expect", "at", "every",
                           "when", "throw", "push", "spin", "dropout", "wind", "imu_freeze", "depth_holes", "clearance", "drone",
                           "sim", "random"}) {
    lua.add_known_global(name);
  }
}

void Impl::parse_overrides() {
  for (const std::string& text : options.overrides) {
    const auto eq = text.find('='), dot = text.find('.');
    if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot == 0 || dot + 1 == eq) {
      throw ScenarioError("--set " + text + ": expected section.key=value, e.g. --set controller.horizon=15");
    }
    Override o{text.substr(0, dot), text.substr(dot + 1, eq - dot - 1), text.substr(eq + 1), text};
    if (std::find(kSections.begin(), kSections.end(), o.section) == kSections.end()) {
      throw ScenarioError("--set " + text + ": unknown section '" + o.section + "'" + did_you_mean(o.section, kSections) +
                          "; --set works on " + join(kSections));
    }
    if (o.section == "scenario" && o.key == "seed" && !options.seed) {
      char* end = nullptr;
      const unsigned long long seed = std::strtoull(o.value.c_str(), &end, 10);
      if (end && *end == '\0' && !o.value.empty()) options.seed = seed;
    }
    overrides.push_back(o);
  }
}

void Impl::apply_overrides() {
  lua_State* L = lua.state();
  for (const Override& o : overrides) {
    if (o.section == "scenario" && o.key == "seed" && options.seed) continue;  // seeded before the script ran
    lua_pushlightuserdata(L, this);
    lua_pushcclosure(L, thunk<l_apply_override>, 1);
    lua_pushstring(L, o.section.c_str());
    lua_newtable(L);
    // The value: a number, true/false, a Lua table/string literal ({0, 0, -2}, "x"), else a bare word.
    char* end = nullptr;
    const double number = std::strtod(o.value.c_str(), &end);
    if (!o.value.empty() && end && *end == '\0') {
      lua_pushnumber(L, number);
    } else if (o.value == "true" || o.value == "false") {
      lua_pushboolean(L, o.value == "true");
    } else if (!o.value.empty() && (o.value[0] == '{' || o.value[0] == '"' || o.value[0] == '\'')) {
      lua.load_text("return " + o.value, "--set " + o.text);
      const std::string err = lua.protected_call(0, 1, lua.limits().callback_instructions, load_deadline());
      if (!err.empty()) throw ScenarioError("--set " + o.text + ": the value is not valid: " + err);
    } else {
      lua_pushstring(L, o.value.c_str());
    }
    lua_setfield(L, -2, o.key.c_str());
    lua_pushstring(L, o.text.c_str());
    const std::string err = lua.protected_call(3, 0, lua.limits().callback_instructions, load_deadline());
    if (!err.empty()) throw ScenarioError(err);
  }
}

void Impl::check_after_load() {
  const std::int64_t end = std::llround(spec.duration / kTick);
  for (const Timed& e : timed) {
    if (e.every_ticks == 0 && e.tick > end) {
      throw ScenarioError(e.where + ": at(" + fmt(e.tick * kTick) + ", …) is after the end of the run (duration " +
                          fmt(spec.duration) + " s): it would never fire; move it earlier or lengthen scenario{duration}");
    }
  }
  try {
    validate_scenario(spec);
  } catch (const std::invalid_argument& e) {
    // What the IBVS baseline lacks (a goal view, four targets) is reported where it was chosen.
    const bool about_law = !law_where.empty() && std::string(e.what()).find("IBVS") != std::string::npos;
    throw ScenarioError((about_law ? law_where : chunk) + ": " + e.what());
  }
}

namespace {

bool is_name_char(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_'; }
bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// Whether the line assigns `key`: the key as a whole word, then spaces and one '=' (not '==').
// A plain search: the key is the user's text and must not be read as a pattern.
bool assigns_key(const std::string& line, const std::string& key) {
  for (std::size_t at = line.find(key); at != std::string::npos; at = line.find(key, at + 1)) {
    if (at > 0 && is_name_char(line[at - 1])) continue;
    std::size_t i = at + key.size();
    while (i < line.size() && is_space(line[i])) ++i;
    if (i < line.size() && line[i] == '=' && (i + 1 == line.size() || line[i + 1] != '=')) return true;
  }
  return false;
}

// Whether the line starts a new top-level statement: a (dotted) name, then '{' or '('.
bool starts_statement(const std::string& line) {
  if (line.empty() || !is_name_char(line[0]) || (line[0] >= '0' && line[0] <= '9')) return false;
  std::size_t i = 1;
  while (i < line.size() && (is_name_char(line[i]) || line[i] == '.')) ++i;
  while (i < line.size() && is_space(line[i])) ++i;
  return i < line.size() && (line[i] == '{' || line[i] == '(');
}

}  // namespace

// In a declaration spread over several lines the call's line is its first; the key's own line is
// more useful. It is the one line, up to the next top-level statement, that assigns the key;
// with none or several (the same key in two targets) the call's line stays.
std::string Impl::key_where(const std::string& call_where, const std::string& key) const {
  const auto colon = call_where.rfind(':');
  if (key.empty() || colon == std::string::npos || call_where.substr(0, colon) != chunk) return call_where;
  const int call_line = std::atoi(call_where.c_str() + colon + 1);
  const std::string bare = key.substr(0, key.find('['));  // position[2] → position
  if (bare.empty()) return call_where;
  int found = 0, matches = 0;
  for (int line = call_line; line >= 1 && line <= static_cast<int>(source_lines.size()) && line < call_line + 200; ++line) {
    const std::string& text = source_lines[line - 1];
    if (line > call_line && starts_statement(text)) break;
    if (assigns_key(text, bare)) {
      found = line;
      ++matches;
    }
  }
  return matches == 1 ? chunk + ":" + std::to_string(found) : call_where;
}

void Impl::load(const std::string& text, const std::string& chunk_name) {
  chunk = chunk_name;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) source_lines.push_back(line);
  spec = ScenarioSpec{};
  spec.source = chunk_name;
  spec.throws.clear();  // a script's events are its own
  spec.expect.no_collision = false;  // and so are its expectations
  spec.expect.min_altitude = -1.0;
  parse_overrides();
  if (options.seed) spec.seed = *options.seed;
  reseed(spec.seed);
  install();
  lua.load_text(text, chunk_name);
  const std::string err = lua.protected_call(0, 0, lua.limits().load_instructions, load_deadline());
  if (!err.empty()) throw ScenarioError(err);
  apply_overrides();
  loading = false;
  check_after_load();
}

void Impl::call_event(int fn, int nresults, const std::string& where, const LuaSandbox::Deadline& deadline) {
  if (++calls_this_tick > kMaxCallsPerTick) {
    throw ScenarioError(where + ": more than " + std::to_string(kMaxCallsPerTick) +
                        " event calls in one simulated tick (an event that schedules itself for the same tick?); "
                        "schedule the next one later, e.g. at(sim.time() + 0.001, f)");
  }
  lua_rawgeti(lua.state(), LUA_REGISTRYINDEX, fn);
  const auto start = LuaSandbox::Clock::now();
  std::string err;
  try {
    err = lua.protected_call(0, nresults, lua.limits().callback_instructions, deadline);
  } catch (const ScenarioInterrupted&) {
    throw RunInterrupted("interrupted in the event scheduled at " + where);
  }
  const auto end = LuaSandbox::Clock::now();
  event_seconds_used += std::chrono::duration<double>(end - start).count();
  // Calls too short for the count hook to look at the clock add up too.
  if (err.empty() && end > deadline.at) {
    err = where + ": time limit exceeded (too many events, or events that run too long): a scenario may run " +
          std::string(deadline.what);
  }
  if (!err.empty()) throw ScenarioError(err + " (in the event scheduled at " + where + ")");
}

// The deadline of the event calls of this tick: the tick's own limit, or what is left of the run's.
LuaSandbox::Deadline Impl::tick_deadline() const {
  const LuaLimits& l = options.limits;
  const double run_left = l.run_event_seconds - event_seconds_used;
  if (run_left < l.tick_event_seconds) {
    return LuaSandbox::deadline_in(run_left, run_limit_text);
  }
  return LuaSandbox::deadline_in(l.tick_event_seconds, tick_limit_text);
}

// A done event's functions are released, so that events scheduled in a loop do not pile up.
void Impl::retire(int* ref) {
  luaL_unref(lua.state(), LUA_REGISTRYINDEX, *ref);
  *ref = LUA_NOREF;
}

// Drops the done entries once they outnumber the pending ones; the order of the rest (the order
// they fire in) stays.
void Impl::compact_events() {
  if (finished < 64 || finished < pending) return;
  timed.erase(std::remove_if(timed.begin(), timed.end(), [](const Timed& e) { return e.done; }), timed.end());
  whens.erase(std::remove_if(whens.begin(), whens.end(), [](const When& w) { return w.done; }), whens.end());
  finished = 0;
}

ScenarioScriptLua::ScenarioScriptLua() = default;
ScenarioScriptLua::~ScenarioScriptLua() = default;

std::unique_ptr<ScenarioScriptLua> ScenarioScriptLua::load_string(const std::string& text, const std::string& chunk_name,
                                                                  const ScenarioLoadOptions& options) {
  std::unique_ptr<ScenarioScriptLua> s(new ScenarioScriptLua());
  s->impl_ = std::make_unique<Impl>(options);
  s->impl_->load(text, chunk_name);
  return s;
}

std::unique_ptr<ScenarioScriptLua> ScenarioScriptLua::load_file(const std::string& path, const ScenarioLoadOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) throw ScenarioError("cannot read scenario '" + path + "' (check the path)");
  // Not opened unless a regular file: a FIFO would block, a device (/dev/zero) never end.
  if (!fs::is_regular_file(status)) {
    throw ScenarioError(path + ": not a scenario file (a " + (fs::is_directory(status) ? std::string("directory") : "device or other special file") +
                        "); give the path of a .lua file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError("cannot read scenario '" + path + "' (check the path and its permissions)");
  std::string text(kMaxScriptBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kMaxScriptBytes) {
    throw ScenarioError(path + ": the file is larger than " + std::to_string(kMaxScriptBytes >> 20) +
                        " MiB, the most a scenario may have; is it a scenario?");
  }
  auto script = load_string(text, path, options);
  // A file that declares nothing would fly the defaults and pass as if it were scripts/default.lua.
  if (!script->impl_->declared) {
    throw ScenarioError(path + ": declares nothing, so it is not a scenario (an empty file?): a scenario declares at least "
                        "one of scenario{}, drone{}, targets{}, controller{}, expect{}, e.g. "
                        "scenario{ name = \"mine\", duration = 8 } and expect{ no_collision = true }");
  }
  return script;
}

const ScenarioSpec& ScenarioScriptLua::spec() const { return impl_->spec; }
ScenarioSpec& ScenarioScriptLua::spec() { return impl_->spec; }
const std::vector<RandomDraw>& ScenarioScriptLua::draws() const { return impl_->draws; }

std::vector<std::pair<std::string, double>> ScenarioScriptLua::parameters() const {
  std::vector<std::pair<std::string, double>> out;
  for (const RandomDraw& d : impl_->draws) out.emplace_back(d.name.empty() ? d.call + "@" + d.where : d.name, d.value);
  return out;
}

void ScenarioScriptLua::on_tick(double t, SimulationControl& sim) {
  Impl& self = *impl_;
  if (self.pending == 0) return;
  struct Running {  // the actions see the simulation only during the call
    Impl& self;
    ~Running() { self.sim = nullptr; }
  } running{self};
  self.sim = &sim;
  lua_State* L = self.lua.state();
  const std::int64_t tick = std::llround(t / kTick);
  const LuaSandbox::Deadline deadline = self.tick_deadline();
  self.calls_this_tick = 0;
  // By index: an event may schedule more (at(sim.time(), …) fires in this same tick).
  for (std::size_t i = 0; i < self.timed.size(); ++i) {
    if (self.timed[i].done || self.timed[i].tick != tick) continue;
    const Impl::Timed e = self.timed[i];
    if (e.every_ticks == 0) self.timed[i].done = true;
    self.call_event(e.fn, 1, e.where, deadline);
    const bool stop = lua_type(L, -1) == LUA_TBOOLEAN && !lua_toboolean(L, -1);  // every: return false to stop
    lua_pop(L, 1);
    if (e.every_ticks > 0) {
      if (stop) self.timed[i].done = true;
      else self.timed[i].tick += e.every_ticks;
    }
    if (self.timed[i].done) {
      self.retire(&self.timed[i].fn);
      --self.pending;
      ++self.finished;
    }
  }
  for (std::size_t i = 0; i < self.whens.size(); ++i) {
    if (self.whens[i].done) continue;
    const Impl::When w = self.whens[i];
    self.call_event(w.predicate, 1, w.where, deadline);
    const bool fire = lua_toboolean(L, -1);
    lua_pop(L, 1);
    if (!fire) continue;
    self.whens[i].done = true;
    self.call_event(w.fn, 0, w.where, deadline);
    self.retire(&self.whens[i].predicate);
    self.retire(&self.whens[i].fn);
    --self.pending;
    ++self.finished;
  }
  self.compact_events();
}

}  // namespace rvs::engine
