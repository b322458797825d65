// The sandboxed Lua state (see lua_sandbox.hpp). Lua is C and reports errors with longjmp, so the
// C callbacks here never hold C++ objects with destructors across a Lua call that may raise.
#include "engine/scenario/lua_sandbox.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <lua.hpp>

#include "engine/core/text.hpp"

namespace rvs::engine {
namespace {

constexpr int kHookEvery = 1000;  // instructions between budget checks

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

// load(chunk [, chunkname [, mode [, env]]]) with mode forced to text: a binary chunk could crash
// the interpreter (Lua does not verify bytecode).
int sandbox_load(lua_State* L) {
  lua_settop(L, 4);
  lua_pushstring(L, "t");
  lua_replace(L, 3);
  if (lua_isnone(L, 4) || lua_isnil(L, 4)) lua_settop(L, 3);
  const int n = lua_gettop(L);
  lua_pushvalue(L, lua_upvalueindex(1));  // the original load
  lua_insert(L, 1);
  lua_call(L, n, LUA_MULTRET);
  return lua_gettop(L);
}

// pcall/xpcall that cannot swallow the instruction budget or the memory cap: when the inner call
// failed on one of them, it is raised again.
int sandbox_guarded_call(lua_State* L) {
  const int n = lua_gettop(L);
  lua_pushvalue(L, lua_upvalueindex(1));  // the original pcall or xpcall
  lua_insert(L, 1);
  lua_call(L, n, LUA_MULTRET);
  LuaSandbox* self = LuaSandbox::from(L);
  if (!lua_toboolean(L, 1) && (self->out_of_budget() || self->out_of_memory())) {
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
    const std::string hint = did_you_mean(name, self->known_globals());  // destroyed before the error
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
  lua_sethook(L_, &LuaSandbox::count_hook, LUA_MASKCOUNT, kHookEvery);
  remaining_ = limits_.load_instructions;
  open_libraries();
}

LuaSandbox::~LuaSandbox() {
  if (L_) lua_close(L_);
}

LuaSandbox* LuaSandbox::from(lua_State* L) { return *static_cast<LuaSandbox**>(lua_getextraspace(L)); }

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

void LuaSandbox::count_hook(lua_State* L, lua_Debug* ar) {
  LuaSandbox* self = from(L);
  self->remaining_ -= kHookEvery;
  if (!kWhereFromAllocator && lua_getinfo(L, "Sl", ar) && ar->currentline > 0) {
    std::snprintf(self->sampled_where_, sizeof self->sampled_where_, "%s:%d", ar->short_src, ar->currentline);
  }
  if (self->remaining_ > 0 && !self->out_of_budget_) return;
  if (!self->out_of_budget_) {
    self->out_of_budget_ = true;
    char where[256] = "";
    if (lua_getinfo(L, "Sl", ar) && ar->currentline > 0) std::snprintf(where, sizeof where, "%s:%d", ar->short_src, ar->currentline);
    else innermost_lua_where(L, where, sizeof where);
    std::snprintf(self->budget_where_, sizeof self->budget_where_, "%s", where);
  }
  lua_pushstring(L, self->limit_message().c_str());
  lua_error(L);
}

std::string LuaSandbox::limit_message() const {
  if (out_of_memory_) {
    return std::string(memory_where_[0] ? memory_where_ : "?") + ": memory cap of " +
           std::to_string(limits_.memory_bytes >> 20) + " MiB exceeded (a table or string that keeps growing?)";
  }
  return std::string(budget_where_[0] ? budget_where_ : "?") + ": instruction budget exceeded (a loop that never ends?): " +
         "a scenario may run " + std::to_string(limits_.load_instructions) + " Lua instructions at load and " +
         std::to_string(limits_.callback_instructions) + " in each event call";
}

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
  lua_getfield(L_, -1, LUA_STRLIBNAME);
  lua_pushcfunction(L_, refuse_dump);
  lua_setfield(L_, -2, "dump");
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
  lua_setmetatable(L_, -2);
  lua_pop(L_, 1);
}

void LuaSandbox::load_text(const std::string& text, const std::string& chunk_name) {
  const std::string name = "@" + chunk_name;
  remaining_ = limits_.load_instructions;
  const int status = luaL_loadbufferx(L_, text.data(), text.size(), name.c_str(), "t");
  if (status == LUA_OK) return;
  std::string msg = lua_tostring(L_, -1) ? lua_tostring(L_, -1) : "cannot load the script";
  lua_pop(L_, 1);
  if (status == LUA_ERRMEM || out_of_memory_) msg = chunk_name + ": memory cap exceeded while compiling";
  throw ScenarioError(msg);
}

std::string LuaSandbox::protected_call(int nargs, int nresults, std::int64_t budget) {
  remaining_ = budget;
  out_of_budget_ = out_of_memory_ = false;
  const int status = lua_pcall(L_, nargs, nresults, 0);
  if (status == LUA_OK) return "";
  std::string msg;
  if (out_of_budget_ || out_of_memory_ || status == LUA_ERRMEM) {
    out_of_memory_ = out_of_memory_ || status == LUA_ERRMEM;
    msg = limit_message();
  } else {
    std::size_t len = 0;
    const char* s = luaL_tolstring(L_, -1, &len);
    msg.assign(s, len);
    lua_pop(L_, 1);
  }
  lua_pop(L_, 1);
  return msg;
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
