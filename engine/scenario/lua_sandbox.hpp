// A thin, sandboxed Lua 5.4 state for scenario scripts: only the base, math, string and table
// libraries (no io, os, package, debug, dofile/loadfile, binary chunks), a memory cap through our
// own allocator and an instruction budget through a count hook, so a script can neither touch the
// machine nor hang or exhaust it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

struct lua_State;
struct lua_Debug;

namespace rvs::engine {

/// A user's mistake in a scenario (or in its --set overrides). The message starts with where
/// (file:line) and says what would be right.
class ScenarioError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct LuaLimits {
  std::int64_t load_instructions = 50'000'000;     ///< the script's top level
  std::int64_t callback_instructions = 5'000'000;  ///< each at/every/when call
  std::size_t memory_bytes = 64u << 20;            ///< whole state
};

class LuaSandbox {
 public:
  explicit LuaSandbox(const LuaLimits& limits = LuaLimits{});
  ~LuaSandbox();
  LuaSandbox(const LuaSandbox&) = delete;
  LuaSandbox& operator=(const LuaSandbox&) = delete;

  lua_State* state() const { return L_; }
  const LuaLimits& limits() const { return limits_; }

  /// Compiles a text chunk (binary chunks are refused) and pushes it; throws ScenarioError with
  /// Lua's "file:line: …" message on a syntax error. chunk_name: the file name shown in messages.
  void load_text(const std::string& text, const std::string& chunk_name);

  /// Calls the function below `nargs` arguments on the stack with `budget` instructions;
  /// leaves `nresults` results. Returns the error message ("" on success); the budget and the
  /// memory cap give their own messages.
  std::string protected_call(int nargs, int nresults, std::int64_t budget);

  /// Known global names (for did-you-mean on a misspelt one); the DSL registers its own.
  void add_known_global(const std::string& name) { known_globals_.push_back(name); }
  const std::vector<std::string>& known_globals() const { return known_globals_; }

  /// Used by the hooks (public for the C callbacks).
  static LuaSandbox* from(lua_State* L);
  bool out_of_budget() const { return out_of_budget_; }
  bool out_of_memory() const { return out_of_memory_; }
  std::string limit_message() const;

 private:
  static void* allocate(void* ud, void* ptr, std::size_t old_size, std::size_t new_size);
  static void count_hook(lua_State* L, lua_Debug* ar);
  void open_libraries();

  LuaLimits limits_;
  lua_State* L_ = nullptr;
  std::size_t used_bytes_ = 0;
  std::int64_t remaining_ = 0;
  bool out_of_budget_ = false, out_of_memory_ = false;
  char budget_where_[256] = "", memory_where_[256] = "";  // "src:line" where a limit was hit
  char sampled_where_[256] = "";  // the count hook's last "src:line" (see kWhereFromAllocator)
  std::vector<std::string> known_globals_;
};

/// Levenshtein distance, for did-you-mean suggestions.
/// " (did you mean 'x'?)" for the closest candidate within a small distance, else "".
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace rvs::engine
