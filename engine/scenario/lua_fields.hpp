// Reading the DSL's tables: `Fields` checks a declaration's keys against the section's known keys
// (suggesting the closest for a misspelt one), and every value's type and range, throwing
// UserError with a message that says what would be right. Only for the scenario DSL's C callbacks,
// which turn UserError into a Lua error naming the calling line.
#pragma once

#include <lua.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "engine/scenario/lua_sandbox.hpp"

namespace rvs::engine::lua_fields {

/// A mistake in a declaration; the message has no location yet (the C boundary adds file:line).
/// `key`, when known, lets the boundary point at the key's own line in a multi-line table.
struct UserError {
  std::string message;
  std::string key;
};

[[noreturn]] inline void fail(const std::string& message) { throw UserError{message, ""}; }
[[noreturn]] inline void fail_at(const std::string& key, const std::string& message) { throw UserError{message, key}; }

inline std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

inline std::string join(const std::vector<std::string>& words) {
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : ", ") + w;
  return out;
}

// What a Lua value is, for "got …" in messages.
inline std::string describe_value(lua_State* L, int index) {
  switch (lua_type(L, index)) {
    case LUA_TSTRING: return std::string("the string \"") + lua_tostring(L, index) + "\"";
    case LUA_TNUMBER: return "the number " + fmt(lua_tonumber(L, index));
    case LUA_TBOOLEAN: return lua_toboolean(L, index) ? "true" : "false";
    case LUA_TNIL: return "nothing (nil)";
    default: return std::string("a ") + luaL_typename(L, index);
  }
}

enum class Range { kFinite, kPositive, kNonNegative };

// The fields of one declaration table, e.g. drone{ position = {…}, yaw_deg = 0 }.
class Fields {
 public:
  Fields(lua_State* L, int index, std::string section, std::vector<std::string> keys)
      : L_(L), index_(lua_absindex(L, index)), section_(std::move(section)), keys_(std::move(keys)) {
    if (lua_type(L_, index_) != LUA_TTABLE) {
      fail(section_ + " expects a table of named values, e.g. " + example() + "; got " + describe_value(L_, index_));
    }
    check_keys();
  }

  const std::string& section() const { return section_; }

  bool has(const char* key) {
    push(key);
    const bool present = !lua_isnil(L_, -1);
    lua_pop(L_, 1);
    return present;
  }

  double number(const char* key, double current, Range range = Range::kFinite, const char* unit = "") {
    if (!has(key)) return current;
    push(key);
    const double v = checked_number(-1, key, unit);
    lua_pop(L_, 1);
    check_range(key, v, range, unit);
    return v;
  }

  int integer(const char* key, int current, int min, int max) {
    if (!has(key)) return current;
    const double v = number(key, current);
    if (v != std::floor(v) || v < min || v > max) {
      fail_at(key, section_ + ": " + key + " = " + fmt(v) + ": must be a whole number from " + std::to_string(min) + " to " +
           std::to_string(max));
    }
    return static_cast<int>(v);
  }

  bool boolean(const char* key, bool current) {
    if (!has(key)) return current;
    push(key);
    if (lua_type(L_, -1) != LUA_TBOOLEAN) fail_at(key, section_ + ": " + key + " must be true or false; got " + describe_value(L_, -1));
    const bool v = lua_toboolean(L_, -1);
    lua_pop(L_, 1);
    return v;
  }

  std::string string(const char* key, const std::string& current) {
    if (!has(key)) return current;
    push(key);
    if (lua_type(L_, -1) != LUA_TSTRING) fail_at(key, section_ + ": " + key + " must be a string; got " + describe_value(L_, -1));
    std::string v = lua_tostring(L_, -1);
    lua_pop(L_, 1);
    return v;
  }

  std::string choice(const char* key, const std::string& current, const std::vector<std::string>& options) {
    const std::string v = string(key, current);
    if (std::find(options.begin(), options.end(), v) == options.end()) {
      fail_at(key, section_ + ": " + key + " = \"" + v + "\"" + did_you_mean(v, options) + ": must be one of " + join(options));
    }
    return v;
  }

  /// A list of n numbers, e.g. position = {x, y, z}.
  Eigen::VectorXd vector(const char* key, const Eigen::VectorXd& current, const char* what) {
    if (!has(key)) return current;
    push(key);
    Eigen::VectorXd v = list_at(-1, key, current.size(), what);
    lua_pop(L_, 1);
    return v;
  }
  Eigen::Vector3d vec3(const char* key, const Eigen::Vector3d& current, const char* what) {
    return vector(key, current, what);
  }

  /// The value at key as a list of numbers of one of the given lengths (empty: absent/not a list).
  Eigen::VectorXd list_at(int index, const char* key, Eigen::Index n, const char* what) {
    index = lua_absindex(L_, index);
    const auto len = lua_type(L_, index) == LUA_TTABLE ? static_cast<Eigen::Index>(lua_rawlen(L_, index)) : -1;
    if (len != n) {
      fail_at(key, section_ + ": " + key + " must be a list of " + std::to_string(n) + " numbers " + what + "; got " +
           (len >= 0 ? "a list of " + std::to_string(len) : describe_value(L_, index)));
    }
    Eigen::VectorXd v(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      lua_rawgeti(L_, index, i + 1);
      v[i] = checked_number(-1, (std::string(key) + "[" + std::to_string(i + 1) + "]").c_str(), "");
      lua_pop(L_, 1);
    }
    return v;
  }

  /// Pushes the value at key (raw) and returns its Lua type.
  int push(const char* key) {
    lua_pushstring(L_, key);
    return lua_rawget(L_, index_);
  }

  [[noreturn]] void bad(const char* key, const std::string& what) { fail_at(key, section_ + ": " + key + " " + what); }

 private:
  std::string example() const {
    const std::string bare = section_.substr(0, section_.find('{'));
    return bare + "{ " + (keys_.empty() ? "" : keys_.front() + " = … ") + "}";
  }

  void check_keys() {
    std::vector<std::string> unknown;
    lua_pushnil(L_);
    while (lua_next(L_, index_)) {
      lua_pop(L_, 1);
      if (lua_type(L_, -1) != LUA_TSTRING) {
        lua_pop(L_, 1);
        fail(section_ + ": every value needs a name (key = value); found an unnamed entry");
      }
      const std::string key = lua_tostring(L_, -1);
      if (std::find(keys_.begin(), keys_.end(), key) == keys_.end()) unknown.push_back(key);
    }
    if (unknown.empty()) return;
    std::sort(unknown.begin(), unknown.end());  // table order is not deterministic
    fail_at(unknown.front(), section_ + ": unknown key '" + unknown.front() + "'" + did_you_mean(unknown.front(), keys_) +
         "; known keys: " + join(keys_));
  }

  double checked_number(int index, const char* key, const char* unit) {
    if (lua_type(L_, index) != LUA_TNUMBER) {
      fail_at(key, section_ + ": " + key + " must be a number" + (*unit ? std::string(" (") + unit + ")" : "") + "; got " +
           describe_value(L_, index));
    }
    const double v = lua_tonumber(L_, index);
    if (!std::isfinite(v)) fail_at(key, section_ + ": " + key + " is " + fmt(v) + "; it must be a finite number");
    return v;
  }

  void check_range(const char* key, double v, Range range, const char* unit) {
    const std::string u = *unit ? std::string(" ") + unit : "";
    if (range == Range::kPositive && !(v > 0.0)) fail_at(key, section_ + ": " + key + " = " + fmt(v) + u + ": must be positive");
    if (range == Range::kNonNegative && !(v >= 0.0)) fail_at(key, section_ + ": " + key + " = " + fmt(v) + u + ": must not be negative");
  }

  lua_State* L_;
  int index_;
  std::string section_;
  std::vector<std::string> keys_;
};

inline std::string trim_where(std::string where) {
  while (!where.empty() && (where.back() == ' ' || where.back() == ':')) where.pop_back();
  return where;
}

// "file:line" of the Lua code that called the running C function.
inline std::string caller_where(lua_State* L) {
  luaL_where(L, 1);
  std::string w = lua_tostring(L, -1);
  lua_pop(L, 1);
  return trim_where(w);
}

}  // namespace rvs::engine::lua_fields
