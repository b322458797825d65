// A thin, sandboxed Lua 5.4 state for scenario scripts: only the base, math, string and table
// libraries (no io, os, package, debug, dofile/loadfile, binary chunks, __gc finalizers), a memory
// cap through our own allocator, an instruction budget and a wall-clock deadline through a count
// and call hook, and caps on the work a single C function may do (pattern matching, load's reader,
// table.move), so a script can neither touch the machine nor hang or exhaust it.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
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

/// Raised when a run is asked to stop (SIGINT, SIGTERM) while the script runs: not the script's
/// mistake, so not a ScenarioError.
class ScenarioInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LuaLimits {
  std::int64_t load_instructions = 50'000'000;     ///< the script's top level
  std::int64_t callback_instructions = 5'000'000;  ///< each at/every/when call
  std::size_t memory_bytes = 64u << 20;            ///< whole state
  // Wall-clock limits, for work the instruction count does not see (C functions, the parser).
  // Far above what a valid scenario needs, so they never change a valid run's outcome.
  double load_seconds = 5.0;            ///< the top level, and each --set value
  double tick_event_seconds = 1.0;      ///< all event calls of one simulated tick together
  double run_event_seconds = 5.0;       ///< all event calls of a whole run together
  std::size_t max_pending_events = 10000;  ///< at/every/when scheduled and not yet done
};

/// The limit on the cost of one string.find/match/gmatch/gsub call: about (n+1)^(q+1) steps for a
/// subject of n bytes and a pattern with q repetitions (* + - ? %b %1…), the backtracking worst case,
/// each step scanning at most the pattern's longest set [...].
inline constexpr double kMaxPatternSteps = 5e7;
/// The most source text load() may collect from a reader function.
inline constexpr std::size_t kMaxLoadReaderBytes = 1u << 20;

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

  using Clock = std::chrono::steady_clock;
  /// When a call must end, and which limit that is for the message ("5 s of Lua at load"). The
  /// text is not copied (an event's deadline is made every tick, which must not allocate): it must
  /// outlive the calls made under it.
  struct Deadline {
    Clock::time_point at;
    std::string_view what;
  };
  static Deadline deadline_in(double seconds, std::string_view what);

  /// Calls the function below `nargs` arguments on the stack with `budget` instructions, until
  /// `deadline`; leaves `nresults` results. Returns the error message ("" on success); the limits
  /// give their own messages. Throws ScenarioInterrupted when a stop was requested.
  std::string protected_call(int nargs, int nresults, std::int64_t budget, const Deadline& deadline);
  /// Moves the running call's deadline later: time a C function spent on work that is not the
  /// script's (bounded by a count of its own).
  void extend_deadline(Clock::duration by) { deadline_.at += by; }

  /// Asks every running script to stop at its next check (async-signal-safe: one atomic store).
  static void request_interrupt();
  static void clear_interrupt();
  static bool interrupt_requested();

  /// Known global names (for did-you-mean on a misspelt one); the DSL registers its own.
  void add_known_global(const std::string& name) { known_globals_.push_back(name); }
  const std::vector<std::string>& known_globals() const { return known_globals_; }
  /// did_you_mean(name, known_globals()), remembered: a script may read an unknown name in a loop.
  std::string global_suggestion(const std::string& name);

  /// Used by the hooks (public for the C callbacks).
  static LuaSandbox* from(lua_State* L);
  bool out_of_budget() const { return out_of_budget_; }
  bool out_of_memory() const { return out_of_memory_; }
  bool out_of_time() const { return out_of_time_; }
  bool interrupted() const { return interrupted_; }
  bool limit_hit() const { return out_of_budget_ || out_of_memory_ || out_of_time_ || interrupted_; }
  std::string limit_message() const;

 private:
  static void* allocate(void* ud, void* ptr, std::size_t old_size, std::size_t new_size);
  static void count_hook(lua_State* L, lua_Debug* ar);
  static int note_error_where(lua_State* L);
  [[noreturn]] void raise_limit(lua_State* L, lua_Debug* ar, bool* flag);
  std::string error_text();
  void open_libraries();

  LuaLimits limits_;
  lua_State* L_ = nullptr;
  std::size_t used_bytes_ = 0;
  std::int64_t remaining_ = 0;
  bool out_of_budget_ = false, out_of_memory_ = false, out_of_time_ = false, interrupted_ = false;
  Deadline deadline_;
  char budget_where_[256] = "", memory_where_[256] = "";  // "src:line" where a limit was hit
  char sampled_where_[256] = "";
  char error_where_[256] = "";  // "src:line" that raised an error value other than a string  // the count hook's last "src:line" (see kWhereFromAllocator)
  std::vector<std::string> known_globals_;
  std::vector<std::pair<std::string, std::string>> suggestions_;  // name → hint, a small cache
};

/// Levenshtein distance, for did-you-mean suggestions.
/// " (did you mean 'x'?)" for the closest candidate within a small distance, else "".
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace rvs::engine
