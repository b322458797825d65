// The scenario DSL's inside (engine/scenario/ only; the public face is scenario_script.hpp): the
// state a loaded script keeps (Impl), the C boundary every DSL function goes through (thunk), and
// the DSL functions by part, each part in a file of its name:
//   declarations.cpp   scenario{}, drone{}, targets{}, controller{}, hover{}, camera{}, imu{}, airframe{}
//   expect.cpp         expect{}
//   events.cpp         at(), every(), when(), the actions (throw{}, push{}, spin{}, …) and preview_throw{}
//   queries_random.cpp sim.time(), drone.position(), clearance(); random.*, math.random
//   overrides.cpp      --set section.key=value
//   source_lines.cpp   which line of the file a key was written on
// scenario_script.cpp installs them into the sandbox and runs the events.
#pragma once

#include <lua.hpp>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "engine/core/random.hpp"
#include "engine/scenario/lua_fields.hpp"
#include "engine/scenario/scenario_script.hpp"

namespace rvs::engine {

// The DSL's own files read tables through lua_fields throughout (this header is theirs alone).
using namespace lua_fields;

inline constexpr double kTick = 1e-3;  // s: the simulation's step; events fire on whole ticks
inline constexpr double kMaxDuration = 3600.0;       // s: the longest run (and the latest event)
inline constexpr double kMaxRate = 1.0 / kTick;      // Hz: no sensor or output faster than the physics
inline constexpr double kMinRate = 0.01;             // Hz: a period the tick counters can hold
inline constexpr double kWorldExtent = 1000.0;       // m: every position within ±this of the origin
inline constexpr double kBodyExtent = 10.0;          // m: a point on the drone, from its centre of mass
inline constexpr std::size_t kMaxScriptBytes = 1u << 20;  // a scenario file
// The camera's frames in flight (capture to delivery) are allocated up front; this many pixels
// over all of them keeps that within a few hundred MB.
inline constexpr double kMaxPixelsInFlight = 8e6;
// Hz: every frame is rendered and processed; RGB-D cameras stop at about 90 frames per second.
inline constexpr double kMaxCameraRate = 100.0;
// Event calls in one tick: an event that schedules another for the same tick (at(sim.time(), f))
// could otherwise chain without end, each link a new entry.
inline constexpr std::size_t kMaxCallsPerTick = 100000;

inline const std::vector<std::string> kSections = {"scenario", "drone", "controller", "hover", "camera", "imu", "airframe"};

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
  std::string task_where, targets_where;  // file:line of controller{ task = … } and of targets{}
  Random rng{0};
  bool loading = true;
  SimulationControl* sim = nullptr;  // set during event calls
  std::vector<Timed> timed;
  std::vector<When> whens;
  std::vector<Override> overrides;
  std::vector<RandomDraw> draws;
  static constexpr std::size_t kMaxEventDraws = 256;
  std::vector<std::pair<std::string, double>> event_draws;  // named draws inside events, by name
  std::size_t pending = 0;          // at/every/when not yet done
  std::size_t finished = 0;         // done entries still in `timed` and `whens`
  std::size_t calls_this_tick = 0;
  static constexpr int kMaxPreviews = 32;  // preview_throw{} calls per run
  int previews = 0;
  // Time the simulation spent inside the current event call on the script's behalf
  // (preview_throw{}): moved out of the call's deadline and of the events' time (call_event).
  LuaSandbox::Clock::duration excluded_time{};
  void exclude_from_time_limits(LuaSandbox::Clock::duration spent) {
    excluded_time += spent;
    lua.extend_deadline(spent);
  }
  double event_seconds_used = 0.0;  // Lua wall time of all event calls so far

  // Records a draw: every one at load time, in order; inside an event only the named ones, each
  // name once with the value it was last drawn with (a script that redraws until a throw suits it
  // reports the throw it made). An optional string argument after the numbers names it for
  // sweeps (random.uniform(4, 12, "speed")).
  double drawn(lua_State* L, const char* call, double value, int name_arg) {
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
    if (loading) {
      draws.push_back({caller_where(L), call, value, name});
    } else if (!name.empty()) {
      auto same = std::find_if(event_draws.begin(), event_draws.end(), [&](const auto& d) { return d.first == name; });
      if (same != event_draws.end()) same->second = value;
      else if (event_draws.size() < kMaxEventDraws) event_draws.emplace_back(std::move(name), value);
      else fail(std::string(call) + ": more than " + std::to_string(kMaxEventDraws) + " names drawn inside events; name fewer draws");
    }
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
  void check_targets_for_task() const;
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

namespace dsl {

using namespace lua_fields;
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

// declarations.cpp
void apply_section(Impl& self, lua_State* L, const std::string& section, int index);
const std::vector<std::string>& section_keys(const std::string& section);
template <const char* kName>
int l_section(Impl& self, lua_State* L) {
  self.declaring((std::string(kName) + "{}").c_str());
  apply_section(self, L, kName, 1);
  return 0;
}
constexpr char kScenario[] = "scenario", kController[] = "controller", kHover[] = "hover", kCamera[] = "camera",
               kImu[] = "imu", kAirframe[] = "airframe";
int l_drone_call(Impl& self, lua_State* L);
int l_targets(Impl& self, lua_State* L);

// expect.cpp
int l_expect(Impl& self, lua_State* L);

// events.cpp
int l_at(Impl& self, lua_State* L);
int l_every(Impl& self, lua_State* L);
int l_when(Impl& self, lua_State* L);
int l_throw(Impl& self, lua_State* L);
int l_preview_throw(Impl& self, lua_State* L);
int l_push(Impl& self, lua_State* L);
int l_spin(Impl& self, lua_State* L);
int l_dropout(Impl& self, lua_State* L);
int l_wind(Impl& self, lua_State* L);
int l_imu_freeze(Impl& self, lua_State* L);
int l_depth_holes(Impl& self, lua_State* L);

// queries_random.cpp
int l_time(Impl& self, lua_State* L);
int l_position(Impl& self, lua_State* L);
int l_velocity(Impl& self, lua_State* L);
int l_clearance(Impl& self, lua_State* L);
int l_uniform(Impl& self, lua_State* L);
int l_normal(Impl& self, lua_State* L);
int l_integer(Impl& self, lua_State* L);
int l_math_random(Impl& self, lua_State* L);

// overrides.cpp
int l_apply_override(Impl& self, lua_State* L);

}  // namespace dsl
}  // namespace rvs::engine
