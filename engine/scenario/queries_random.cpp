// Queries of the running simulation (sim.time(), drone.position(), drone.velocity(), clearance())
// and the seeded draws (random.uniform/normal/integer, math.random), recorded for sweeps.
#include "engine/scenario/scenario_dsl.hpp"

#include <cmath>

namespace rvs::engine {
namespace dsl {

void push_vec3(lua_State* L, const Eigen::Vector3d& v) {
  lua_createtable(L, 3, 0);
  for (int i = 0; i < 3; ++i) {
    lua_pushnumber(L, v[i]);
    lua_rawseti(L, -2, i + 1);
  }
}

int l_time(Impl& self, lua_State* L) {
  lua_pushnumber(L, self.running("sim.time()").time());
  return 1;
}
int l_position(Impl& self, lua_State* L) {
  push_vec3(L, self.running("drone.position()").drone_position());
  return 1;
}
int l_velocity(Impl& self, lua_State* L) {
  push_vec3(L, self.running("drone.velocity()").drone_velocity());
  return 1;
}
int l_clearance(Impl& self, lua_State* L) {
  lua_pushnumber(L, self.running("clearance()").clearance());
  return 1;
}

double number_argument(lua_State* L, int index, const char* call) {
  if (lua_type(L, index) != LUA_TNUMBER || !std::isfinite(lua_tonumber(L, index))) {
    fail(std::string(call) + ": argument " + std::to_string(index) + " must be a finite number; got " + describe_value(L, index));
  }
  return lua_tonumber(L, index);
}

int l_uniform(Impl& self, lua_State* L) {
  const double lo = number_argument(L, 1, "random.uniform(lo, hi)"), hi = number_argument(L, 2, "random.uniform(lo, hi)");
  if (hi < lo) fail("random.uniform(" + fmt(lo) + ", " + fmt(hi) + "): need lo <= hi");
  lua_pushnumber(L, self.drawn(L, "random.uniform", self.rng.uniform(lo, hi), 3));
  return 1;
}

int l_normal(Impl& self, lua_State* L) {
  const double mean = number_argument(L, 1, "random.normal(mean, sigma)"), sigma = number_argument(L, 2, "random.normal(mean, sigma)");
  if (sigma < 0.0) fail("random.normal(" + fmt(mean) + ", " + fmt(sigma) + "): sigma must not be negative");
  lua_pushnumber(L, self.drawn(L, "random.normal", self.rng.normal(mean, sigma), 3));
  return 1;
}

// A whole number in [lo, hi], uniformly (rejection keeps it unbiased).
lua_Integer draw_integer(Random& rng, lua_Integer lo, lua_Integer hi) {
  const std::uint64_t span = static_cast<std::uint64_t>(hi) - static_cast<std::uint64_t>(lo) + 1;
  if (span == 0) return static_cast<lua_Integer>(rng.next_u64());
  const std::uint64_t limit = UINT64_MAX - UINT64_MAX % span;
  std::uint64_t x;
  do x = rng.next_u64();
  while (x >= limit);
  return static_cast<lua_Integer>(static_cast<std::uint64_t>(lo) + x % span);
}

// Draws are recorded as doubles (summary.json, sweeps), so the integers are those a double holds
// exactly: within ±2^53.
constexpr lua_Integer kMaxDrawnInteger = lua_Integer{1} << 53;

lua_Integer integer_argument(lua_State* L, int index, const char* call) {
  lua_Integer i = 0;
  if (!lua_isinteger(L, index)) {
    const double v = number_argument(L, index, call);
    if (v != std::floor(v)) fail(std::string(call) + ": argument " + std::to_string(index) + " = " + fmt(v) + " must be a whole number");
    if (std::abs(v) > static_cast<double>(kMaxDrawnInteger)) i = kMaxDrawnInteger + 1;
    else i = static_cast<lua_Integer>(v);
  } else {
    i = lua_tointeger(L, index);
  }
  if (i > kMaxDrawnInteger || i < -kMaxDrawnInteger) {
    fail(std::string(call) + ": argument " + std::to_string(index) + " is out of range; random integers are drawn within ±2^53 (" +
         std::to_string(kMaxDrawnInteger) + ")");
  }
  return i;
}

int l_integer(Impl& self, lua_State* L) {
  const lua_Integer lo = integer_argument(L, 1, "random.integer(lo, hi)"), hi = integer_argument(L, 2, "random.integer(lo, hi)");
  if (hi < lo) fail("random.integer(" + std::to_string(lo) + ", " + std::to_string(hi) + "): need lo <= hi");
  lua_pushinteger(L, static_cast<lua_Integer>(self.drawn(L, "random.integer", static_cast<double>(draw_integer(self.rng, lo, hi)), 3)));
  return 1;
}

// math.random with Lua's signature, drawn from the scenario's seeded generator.
int l_math_random(Impl& self, lua_State* L) {
  const int n = lua_gettop(L);
  if (n == 0) {
    lua_pushnumber(L, self.drawn(L, "math.random", self.rng.uniform(), 99));
    return 1;
  }
  const lua_Integer lo = n >= 2 ? integer_argument(L, 1, "math.random(m, n)") : 1;
  const lua_Integer hi = integer_argument(L, n >= 2 ? 2 : 1, "math.random(m, n)");
  if (hi < lo) fail("math.random: interval is empty");
  lua_pushinteger(L, static_cast<lua_Integer>(self.drawn(L, "math.random", static_cast<double>(draw_integer(self.rng, lo, hi)), 99)));
  return 1;
}

}  // namespace dsl
}  // namespace rvs::engine
