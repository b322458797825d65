// The scenario DSL on the sandboxed Lua state (see scenario_script.hpp and README.md). Each DSL
// function is a C callback that reads its table through `Fields` (lua_fields.hpp), which checks
// every key against the section's known keys (with a suggestion for a misspelt one), every type
// and every range.
// Mistakes are C++ UserError exceptions inside a callback, turned into a Lua error that carries the
// calling line (luaL_where) only after every C++ object of the callback is gone: Lua unwinds with
// longjmp, which must not cross live destructors.
#include "engine/scenario/scenario_script.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>

#include "engine/core/random.hpp"
#include "engine/scenario/scenario_dsl.hpp"

namespace rvs::engine {
namespace dsl {
namespace {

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
}  // namespace dsl

using namespace dsl;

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
  set_function(L, *this, "preview_throw", thunk<l_preview_throw>);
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
                           "when", "throw", "preview_throw", "push", "spin", "dropout", "wind", "imu_freeze", "depth_holes", "clearance", "drone",
                           "sim", "random"}) {
    lua.add_known_global(name);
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
  check_targets_for_task();
  try {
    validate_scenario(spec);
  } catch (const std::invalid_argument& e) {
    // What the IBVS baseline lacks (a goal view, four targets) is reported where it was chosen.
    const bool about_law = !law_where.empty() && std::string(e.what()).find("IBVS") != std::string::npos;
    throw ScenarioError((about_law ? law_where : chunk) + ": " + e.what());
  }
}

// The task needs its targets: said in the script's words, at the line that chose the task (or, with
// the default task, at targets{}).
void Impl::check_targets_for_task() const {
  const Task task = spec.onboard.task;
  const std::size_t n = spec.targets.size();
  const bool one = task == Task::kHoverOneTarget;
  if (one ? n == 1 : n >= 2) return;
  const char* word = task == Task::kAvoid ? "avoid" : one ? "hover-one" : "hover";
  const std::string where = !task_where.empty() ? task_where : !targets_where.empty() ? targets_where : chunk;
  const std::string declared = targets_where.empty() ? "no targets{} declares " + std::to_string(n)
                                                     : "targets{} at " + targets_where + " declares " + std::to_string(n);
  const std::string need = one ? "exactly one target" : "two or more targets (target i to hold, and target j for the direction)";
  const std::string other = one ? "task = \"hover\" (two or more targets)" : "task = \"hover-one\" (one target)";
  throw ScenarioError(where + ": controller{ task = \"" + word + "\" } needs " + need + ", but " + declared +
                      "; add targets, or choose " + other);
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
  excluded_time = {};
  std::string err;
  try {
    err = lua.protected_call(0, nresults, lua.limits().callback_instructions, deadline);
  } catch (const ScenarioInterrupted&) {
    throw RunInterrupted("interrupted in the event scheduled at " + where);
  }
  const auto end = LuaSandbox::Clock::now() - excluded_time;  // the script's own time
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
  for (const auto& [name, value] : impl_->event_draws) {
    bool known = false;
    for (auto& p : out) {
      if (p.first != name) continue;
      p.second = value;
      known = true;
    }
    if (!known) out.emplace_back(name, value);
  }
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
