// The key table of the declarations (engine/scenario/scenario_keys.hpp) is the loader's: the keys
// it accepts, the units it names, what `rvs check --print` shows and the README's table.
#include "engine/scenario/scenario_keys.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <sstream>

#include "engine/scenario/scenario_script.hpp"

namespace rvs::engine {
namespace {

const std::string kSource = std::string(RVS_SOURCE_DIR) + "/";

std::string load_error(const std::string& text) {
  try {
    ScenarioScriptLua::load_string(text, "keys.lua");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

std::string joined(const std::vector<std::string>& words) {
  std::string out;
  for (const auto& w : words) out += (out.empty() ? "" : ", ") + w;
  return out;
}

// A script that gives `key = value` to the declaration, wherever the table nests it.
std::string script_with(const ScenarioDeclaration& d, const std::string& key, const std::string& value) {
  const std::string name = d.name;
  if (name == "targets") return "targets{ {position = {2, 0, -1.5}, " + key + " = " + value + "} }";
  if (name == "controller.ibvs") return "controller{ ibvs = { " + key + " = " + value + " } }";
  return name + "{ " + key + " = " + value + " }";
}

bool is_number(const std::string& text) {
  char* end = nullptr;
  std::strtod(text.c_str(), &end);
  return !text.empty() && *end == '\0';
}

TEST(ScenarioKeys, TheLoaderAcceptsExactlyTheTablesKeys) {
  for (const ScenarioDeclaration& d : scenario_declarations()) {
    const std::string error = load_error(script_with(d, "not_a_key", "1"));
    EXPECT_NE(error.find("unknown key 'not_a_key'; known keys: " + joined(scenario_key_names(d.name))), std::string::npos)
        << d.name << ": " << error;
  }
  EXPECT_NE(load_error("hover{ ofset = {0, 0, 0} }").find("(did you mean 'offset'?)"), std::string::npos);
}

// A number with a unit: the loader's message for a non-number names the unit the table gives,
// and names none where the table has none.
TEST(ScenarioKeys, TheUnitsTheLoaderNamesAreTheTables) {
  const ScenarioSpec defaults;
  int checked = 0;
  for (const ScenarioDeclaration& d : scenario_declarations()) {
    for (const ScenarioKey& k : d.keys) {
      const std::optional<std::string> value = k.value(defaults, 0);
      if (!value || !is_number(*value)) continue;
      const std::string error = load_error(script_with(d, k.name, "\"text\""));
      const std::string with_unit = std::string(k.name) + " must be a number (" + k.unit + ")";
      if (*k.unit) {
        EXPECT_NE(error.find(with_unit), std::string::npos) << d.name << "." << k.name << ": " << error;
      } else {
        EXPECT_EQ(error.find(std::string(k.name) + " must be a number ("), std::string::npos) << d.name << "." << k.name << ": " << error;
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 50);
}

// Every key is in the print, and the print is a scenario that loads to the same declarations.
void expect_print_round_trips(const std::string& file) {
  const auto script = ScenarioScriptLua::load_file(kSource + file);
  const std::string printed = print_scenario(script->spec());
  for (const ScenarioDeclaration& d : scenario_declarations()) {
    for (const ScenarioKey& k : d.keys) {
      const bool shown = printed.find(std::string(k.name) + " = ") != std::string::npos ||
                         printed.find("-- " + std::string(k.name) + ": not set") != std::string::npos;
      EXPECT_TRUE(shown) << file << ": " << d.name << "." << k.name << " missing from\n" << printed;
    }
  }
  const auto again = ScenarioScriptLua::load_string(printed, "printed.lua");
  auto body = [](const std::string& text) {  // without the lines that name the file
    std::istringstream in(text);
    std::string out;
    for (std::string line; std::getline(in, line);) {
      if (line.find(" as loaded: ") == std::string::npos && line.find("are the file's own") == std::string::npos) out += line + "\n";
    }
    return out;
  };
  EXPECT_EQ(body(print_scenario(again->spec())), body(printed)) << file;
}

TEST(ScenarioKeys, PrintShowsEveryKeyAndLoadsBackToTheSameScenario) {
  for (const char* file : {"scripts/default.lua", "scripts/paper/hover_two_targets.lua", "scripts/paper/compare_ibvs.lua",
                           "scripts/paper/hover_one_target.lua", "scripts/faults/imu_spikes.lua", "scripts/paper/push_lateral.lua",
                           "scripts/faults/ball_bounce.lua"}) {
    expect_print_round_trips(file);
  }
}

TEST(ScenarioKeys, PrintGivesValuesUnitsAndMeanings) {
  const auto script = ScenarioScriptLua::load_string(
      "scenario{ name = \"p\" }\ncamera{ rate_hz = 30, tilt_deg = 30 }\ncontroller{ task = \"hover\" }\n", "p.lua");
  const std::string printed = print_scenario(script->spec());
  EXPECT_NE(printed.find("camera{\n"), std::string::npos) << printed;
  EXPECT_NE(printed.find("  rate_hz = 30,"), std::string::npos) << printed;
  EXPECT_NE(printed.find("-- Hz: frames per second"), std::string::npos) << printed;
  EXPECT_NE(printed.find("  tilt_deg = 30,"), std::string::npos) << printed;
  EXPECT_NE(printed.find("  horizon = 12,"), std::string::npos) << "the hover task's controller\n" << printed;
  EXPECT_NE(printed.find("  width = 848,"), std::string::npos) << "defaults filled in\n" << printed;
  EXPECT_NE(printed.find("  -- description: not set"), std::string::npos) << printed;
}

// Each expect{} clause as the loader read it, every default filled in, with its unit: what the
// verdict of the file will check, without reading the file.
TEST(ScenarioKeys, PrintShowsEachExpectClauseWithItsDefaultsAndUnits) {
  const std::string by_default = print_scenario(ScenarioScriptLua::load_file(kSource + "scripts/default.lua")->spec());
  const std::string expected_default =
      "expect{ would_hit = \"ball\" }                  -- the throw of that name would have hit a drone that stayed put (a real threat)\n"
      "expect{ no_collision = true }                 -- no contact with any ball or target\n"
      "expect{ min_altitude = 0.3 }                  -- m: the drone stays this high above the ground all run\n";
  EXPECT_NE(by_default.find("-- expect{}: the verdict, each clause as loaded (defaults filled in)\n" + expected_default), std::string::npos)
      << by_default;

  const std::string push = print_scenario(ScenarioScriptLua::load_file(kSource + "scripts/paper/push_lateral.lua")->spec());
  for (const char* line : {"expect{ no_collision = true }", "expect{ min_altitude = 0.3 }", "expect{ recovered = {\n",
                           "  position_error = 0.15,", "  -- m: the errors stay below these for good",
                           "  orientation_error = 0.05,", "  -- rad: ", "  within = 8.6,", "  -- s: ... at most this long after the end of the event",
                           "  after_event = \"push\",", "\n} }\n"}) {
    EXPECT_NE(push.find(line), std::string::npos) << line << " missing from\n" << push;
  }

  // The defaults a clause leaves out: the window from time zero, the last event, no orientation bound.
  const std::string windows = print_scenario(
      ScenarioScriptLua::load_string("scenario{ name = \"w\" }\nexpect{ position_error = 0.2 }\n"
                                     "expect{ recovered = {position_error = 0.1, within = 2} }\n",
                                     "w.lua")
          ->spec());
  for (const char* line : {"expect{ position_error = {\n  below = 0.2,", "  -- m: the true position error stays below this",
                           "  after = 0,", "  -- after_event: not set", "-- measured from time zero",
                           "  -- orientation_error: not set", "-- the last event"}) {
    EXPECT_NE(windows.find(line), std::string::npos) << line << " missing from\n" << windows;
  }
  EXPECT_EQ(windows.find("no_collision"), std::string::npos) << "a script checks only its own clauses\n" << windows;

  const std::string none = print_scenario(ScenarioScriptLua::load_string("scenario{ name = \"n\" }\n", "n.lua")->spec());
  EXPECT_NE(none.find("-- none: the run checks nothing"), std::string::npos) << none;
  EXPECT_NE(print_scenario(ScenarioSpec{}).find("expect{ no_collision = true }"), std::string::npos)
      << "the built-in default's own expectations";
}

TEST(ScenarioKeys, TheHoverOffsetIsSaidInWords) {
  EXPECT_EQ(describe_hover_offset(Eigen::Vector3d(-0.5, 0, 0)), "it hovers 0.5 m forward (towards the targets) of where it took the goal");
  EXPECT_EQ(describe_hover_offset(Eigen::Vector3d(0.3, 0.2, 0.1)),
            "it hovers 0.3 m back (away from the targets), 0.2 m left, 0.1 m up of where it took the goal");
  EXPECT_EQ(describe_hover_offset(Eigen::Vector3d::Zero()), "it hovers where it took the goal (no offset)");
  const auto script = ScenarioScriptLua::load_file(kSource + "scripts/paper/hover_two_targets.lua");
  const std::string printed = print_scenario(script->spec());
  EXPECT_NE(printed.find("p is target i as seen from the drone"), std::string::npos) << printed;
  EXPECT_NE(printed.find("it hovers 0.5 m forward (towards the targets)"), std::string::npos) << printed;
  EXPECT_NE(printed.find("target i is 2.51 m away; it is held at 2.02 m"), std::string::npos) << printed;
  EXPECT_NE(std::string(scenario_declaration("hover").keys.front().meaning).find("p is target i as seen from the drone"), std::string::npos);
}

TEST(ScenarioKeys, TheReadmeTableHasARowPerKeyWithTheDefaultSpecsValue) {
  const std::string table = scenario_keys_markdown();
  std::size_t keys = 0;
  for (const ScenarioDeclaration& d : scenario_declarations()) keys += d.keys.size();
  EXPECT_EQ(static_cast<std::size_t>(std::count(table.begin(), table.end(), '\n')), keys + 2);
  EXPECT_NE(table.find("| `camera{}` | `width` | `848` | px |"), std::string::npos) << table;
  EXPECT_NE(table.find("|  | `rate_hz` | `60` | Hz | frames per second |"), std::string::npos) << table;
  EXPECT_NE(table.find("|  | `horizon` | avoid `20`, hover `12` |"), std::string::npos) << "the MPC keys are per task\n" << table;
  EXPECT_NE(table.find("| `hover{}` | `offset` | `{-0.5, 0, 0}` | m |"), std::string::npos) << table;
}

TEST(ScenarioKeys, NumbersReadBackExactly) {
  for (const double v : {0.1, 1.0 / 3.0, 34.906585039886591, 235.3596, 1e-9, -0.25, 0.0}) {
    EXPECT_EQ(std::strtod(lua_number(v).c_str(), nullptr), v) << lua_number(v);
  }
  EXPECT_EQ(lua_number(0.1), "0.1");
  EXPECT_EQ(lua_number(40.0), "40");
}

}  // namespace
}  // namespace rvs::engine
