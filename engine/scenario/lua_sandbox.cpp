// The sandboxed Lua state (see lua_sandbox.hpp). Lua is C and reports errors with longjmp, so the
// C callbacks here never hold C++ objects with destructors across a Lua call that may raise.
#include "engine/scenario/lua_sandbox.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <lua.hpp>

#include "engine/core/text.hpp"

namespace rvs::engine {
namespace {

constexpr int kHookEvery = 1000;  // instructions between budget checks

// A stop request (SIGINT, SIGTERM) for whatever script runs; set from a signal handler.
std::atomic<bool> g_interrupt{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

// Names longer than this get no did-you-mean (the distance is quadratic in the length), and the
// cache of suggestions holds this many names.
constexpr std::size_t kMaxSuggestedName = 64, kSuggestionCache = 256;

// The exit status for an error outside any protected call, which Lua cannot recover from
// (see README: 70, internal error).
constexpr int kExitInternal = 70;

// Where the memory cap was hit is read from the allocator by walking the call stack. Up to Lua
// 5.4.4 the stack is consistent whenever the allocator runs; from 5.4.5 a stack reallocation turns
// its pointers into offsets first, so there only the count hook's last sample is used.
constexpr bool kWhereFromAllocator = LUA_VERSION_RELEASE_NUM <= 50404;

// Names a scenario may not use, with the reason; reading them is an error (see strict_index).
const char* const kForbidden[] = {"io", "os", "package", "debug", "require", "dofile", "loadfile",
                                  "collectgarbage", "loadstring", "module", "coroutine", "utf8"};

// "src:line" of the innermost Lua function on the stack ("" if none). Allocation-free: it is also
// called from the allocator when the memory cap refuses a block (see kWhereFromAllocator).
void innermost_lua_where(lua_State* L, char* out, std::size_t size) {
  out[0] = '\0';
  lua_Debug ar;
  for (int level = 0; level < 64 && lua_getstack(L, level, &ar); ++level) {
    if (!lua_getinfo(L, "Sl", &ar) || ar.currentline <= 0) continue;
    std::snprintf(out, size, "%s:%d", ar.short_src, ar.currentline);
    return;
  }
}

int sandbox_print(lua_State* L) {
  const int n = lua_gettop(L);
  std::fputs("[scenario] ", stderr);
  for (int i = 1; i <= n; ++i) {
    std::size_t len = 0;
    const char* s = luaL_tolstring(L, i, &len);
    if (i > 1) std::fputc('\t', stderr);
    std::fwrite(s, 1, len, stderr);
    lua_pop(L, 1);
  }
  std::fputc('\n', stderr);
  return 0;
}

void collect_reader(lua_State* L);

// load(chunk [, chunkname [, mode [, env]]]) with mode forced to text: a binary chunk could crash
// the interpreter (Lua does not verify bytecode).
int sandbox_load(lua_State* L) {
  lua_settop(L, 4);
  if (lua_type(L, 1) == LUA_TFUNCTION) collect_reader(L);
  lua_pushstring(L, "t");
  lua_replace(L, 3);
  if (lua_isnone(L, 4) || lua_isnil(L, 4)) lua_settop(L, 3);
  const int n = lua_gettop(L);
  lua_pushvalue(L, lua_upvalueindex(1));  // the original load
  lua_insert(L, 1);
  lua_call(L, n, LUA_MULTRET);
  return lua_gettop(L);
}

// pcall/xpcall that cannot swallow a limit (instructions, memory, time, a stop request): when the
// inner call failed on one of them, it is raised again.
int sandbox_guarded_call(lua_State* L) {
  const int n = lua_gettop(L);
  lua_pushvalue(L, lua_upvalueindex(1));  // the original pcall or xpcall
  lua_insert(L, 1);
  lua_call(L, n, LUA_MULTRET);
  LuaSandbox* self = LuaSandbox::from(L);
  if (!lua_toboolean(L, 1) && self->limit_hit()) {
    lua_pushstring(L, self->limit_message().c_str());
    return lua_error(L);
  }
  return lua_gettop(L);
}

int refuse_dump(lua_State* L) {
  return luaL_error(L, "string.dump is not available in scenarios (binary chunks are refused)");
}

int refuse_randomseed(lua_State* L) {
  return luaL_error(L, "math.randomseed is not available: the run's seed (scenario{seed = …} or --seed) "
                       "seeds random and math.random");
}

// The worst-case steps of matching `pattern` against `n` bytes: every repetition item may
// backtrack over the whole subject, an unanchored search starts at every byte, and each step may
// scan the longest set [...] of the pattern.
double pattern_steps(std::size_t n, const char* pattern, std::size_t length) {
  int repeats = 0;
  std::size_t longest_set = 1;
  for (std::size_t i = 0; i < length; ++i) {
    const char c = pattern[i];
    if (c == '%' && i + 1 < length) {
      const char next = pattern[++i];
      repeats += next == 'b' || (next >= '1' && next <= '9');  // a balance scan, a back-reference
    } else if (c == '[') {
      const std::size_t start = i;
      for (++i; i < length && (pattern[i] != ']' || i == start + 1); ++i) i += pattern[i] == '%';
      longest_set = std::max(longest_set, i - start);
    } else {
      repeats += c == '*' || c == '+' || c == '-' || c == '?';
    }
  }
  const bool anchored = length > 0 && pattern[0] == '^';
  return std::pow(static_cast<double>(n) + 1.0, repeats + (anchored ? 0 : 1)) * static_cast<double>(longest_set);
}

// The most elements table.move may move in one call (it loops in C over the whole range).
constexpr lua_Integer kMaxMove = 10'000'000;

// The message handler of a wrapped library call: an error the library function raised itself has
// no location (its caller is the wrapper, a C function), so it gets the script's line.
int locate_library_error(lua_State* L) {
  lua_Debug ar;
  if (lua_type(L, 1) != LUA_TSTRING || !lua_getstack(L, 1, &ar) || !lua_getinfo(L, "f", &ar)) return 1;
  const bool raised_by_library = lua_rawequal(L, -1, lua_upvalueindex(1));
  lua_pop(L, 1);
  if (!raised_by_library) return 1;
  luaL_where(L, 3);  // 1: the library function, 2: the wrapper, 3: the script
  lua_insert(L, 1);
  lua_concat(L, 2);
  return 1;
}

// Whether a library call's work in C would be unbounded or far too long; if so, `why` says so.
bool refuse_library_call(lua_State* L, const char* name, char* why, std::size_t size) {
  const std::string_view n(name);
  if (n == "find" || n == "match" || n == "gmatch" || n == "gsub") {
    std::size_t length = 0, pattern_length = 0;
    luaL_checklstring(L, 1, &length);
    const char* pattern = luaL_checklstring(L, 2, &pattern_length);
    const bool plain = n == "find" && lua_toboolean(L, 4);
    const double steps = plain ? static_cast<double>(length) : pattern_steps(length, pattern, pattern_length);
    if (steps > kMaxPatternSteps) {
      std::snprintf(why, size,
                    "string.%s: matching this pattern against a string of %zu bytes could take about %.3g steps, more than "
                    "the %.3g a scenario may spend on one call; use a shorter string or fewer repetition items (* + - ?)",
                    name, length, steps, kMaxPatternSteps);
      return true;
    }
  } else if (n == "move") {
    const lua_Integer first = luaL_checkinteger(L, 2), last = luaL_checkinteger(L, 3);
    if (last >= first && (first < 0 ? last > kMaxMove + first : last - first >= kMaxMove)) {
      std::snprintf(why, size, "table.move: moving the elements %lld to %lld is more than the %lld a scenario may move in one call",
                    static_cast<long long>(first), static_cast<long long>(last), static_cast<long long>(kMaxMove));
      return true;
    }
  }
  return false;
}

// A library function that does its work in C, where neither the instruction budget nor the
// deadline can stop it: a call whose work would be unbounded, or far too long, is refused. (The
// clock is checked before every call by the call hook, so a loop of costly calls still ends at
// most one call past the deadline.)
int guarded_library_call(lua_State* L) {
  const char* name = lua_tostring(L, lua_upvalueindex(2));
  char why[512];
  if (refuse_library_call(L, name, why, sizeof why)) return luaL_error(L, "%s", why);
  if (std::string_view(name) == "rep") {  // Lua loops n times even when copying nothing
    std::size_t length = 0, separator = 0;
    luaL_checklstring(L, 1, &length);
    luaL_checkinteger(L, 2);
    luaL_optlstring(L, 3, "", &separator);
    if (length + separator == 0) {
      lua_pushliteral(L, "");
      return 1;
    }
  }
  const int nargs = lua_gettop(L);
  lua_pushvalue(L, lua_upvalueindex(3));
  lua_insert(L, 1);
  lua_pushvalue(L, lua_upvalueindex(1));
  lua_insert(L, 2);
  if (lua_pcall(L, nargs, LUA_MULTRET, 1) != LUA_OK) return lua_error(L);
  return lua_gettop(L) - 1;
}

// setmetatable that refuses __gc: Lua runs finalizers with hooks off, so a finalizer that loops
// could never be stopped; and that refuses the globals, whose strict metatable is locked.
int sandbox_setmetatable(lua_State* L) {
  if (lua_type(L, 2) == LUA_TTABLE) {
    lua_pushliteral(L, "__gc");
    const int gc = lua_rawget(L, 2);
    lua_pop(L, 1);
    if (gc != LUA_TNIL) {
      return luaL_error(L, "setmetatable: a metatable with __gc is not available in scenarios (finalizers run outside "
                           "the instruction budget); release what you need at the end of an event instead");
    }
  }
  lua_pushglobaltable(L);
  const bool globals = lua_rawequal(L, 1, -1);
  lua_pop(L, 1);
  if (globals) {
    return luaL_error(L, "setmetatable(_ENV, …): the globals' metatable is locked (it makes unknown names an error); "
                         "keep your own names in a local table");
  }
  const int nargs = lua_gettop(L);
  lua_pushvalue(L, lua_upvalueindex(1));
  lua_insert(L, 1);
  lua_call(L, nargs, LUA_MULTRET);
  return lua_gettop(L);
}

// load(reader, …) collects the reader's pieces first, with a cap: the parser runs in C and would
// follow an endless reader for ever.
void collect_reader(lua_State* L) {
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  std::size_t total = 0;
  for (;;) {
    lua_pushvalue(L, 1);
    lua_call(L, 0, 1);
    if (lua_isnil(L, -1)) {
      lua_pop(L, 1);
      break;
    }
    if (lua_type(L, -1) != LUA_TSTRING) luaL_error(L, "load: the reader function must return a string or nil");
    const std::size_t n = lua_rawlen(L, -1);
    if (n == 0) {
      lua_pop(L, 1);
      break;
    }
    total += n;
    if (total > kMaxLoadReaderBytes) {
      luaL_error(L, "load: the reader function gave more than %d bytes of source, the most a scenario may load",
                 static_cast<int>(kMaxLoadReaderBytes));
    }
    luaL_addvalue(&b);
  }
  luaL_pushresult(&b);
  lua_replace(L, 1);
}

// luaL_tolstring for a protected call: an error object's __tostring may itself fail.
int error_to_string(lua_State* L) {
  luaL_tolstring(L, 1, nullptr);
  return 1;
}

// An error outside every protected call (a bug in rvs, not in the script): say so and exit with
// the internal-error status instead of abort().
int on_panic(lua_State* L) {
  const char* msg = lua_type(L, -1) == LUA_TSTRING ? lua_tostring(L, -1) : "(not a string)";
  std::fprintf(stderr, "rvs: internal error: Lua raised an error outside protection: %s\n", msg);
  std::fflush(nullptr);
#ifdef RVS_FUZZING
  std::abort();  // libFuzzer keeps the input of a deadly signal, not of an exit
#endif
  std::_Exit(kExitInternal);
}

// __index of the globals: reading an unknown global is an error, with a suggestion.
int strict_index(lua_State* L) {
  const char* name = lua_tostring(L, 2);
  if (!name) return luaL_error(L, "unknown global (not a name)");
  for (const char* f : kForbidden) {
    if (std::string_view(name) == f) {
      return luaL_error(L, "'%s' is not available in scenarios: a scenario cannot read or write files or "
                           "run programs (only the base, math, string and table libraries are loaded)", name);
    }
  }
  LuaSandbox* self = LuaSandbox::from(L);
  luaL_Buffer b;
  luaL_buffinit(L, &b);
  {
    const std::string hint = self->global_suggestion(name);  // destroyed before the error
    luaL_addlstring(&b, hint.data(), hint.size());
  }
  luaL_pushresult(&b);
  return luaL_error(L, "unknown name '%s'%s", name, lua_tostring(L, -1));
}

}  // namespace

LuaSandbox::LuaSandbox(const LuaLimits& limits) : limits_(limits) {
  L_ = lua_newstate(&LuaSandbox::allocate, this);
  if (!L_) throw std::runtime_error("cannot create a Lua state");
  *static_cast<LuaSandbox**>(lua_getextraspace(L_)) = this;
  lua_atpanic(L_, on_panic);
  open_libraries();
  // Only now: opening the libraries calls them outside any protected call, where a limit raised
  // by the hook (a stop request, a slow start) would reach the panic handler. Each protected_call
  // sets its own deadline.
  remaining_ = limits_.load_instructions;
  deadline_ = {Clock::time_point::max(), "no time limit"};
  lua_sethook(L_, &LuaSandbox::count_hook, LUA_MASKCOUNT | LUA_MASKCALL, kHookEvery);
}

LuaSandbox::~LuaSandbox() {
  if (L_) lua_close(L_);
}

LuaSandbox* LuaSandbox::from(lua_State* L) { return *static_cast<LuaSandbox**>(lua_getextraspace(L)); }

// The message handler of protected_call: an error value that is not a string carries no
// location, so the line that raised it is noted while the stack is still there.
int LuaSandbox::note_error_where(lua_State* L) {
  LuaSandbox* self = from(L);
  if (lua_type(L, 1) != LUA_TSTRING) innermost_lua_where(L, self->error_where_, sizeof self->error_where_);
  return 1;
}

LuaSandbox::Deadline LuaSandbox::deadline_in(double seconds, std::string_view what) {
  const auto span = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(std::max(0.0, seconds)));
  return {Clock::now() + span, what};
}

void LuaSandbox::request_interrupt() { g_interrupt.store(true, std::memory_order_relaxed); }
void LuaSandbox::clear_interrupt() { g_interrupt.store(false, std::memory_order_relaxed); }
bool LuaSandbox::interrupt_requested() { return g_interrupt.load(std::memory_order_relaxed); }

std::string LuaSandbox::global_suggestion(const std::string& name) {
  if (name.size() > kMaxSuggestedName) return "";
  for (const auto& [word, hint] : suggestions_) {
    if (word == name) return hint;
  }
  std::string hint = did_you_mean(name, known_globals_);
  if (suggestions_.size() < kSuggestionCache) suggestions_.emplace_back(name, hint);
  return hint;
}

void* LuaSandbox::allocate(void* ud, void* ptr, std::size_t old_size, std::size_t new_size) {
  auto* self = static_cast<LuaSandbox*>(ud);
  const std::size_t old_real = ptr ? old_size : 0;
  if (new_size == 0) {
    std::free(ptr);
    self->used_bytes_ -= old_real;
    return nullptr;
  }
  if (new_size > old_real && self->used_bytes_ - old_real + new_size > self->limits_.memory_bytes) {
    if (!self->out_of_memory_) {
      if (kWhereFromAllocator && self->L_) innermost_lua_where(self->L_, self->memory_where_, sizeof self->memory_where_);
      else std::snprintf(self->memory_where_, sizeof self->memory_where_, "%s", self->sampled_where_);
    }
    self->out_of_memory_ = true;
    return nullptr;  // Lua collects garbage and retries once, then raises its memory error
  }
  void* p = std::realloc(ptr, new_size);
  if (p) {
    self->used_bytes_ = self->used_bytes_ - old_real + new_size;
    self->out_of_memory_ = false;  // the retry after the emergency collection fitted
  }
  return p;
}

// Every kHookEvery instructions: the budget, the clock and a stop request. Before every function
// call too, for the clock and a stop request: a C function can do much work in one instruction
// (sort, a pattern, tonumber on a long string), so a loop of such calls is stopped at the next one.
void LuaSandbox::count_hook(lua_State* L, lua_Debug* ar) {
  LuaSandbox* self = from(L);
  if (ar->event != LUA_HOOKCOUNT) {
    if (interrupt_requested()) self->raise_limit(L, ar, &self->interrupted_);
    if (Clock::now() > self->deadline_.at) self->raise_limit(L, ar, &self->out_of_time_);
    return;
  }
  self->remaining_ -= kHookEvery;
  if (!kWhereFromAllocator && lua_getinfo(L, "Sl", ar) && ar->currentline > 0) {
    std::snprintf(self->sampled_where_, sizeof self->sampled_where_, "%s:%d", ar->short_src, ar->currentline);
  }
  if (self->remaining_ <= 0 || self->out_of_budget_) self->raise_limit(L, ar, &self->out_of_budget_);
  if (interrupt_requested()) self->raise_limit(L, ar, &self->interrupted_);
  if (Clock::now() > self->deadline_.at) self->raise_limit(L, ar, &self->out_of_time_);
}

// Records where the first limit was hit, then raises its message (again on every later check, so
// that no pcall can go on past it).
void LuaSandbox::raise_limit(lua_State* L, lua_Debug* ar, bool* flag) {
  if (!limit_hit()) {
    char where[256] = "";
    if (ar && lua_getinfo(L, "Sl", ar) && ar->currentline > 0) std::snprintf(where, sizeof where, "%s:%d", ar->short_src, ar->currentline);
    else innermost_lua_where(L, where, sizeof where);
    std::snprintf(budget_where_, sizeof budget_where_, "%s", where);
  }
  *flag = true;
  char message[768];
  std::snprintf(message, sizeof message, "%s", limit_message().c_str());  // no C++ object across the error
  lua_pushstring(L, message);
  lua_error(L);
  std::abort();  // lua_error does not return
}

std::string LuaSandbox::limit_message() const {
  if (out_of_memory_) {
    return std::string(memory_where_[0] ? memory_where_ : "?") + ": memory cap of " +
           std::to_string(limits_.memory_bytes >> 20) + " MiB exceeded (a table or string that keeps growing?)";
  }
  const std::string where = budget_where_[0] ? budget_where_ : "?";
  if (interrupted_) return where + ": interrupted (a stop was requested)";
  if (out_of_time_) {
    return where + ": time limit exceeded (a loop that never ends, or a string function on a huge input?): a scenario may run " +
           std::string(deadline_.what);
  }
  return where + ": instruction budget exceeded (a loop that never ends?): " +
         "a scenario may run " + std::to_string(limits_.load_instructions) + " Lua instructions at load and " +
         std::to_string(limits_.callback_instructions) + " in each event call";
}

namespace {

// Replaces table[name] (the table on top) with guarded_library_call around it.
void wrap_library_function(lua_State* L, const char* name) {
  lua_getfield(L, -1, name);
  lua_pushstring(L, name);
  lua_pushvalue(L, -2);
  lua_pushcclosure(L, locate_library_error, 1);
  lua_pushcclosure(L, guarded_library_call, 3);  // the function, its name, the message handler
  lua_setfield(L, -2, name);
}

}  // namespace

void LuaSandbox::open_libraries() {
  luaL_requiref(L_, LUA_GNAME, luaopen_base, 1);
  luaL_requiref(L_, LUA_MATHLIBNAME, luaopen_math, 1);
  luaL_requiref(L_, LUA_STRLIBNAME, luaopen_string, 1);
  luaL_requiref(L_, LUA_TABLIBNAME, luaopen_table, 1);
  lua_pop(L_, 4);

  lua_pushglobaltable(L_);
  for (const char* name : {"dofile", "loadfile", "collectgarbage"}) {
    lua_pushnil(L_);
    lua_setfield(L_, -2, name);
  }
  lua_pushcfunction(L_, sandbox_print);
  lua_setfield(L_, -2, "print");
  lua_getfield(L_, -1, "load");
  lua_pushcclosure(L_, sandbox_load, 1);
  lua_setfield(L_, -2, "load");
  for (const char* name : {"pcall", "xpcall"}) {
    lua_getfield(L_, -1, name);
    lua_pushcclosure(L_, sandbox_guarded_call, 1);
    lua_setfield(L_, -2, name);
  }
  lua_getfield(L_, -1, "setmetatable");
  lua_pushcclosure(L_, sandbox_setmetatable, 1);
  lua_setfield(L_, -2, "setmetatable");
  lua_getfield(L_, -1, LUA_STRLIBNAME);
  lua_pushcfunction(L_, refuse_dump);
  lua_setfield(L_, -2, "dump");
  for (const char* name : {"find", "match", "gmatch", "gsub", "rep"}) wrap_library_function(L_, name);
  lua_pop(L_, 1);
  lua_getfield(L_, -1, LUA_TABLIBNAME);
  wrap_library_function(L_, "move");
  lua_pop(L_, 1);
  lua_getfield(L_, -1, LUA_MATHLIBNAME);
  lua_pushnil(L_);  // the DSL installs a seeded math.random
  lua_setfield(L_, -2, "random");
  lua_pushcfunction(L_, refuse_randomseed);
  lua_setfield(L_, -2, "randomseed");
  lua_pop(L_, 1);

  // Every global present now is known (for suggestions); then reading an unknown one is an error.
  lua_pushnil(L_);
  while (lua_next(L_, -2)) {
    if (lua_type(L_, -2) == LUA_TSTRING) known_globals_.emplace_back(lua_tostring(L_, -2));
    lua_pop(L_, 1);
  }
  lua_newtable(L_);
  lua_pushcfunction(L_, strict_index);
  lua_setfield(L_, -2, "__index");
  lua_pushliteral(L_, "locked: unknown names are errors");  // getmetatable(_G) sees this; setmetatable refuses
  lua_setfield(L_, -2, "__metatable");
  lua_setmetatable(L_, -2);
  lua_pop(L_, 1);
}

void LuaSandbox::load_text(const std::string& text, const std::string& chunk_name) {
  const std::string name = "@" + chunk_name;
  remaining_ = limits_.load_instructions;
  out_of_budget_ = out_of_memory_ = out_of_time_ = interrupted_ = false;
  const int status = luaL_loadbufferx(L_, text.data(), text.size(), name.c_str(), "t");
  if (status == LUA_OK) return;
  std::string msg = lua_tostring(L_, -1) ? lua_tostring(L_, -1) : "cannot load the script";
  lua_pop(L_, 1);
  if (status == LUA_ERRMEM || out_of_memory_) msg = chunk_name + ": memory cap exceeded while compiling";
  throw ScenarioError(msg);
}

std::string LuaSandbox::protected_call(int nargs, int nresults, std::int64_t budget, const Deadline& deadline) {
  remaining_ = budget;
  deadline_ = deadline;
  out_of_budget_ = out_of_memory_ = out_of_time_ = interrupted_ = false;
  error_where_[0] = '\0';
  const int handler = lua_gettop(L_) - nargs;  // below the function
  lua_pushcfunction(L_, note_error_where);
  lua_insert(L_, handler);
  const int status = lua_pcall(L_, nargs, nresults, handler);
  lua_remove(L_, handler);
  if (status == LUA_OK) return "";
  if (interrupted_) {
    lua_pop(L_, 1);
    throw ScenarioInterrupted(limit_message());
  }
  std::string msg;
  if (limit_hit() || status == LUA_ERRMEM) {
    out_of_memory_ = out_of_memory_ || status == LUA_ERRMEM;
    msg = limit_message();
  } else {
    msg = error_text();
  }
  lua_pop(L_, 1);
  if (interrupted_) throw ScenarioInterrupted(limit_message());
  return msg;
}

// The error object on top as text. A table's __tostring is Lua code that may fail or loop, so it
// runs protected, with a small budget and deadline of its own.
std::string LuaSandbox::error_text() {
  if (lua_type(L_, -1) == LUA_TSTRING) return lua_tostring(L_, -1);
  const std::string type = luaL_typename(L_, -1);
  lua_pushcfunction(L_, error_to_string);
  lua_pushvalue(L_, -2);
  remaining_ = 100'000;
  deadline_ = deadline_in(0.5, "0.5 s turning an error into text");
  std::string text;
  if (lua_pcall(L_, 1, 1, 0) == LUA_OK && lua_type(L_, -1) == LUA_TSTRING) text = lua_tostring(L_, -1);
  else text = "an error whose value (a " + type + ") cannot be turned into text";
  if (error_where_[0]) text = error_where_ + std::string(": ") + text;
  lua_pop(L_, 1);
  out_of_budget_ = out_of_time_ = false;
  return text;
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
  const std::string* best = nullptr;
  std::size_t best_d = 0;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (!best || d < best_d || (d == best_d && c < *best)) {
      best = &c;
      best_d = d;
    }
  }
  // A suggestion only when it is plausibly the same word: at most a third of it changed.
  if (!best || best_d == 0 || best_d > std::max<std::size_t>(1, word.size() / 3)) return "";
  return " (did you mean '" + *best + "'?)";
}

}  // namespace rvs::engine
