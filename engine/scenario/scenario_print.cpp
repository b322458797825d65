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

// ---- expect{} ------------------------------------------------------------------------------------

std::string lua_string(const std::string& text) { return "\"" + text + "\""; }

// after_event as the loader read it: a name, a number, or nothing (a comment saying what then).
Line event_line(const ExpectClause& c, const std::string& indent, const char* unset) {
  const char* meaning = "the event it is measured from, by name or number (a push ends when its force stops)";
  if (!c.after_event_name.empty()) return {indent + "after_event = " + lua_string(c.after_event_name) + ",", meaning};
  if (c.after_event > 0) return {indent + "after_event = " + std::to_string(c.after_event) + ",", meaning};
  return {indent + "-- after_event: not set", std::string(unset)};
}

// A bound that is not checked (< 0) is printed as a comment, as a key not in force is above.
Line bound_line(const char* key, double bound, const std::string& indent, const std::string& comment) {
  if (bound < 0.0) return {indent + "-- " + key + ": not set", "not checked"};
  return {indent + key + " = " + lua_number(bound) + ",", comment};
}

// expect{ key = value }: the clauses that are one value.
void append_expect_value(std::string* out, const std::string& key, const std::string& value, const std::string& comment) {
  const std::string code = "expect{ " + key + " = " + value + " }";
  *out += code + std::string(code.size() < 44 ? 44 - code.size() : 0, ' ') + "  -- " + comment + "\n";
}

// expect{ key = {below = …, after = …, after_event = …} }: a bound over a window of the run.
void append_expect_window(std::string* out, const ExpectClause& c, const char* key, const char* unit, const char* what) {
  append_block(out, std::string("expect{ ") + key + " = {",
               {{"  below = " + lua_number(c.limit) + ",", std::string(unit) + ": " + what + " stays below this"},
                {"  after = " + lua_number(c.after) + ",", "s: from this long after the event (or time zero) on; never before the goal is set"},
                event_line(c, "  ", "measured from time zero")},
               "} }");
}

void append_expect_clause(std::string* out, const ExpectClause& c) {
  using Kind = ExpectClause::Kind;
  switch (c.kind) {
    case Kind::kNoCollision: append_expect_value(out, "no_collision", "true", "no contact with any ball or target"); break;
    case Kind::kMinClearance:
      append_expect_value(out, "min_clearance", lua_number(c.limit), "m: the closest approach, hull to a ball's or target's surface, at least this");
      break;
    case Kind::kMinAltitude:
      append_expect_value(out, "min_altitude", lua_number(c.limit), "m: the drone stays this high above the ground all run");
      break;
    case Kind::kMaxSolveTime:
      append_expect_value(out, "max_solve_ms", lua_number(c.limit), "ms: the slowest iMPC solve (CPU time of the onboard thread)");
      break;
    case Kind::kPositionError: append_expect_window(out, c, "position_error", "m", "the true position error"); break;
    case Kind::kOrientationError:
      append_expect_window(out, c, "orientation_error", "rad", "the true direction error ||r [-] r_h||");
      break;
    case Kind::kMaxEstimateError:
      append_expect_window(out, c, "max_estimate_error", "m", "the estimate's error ||p^ - p|| against the truth");
      break;
    case Kind::kMaxSpeed: append_expect_window(out, c, "max_speed", "m/s", "the speed ||v|| (from the goal on)"); break;
    case Kind::kMaxDrift:
      append_expect_window(out, c, "max_drift", "m", "the horizontal distance from the window's first position");
      break;
    case Kind::kRecovered:
      append_block(out, "expect{ recovered = {",
                   {bound_line("position_error", c.position_bound, "  ", "m: the errors stay below these for good ..."),
                    bound_line("orientation_error", c.orientation_bound, "  ", "rad: ... (direction error ||r [-] r_h||)"),
                    {"  within = " + lua_number(c.limit) + ",", "s: ... at most this long after the end of the event"},
                    event_line(c, "  ", "the last event")},
                   "} }");
      break;
    case Kind::kReached:
      append_block(out, "expect{ reached = {",
                   {bound_line("position_error", c.position_bound, "  ", "m: the position error first falls below this ..."),
                    {"  within = " + lua_number(c.limit) + ",", "s: ... at most this long after the goal is set (or the event)"},
                    event_line(c, "  ", "the goal being set (control starts)")},
                   "} }");
      break;
    case Kind::kWouldHit:
      if (c.after_event_name.empty()) {
        append_expect_value(out, "would_hit", "true", "every throw would have hit a drone that stayed put (a real threat)");
      } else {
        append_expect_value(out, "would_hit", lua_string(c.after_event_name),
                            "the throw of that name would have hit a drone that stayed put (a real threat)");
      }
      break;
    case Kind::kCommandsBounded:
      append_expect_value(out, "commands_bounded", "true", "every command finite and inside the task's [u_min, u_max]");
      break;
    case Kind::kMaxFilterResets:
      append_expect_value(out, "max_filter_resets", lua_number(c.limit), "filter re-initialisations at most this many");
      break;
    case Kind::kMinFilterResets:
      append_expect_value(out, "min_filter_resets", lua_number(c.limit), "filter re-initialisations at least this many (the fault was detected)");
      break;
    case Kind::kMinCollisions:
      append_expect_value(out, "min_collisions", lua_number(c.limit), "contacts at least this many (a ball that must hit did hit)");
      break;
    case Kind::kMinImuRejected:
      append_expect_value(out, "min_imu_rejected", lua_number(c.limit), "IMU samples the flight computer distrusted, at least this many");
      break;
  }
}

// The verdict as loaded: the built-in expectations a spec without a script keeps, then each
// expect{} clause in the file's order, one per expect{} (a file may group several in one call).
void append_expectations(std::string* out, const ScenarioSpec& spec) {
  const ExpectationSpec& ex = spec.expect;
  *out += "\n-- expect{}: the verdict, each clause as loaded (defaults filled in)\n";
  ExpectClause builtin;
  if (ex.no_collision) append_expect_clause(out, builtin);
  if (ex.min_altitude >= 0.0) {
    builtin.kind = ExpectClause::Kind::kMinAltitude;
    builtin.limit = ex.min_altitude;
    append_expect_clause(out, builtin);
  }
  if (ex.min_clearance >= 0.0) {
    builtin.kind = ExpectClause::Kind::kMinClearance;
    builtin.limit = ex.min_clearance;
    append_expect_clause(out, builtin);
  }
  for (const ExpectClause& c : ex.clauses) append_expect_clause(out, c);
  if (ex.clauses.empty() && !ex.no_collision && ex.min_altitude < 0.0 && ex.min_clearance < 0.0) {
    *out += "-- none: the run checks nothing (add one, e.g. expect{ no_collision = true })\n";
  }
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
  append_expectations(&out, spec);
  out += "\n-- The events (at, every, when) are the file's own: see " + spec.source + ".\n";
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
