// The key table read out two ways: a loaded scenario as Lua with every value, unit and meaning
// (`rvs check --print`), and the README's table of keys, defaults and units
// (`rvs check --schema-markdown`). Both go through scenario_declarations(), the table the loader
// checks keys against.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "engine/scenario/scenario_keys.hpp"

namespace rvs::engine {
namespace {

// One line of a printed block: Lua code and the comment after it.
struct Line {
  std::string code, comment;
};

std::string without_backticks(std::string text) {
  text.erase(std::remove(text.begin(), text.end(), '`'), text.end());
  return text;
}

std::string key_comment(const ScenarioKey& k) {
  const std::string meaning = without_backticks(k.meaning);
  return *k.unit ? std::string(k.unit) + ": " + meaning : meaning;
}

// The lines of one declaration's keys; a key whose value is not in force becomes a comment. A key
// that names a nested declaration ("ibvs" of "controller.ibvs") prints that table inside.
std::vector<Line> key_lines(const ScenarioDeclaration& d, const ScenarioSpec& spec, const std::string& indent) {
  std::vector<Line> lines;
  for (const ScenarioKey& k : d.keys) {
    const std::string nested = std::string(d.name) + "." + k.name;
    const auto& all = scenario_declarations();
    const auto inner = std::find_if(all.begin(), all.end(), [&](const ScenarioDeclaration& x) { return nested == x.name; });
    if (inner != all.end()) {
      lines.push_back({indent + k.name + " = {", key_comment(k)});
      for (const Line& l : key_lines(*inner, spec, indent + "  ")) lines.push_back(l);
      lines.push_back({indent + "},", ""});
      continue;
    }
    const std::optional<std::string> value = k.value(spec, 0);
    if (value) {
      lines.push_back({indent + k.name + " = " + *value + ",", key_comment(k)});
    } else {
      lines.push_back({indent + "-- " + k.name + ": not set", key_comment(k)});
    }
  }
  return lines;
}

// The block's lines with their comments aligned in one column (long code pushes only its own).
void append_block(std::string* out, const std::string& open, const std::vector<Line>& lines, const std::string& close) {
  std::size_t width = 0;
  for (const Line& l : lines) width = std::max(width, std::min<std::size_t>(l.code.size(), 44));
  *out += open + "\n";
  for (const Line& l : lines) {
    std::string text = l.code;
    if (!l.comment.empty()) text += std::string(width > text.size() ? width - text.size() : 0, ' ') + "  -- " + l.comment;
    *out += text + "\n";
  }
  *out += close + "\n";
}

std::string target_name(std::size_t i) {
  return i == 0 ? "target i" : i == 1 ? "target j" : "target " + std::to_string(i + 1);
}

void append_targets(std::string* out, const ScenarioSpec& spec) {
  const ScenarioDeclaration& d = scenario_declaration("targets");
  for (const ScenarioKey& k : d.keys) *out += "-- " + std::string(k.name) + " (" + k.unit + "): " + without_backticks(k.meaning) + "\n";
  std::vector<Line> lines;
  for (std::size_t i = 0; i < spec.targets.size(); ++i) {
    std::string entry;
    for (const ScenarioKey& k : d.keys) entry += (entry.empty() ? "" : ", ") + std::string(k.name) + " = " + *k.value(spec, i);
    lines.push_back({"  {" + entry + "},", target_name(i)});
  }
  append_block(out, "targets{", lines, "}");
}

// Target i as the drone sees it from its start pose (m, body FRD): p0 is measured later, when
// the goal is taken, but from about here.
Eigen::Vector3d target_i_from_start(const ScenarioSpec& spec) {
  const double yaw = spec.drone_yaw_deg * M_PI / 180.0;
  const Eigen::Vector3d world = spec.targets.front().world_p - spec.drone_world_p;
  return {std::cos(yaw) * world.x() + std::sin(yaw) * world.y(), -std::sin(yaw) * world.x() + std::cos(yaw) * world.y(), world.z()};
}

std::string metres(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g m", v);
  return text;
}

// hover{ offset } in words under the block: where the drone goes, and the distance it then keeps.
void append_hover_words(std::string* out, const ScenarioSpec& spec) {
  if (spec.has_world_goal) {
    *out += "-- the goal is a world position: the drone hovers at " + lua_number(spec.goal_world_p.x()) + ", " +
            lua_number(spec.goal_world_p.y()) + ", " + lua_number(spec.goal_world_p.z()) + " (m, NED); offset is not used\n";
    return;
  }
  const Eigen::Vector3d& offset = spec.onboard.hover_offset;
  *out += "-- offset in words: " + describe_hover_offset(offset) + "\n";
  *out += "--   (p is target i as seen from the drone: to see it at p0 + offset, the drone moves by -offset).\n";
  if (spec.targets.empty()) return;
  const Eigen::Vector3d p0 = target_i_from_start(spec);
  *out += "-- From the start pose target i is " + metres(p0.norm()) + " away; it is held at " + metres((p0 + offset).norm()) + ".\n";
}

// One row of the README's table: the declaration (on its first key only), key, default, unit, meaning.
std::string escape_cell(std::string text) {
  for (std::size_t i = 0; (i = text.find('|', i)) != std::string::npos; i += 2) text.insert(i, "\\");
  return text;
}

std::string code(const std::optional<std::string>& value) { return value ? "`" + *value + "`" : "none"; }

std::string default_cell(const ScenarioKey& k) {
  if (k.default_text) return k.default_text;
  const ScenarioSpec avoid;  // the default task is avoid
  const std::optional<std::string> a = k.value(avoid, 0);
  if (!k.per_task) return code(a);
  ScenarioSpec hover;
  hover.onboard.task = Task::kHoverTwoTargets;
  const std::optional<std::string> h = k.value(hover, 0);
  return a == h ? code(a) : "avoid " + code(a) + ", hover " + code(h);
}

}  // namespace

std::string describe_hover_offset(const Eigen::Vector3d& offset) {
  const Eigen::Vector3d move = -offset;  // body FRD: x forward, y right, z down
  const char* words[3][2] = {{"forward (towards the targets)", "back (away from the targets)"}, {"right", "left"}, {"down", "up"}};
  std::string text;
  for (int axis = 0; axis < 3; ++axis) {
    if (move[axis] == 0.0) continue;
    text += (text.empty() ? "" : ", ") + lua_number(std::abs(move[axis])) + " m " + words[axis][move[axis] > 0.0 ? 0 : 1];
  }
  return text.empty() ? "it hovers where it took the goal (no offset)" : "it hovers " + text + " of where it took the goal";
}

std::string print_scenario(const ScenarioSpec& spec) {
  std::string out = "-- " + spec.source + " as loaded: every key with its value (defaults filled in), unit and meaning.\n";
  for (const ScenarioDeclaration& d : scenario_declarations()) {
    if (std::string(d.name).find('.') != std::string::npos) continue;  // printed inside its parent
    out += "\n";
    if (std::string(d.name) == "targets") {
      append_targets(&out, spec);
      continue;
    }
    append_block(&out, std::string(d.name) + "{", key_lines(d, spec, "  "), "}");
    if (std::string(d.name) == "hover") append_hover_words(&out, spec);
  }
  out += "\n-- expect{} (" + std::to_string(spec.expect.clauses.size()) + " clause" + (spec.expect.clauses.size() == 1 ? "" : "s") +
         ") and the events (at, every, when) are the file's own: see " + spec.source + ".\n";
  return out;
}

std::string scenario_keys_markdown() {
  std::string out = "| declaration | key | default | unit | meaning |\n|---|---|---|---|---|\n";
  for (const ScenarioDeclaration& d : scenario_declarations()) {
    bool first = true;
    for (const ScenarioKey& k : d.keys) {
      const std::string declaration = first ? "`" + std::string(d.written) + "`" : "";
      out += "| " + escape_cell(declaration) + " | `" + k.name + "` | " + escape_cell(default_cell(k)) + " | " + escape_cell(k.unit) +
             " | " + escape_cell(k.meaning) + " |\n";
      first = false;
    }
  }
  return out;
}

}  // namespace rvs::engine
