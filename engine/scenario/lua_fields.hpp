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

/// Every number a declaration gives is within ±this (a documented outer bound; many keys have a
/// tighter one), so that no count, size or tick computed from it can overflow.
inline constexpr double kMaxMagnitude = 1e9;
/// The longest string value (a name, a description).
inline constexpr std::size_t kMaxText = 1024;

/// Whether s[0, n) is well-formed UTF-8 with no NUL byte: names go to summary.json and the
/// terminal, where neither may appear.
inline bool is_clean_text(const char* s, std::size_t n) {
  for (std::size_t i = 0; i < n;) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c == 0) return false;
    if (c < 0x80) {
      ++i;
      continue;
    }
    const std::size_t len = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 ? 2 : 0;
    if (len == 0 || c > 0xF4 || i + len > n) return false;
    for (std::size_t k = 1; k < len; ++k) {
      if ((static_cast<unsigned char>(s[i + k]) & 0xC0) != 0x80) return false;
    }
    const auto c1 = static_cast<unsigned char>(s[i + 1]);
    if ((c == 0xE0 && c1 < 0xA0) || (c == 0xED && c1 > 0x9F) || (c == 0xF0 && c1 < 0x90) || (c == 0xF4 && c1 > 0x8F)) return false;
    i += len;
  }
  return true;
}

// What a Lua value is, for "got …" in messages.
inline std::string describe_value(lua_State* L, int index) {
  switch (lua_type(L, index)) {
    case LUA_TSTRING: {
      std::size_t n = 0;
      const char* text = lua_tolstring(L, index, &n);
      if (n > 80 || !is_clean_text(text, n)) return "a string of " + std::to_string(n) + " bytes";
      return std::string("the string \"") + text + "\"";
    }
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
  lua_State* state() const { return L_; }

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

  /// A number that must also be at most `max` (with the range's lower bound).
  double number_up_to(const char* key, double current, Range range, double max, const char* unit = "") {
    const double v = number(key, current, range, unit);
    if (v > max) {
      fail_at(key, section_ + ": " + key + " = " + fmt(v) + (*unit ? std::string(" ") + unit : "") + ": must be at most " + fmt(max) +
                       (*unit ? std::string(" ") + unit : ""));
    }
    return v;
  }

  /// A number from min to max.
  double number_in(const char* key, double current, double min, double max, const char* unit = "") {
    const double v = number(key, current, Range::kFinite, unit);
    if (v < min || v > max) {
      const std::string u = *unit ? std::string(" ") + unit : "";
      fail_at(key, section_ + ": " + key + " = " + fmt(v) + u + ": must be from " + fmt(min) + " to " + fmt(max) + u);
    }
    return v;
  }

  /// A list of three numbers each within ±max_abs (a position within the world).
  Eigen::Vector3d vec3_within(const char* key, const Eigen::Vector3d& current, const char* what, double max_abs) {
    const Eigen::Vector3d v = vec3(key, current, what);
    if (v.cwiseAbs().maxCoeff() > max_abs) {
      fail_at(key, section_ + ": " + key + " = {" + fmt(v.x()) + ", " + fmt(v.y()) + ", " + fmt(v.z()) + "}: each coordinate must be within ±" +
                       fmt(max_abs) + " m of the origin");
    }
    return v;
  }

  int integer(const char* key, int current, int min, int max, const char* unit = "") {
    if (!has(key)) return current;
    const double v = number(key, current, Range::kFinite, unit);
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
    std::size_t n = 0;
    const char* text = lua_tolstring(L_, -1, &n);
    std::string v(text, n);
    lua_pop(L_, 1);
    check_text(key, v);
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

  /// A string value must be short, clean text.
  void check_text(const char* key, const std::string& v) const {
    if (v.size() > kMaxText) {
      fail_at(key, section_ + ": " + key + " is " + std::to_string(v.size()) + " bytes long; at most " + std::to_string(kMaxText));
    }
    if (!is_clean_text(v.data(), v.size())) {
      fail_at(key, section_ + ": " + key + " must be text: valid UTF-8 with no NUL byte");
    }
  }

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
    if (std::abs(v) > kMaxMagnitude) {
      fail_at(key, section_ + ": " + key + " = " + fmt(v) + ": out of range; every number in a scenario is within ±" + fmt(kMaxMagnitude));
    }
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
