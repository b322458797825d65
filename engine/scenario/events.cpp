// Events: at(t, f), every(dt, f), when(pred, f) schedule calls on simulated time; the actions
// inside them (throw{}, push{}, spin{}, dropout{}, wind{}, imu_freeze{}, depth_holes{}) act on the
// running simulation through SimulationControl, and preview_throw{} asks it what a throw would do.
#include "engine/scenario/scenario_dsl.hpp"

#include <cmath>

#include "engine/core/units.hpp"
#include "engine/sim/ballistics.hpp"

namespace rvs::engine {
namespace dsl {

// ---- scheduling: at(), every(), when() ---------------------------------------------------------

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

// throw{} and preview_throw{} read the same ball: where it leaves the hand, where it goes, what it is.
const std::vector<std::string> kThrowKeys = {"from", "at", "speed", "velocity", "radius", "mass", "drag", "drag_coefficient", "restitution"};
const std::vector<std::string> kNamedThrowKeys = [] {
  std::vector<std::string> keys = kThrowKeys;
  keys.push_back("name");
  return keys;
}();

ThrowSpec throw_spec(Fields& f) {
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
      lua_pop(f.state(), 1);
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
      lua_pop(f.state(), 1);
      f.choice("at", "drone", {"drone"});
      th.at_drone = true;
    }
  }
  return th;
}

int l_throw(Impl& self, lua_State* L) {
  SimulationControl& sim = self.running("throw{…}");
  Fields f(L, 1, "throw{}", kNamedThrowKeys);
  const ThrowSpec th = throw_spec(f);
  lua_pushinteger(L, sim.throw_ball(th, event_name(f)));
  return 1;
}

// preview_throw{…}: the counterfactual of the throw{…} with the same fields, for a drone that stays
// where it is now; nothing is thrown. A table: miss (m, hull to ball), hits (miss <= 0), in_view (s
// the ball would lie in the camera's view while it closed in). Each flies the ball's seconds of
// flight in a world of its own (about 10 ms): a run gets a bounded number, and their time is not
// the script's, so it counts against neither event time limit (how fast the machine is must
// never decide a valid run).
int l_preview_throw(Impl& self, lua_State* L) {
  SimulationControl& sim = self.running("preview_throw{…}");
  if (self.previews == Impl::kMaxPreviews) {
    fail("preview_throw{}: more than " + std::to_string(Impl::kMaxPreviews) +
         " previews in one run; each flies a ball's whole counterfactual, so draw from a range where most throws suit");
  }
  ++self.previews;
  ThrowPreview preview;
  {  // Fields and the spec are gone before the table is made: a Lua error there unwinds by longjmp
    Fields f(L, 1, "preview_throw{}", kThrowKeys);
    const ThrowSpec th = throw_spec(f);
    const auto start = LuaSandbox::Clock::now();
    preview = sim.preview_throw(th);
    self.exclude_from_time_limits(LuaSandbox::Clock::now() - start);
  }
  lua_createtable(L, 0, 3);
  lua_pushnumber(L, preview.miss_m);
  lua_setfield(L, -2, "miss");
  lua_pushboolean(L, preview.miss_m <= 0.0);
  lua_setfield(L, -2, "hits");
  lua_pushnumber(L, preview.in_view_closing_s);
  lua_setfield(L, -2, "in_view");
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
                                             : Eigen::Vector3d(f.vec3("rate_deg", Eigen::Vector3d::Zero(), "{wx, wy, wz} (deg/s, body)") * kRadPerDeg);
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

}  // namespace dsl
}  // namespace rvs::engine
