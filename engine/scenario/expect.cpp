// expect{}: the clauses of a scenario's verdict (ExpectClause, engine/sim/scenario_spec.hpp).
#include "engine/scenario/scenario_dsl.hpp"

#include <tuple>

namespace rvs::engine {
namespace dsl {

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

}  // namespace dsl
}  // namespace rvs::engine
