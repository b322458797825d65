// The keys of the scenario declarations, in one table: the loader accepts exactly these keys (and
// suggests the closest for a misspelt one), `rvs check --print` shows a loaded scenario through
// them, and the README's table of keys, defaults and units is generated from them
// (`rvs check --schema-markdown`), so that the three cannot drift apart.
//
// What the table does not hold: the ranges and the checks of each value, which stay in the
// parsers (declarations.cpp). The unit a parser names in its messages is the table's; a test
// holds the two together (scenario_script_test).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "engine/sim/scenario_spec.hpp"

namespace rvs::engine {

/// A key's value in a spec as Lua text ("12", "{-0.5, 0, 0}", "\"avoid\""), or nothing when the
/// key is not in force (hover{ goal } without a goal). `item` is the entry of a list declaration
/// (the targets); other keys ignore it.
using ScenarioKeyValue = std::optional<std::string> (*)(const ScenarioSpec& spec, std::size_t item);

struct ScenarioKey {
  const char* name;
  const char* unit;     ///< as the loader's messages write it ("m", "m/s^2"); empty: none
  const char* meaning;  ///< what it does, in a sentence or two (Markdown: `code`)
  ScenarioKeyValue value;
  /// The README's default when the default spec's value would mislead (a key that must be given).
  const char* default_text = nullptr;
  /// One of the MPC's keys, which set the chosen task's controller (hover and avoid differ).
  bool per_task = false;
};

struct ScenarioDeclaration {
  const char* name;     ///< "camera"; a nested table is "controller.ibvs"; "targets" is a list
  const char* written;  ///< how a script writes it: "camera{}", "controller{ ibvs = {…} }"
  std::vector<ScenarioKey> keys;
};

/// Every declaration the loader reads, in the order `--print` and the README show them.
const std::vector<ScenarioDeclaration>& scenario_declarations();
/// The declaration of that name (as ScenarioDeclaration::name); throws std::logic_error for another.
const ScenarioDeclaration& scenario_declaration(const std::string& name);
/// Its key names, in order: what Fields accepts for that declaration.
const std::vector<std::string>& scenario_key_names(const std::string& declaration);
/// The parts of a weights table, controller{ Q = { p = …, v = …, g = …, r = … } } (also P_N).
const std::vector<std::string>& task_weight_parts();

/// The scenario as loaded, one declaration per block with every key's value, unit and meaning:
/// a Lua file that loads to the same declarations (`rvs check --print`).
std::string print_scenario(const ScenarioSpec& spec);
/// The README's table of declarations, keys, defaults and units (`rvs check --schema-markdown`).
std::string scenario_keys_markdown();
/// Where hover{ offset } puts the drone, in words ("0.5 m forward (towards the targets)").
std::string describe_hover_offset(const Eigen::Vector3d& offset);

/// The shortest decimal text that reads back as exactly v (Lua reads it with strtod).
std::string lua_number(double v);

}  // namespace rvs::engine
