// --set section.key=value: overrides applied after the script ran, with the same checks as the
// declarations (the value is parsed as Lua).
#include "engine/scenario/scenario_dsl.hpp"

#include <algorithm>

namespace rvs::engine {
namespace dsl {

// (section, value table, "--set text") → the section's checks, with the override named.
int l_apply_override(Impl& self, lua_State* L) {
  const std::string section = lua_tostring(L, 1), text = lua_tostring(L, 3);
  try {
    apply_section(self, L, section, 2);
  } catch (const UserError& e) {
    fail("--set " + text + ": " + e.message);
  }
  return 0;
}

}  // namespace dsl

using namespace dsl;

void Impl::parse_overrides() {
  for (const std::string& text : options.overrides) {
    const auto eq = text.find('='), dot = text.find('.');
    if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot == 0 || dot + 1 == eq) {
      throw ScenarioError("--set " + text + ": expected section.key=value, e.g. --set controller.horizon=15");
    }
    Override o{text.substr(0, dot), text.substr(dot + 1, eq - dot - 1), text.substr(eq + 1), text};
    if (std::find(kSections.begin(), kSections.end(), o.section) == kSections.end()) {
      throw ScenarioError("--set " + text + ": unknown section '" + o.section + "'" + did_you_mean(o.section, kSections) +
                          "; --set works on " + join(kSections));
    }
    if (o.section == "scenario" && o.key == "seed" && !options.seed) {
      char* end = nullptr;
      const unsigned long long seed = std::strtoull(o.value.c_str(), &end, 10);
      if (end && *end == '\0' && !o.value.empty()) options.seed = seed;
    }
    overrides.push_back(o);
  }
}

void Impl::apply_overrides() {
  lua_State* L = lua.state();
  for (const Override& o : overrides) {
    if (o.section == "scenario" && o.key == "seed" && options.seed) continue;  // seeded before the script ran
    lua_pushlightuserdata(L, this);
    lua_pushcclosure(L, thunk<l_apply_override>, 1);
    lua_pushstring(L, o.section.c_str());
    lua_newtable(L);
    // The value: a number, true/false, a Lua table/string literal ({0, 0, -2}, "x"), else a bare word.
    char* end = nullptr;
    const double number = std::strtod(o.value.c_str(), &end);
    if (!o.value.empty() && end && *end == '\0') {
      lua_pushnumber(L, number);
    } else if (o.value == "true" || o.value == "false") {
      lua_pushboolean(L, o.value == "true");
    } else if (!o.value.empty() && (o.value[0] == '{' || o.value[0] == '"' || o.value[0] == '\'')) {
      lua.load_text("return " + o.value, "--set " + o.text);
      const std::string err = lua.protected_call(0, 1, lua.limits().callback_instructions, load_deadline());
      if (!err.empty()) throw ScenarioError("--set " + o.text + ": the value is not valid: " + err);
    } else {
      lua_pushstring(L, o.value.c_str());
    }
    lua_setfield(L, -2, o.key.c_str());
    lua_pushstring(L, o.text.c_str());
    const std::string err = lua.protected_call(3, 0, lua.limits().callback_instructions, load_deadline());
    if (!err.empty()) throw ScenarioError(err);
  }
}

}  // namespace rvs::engine
