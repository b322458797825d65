// Which line of the file a key was written on: a mistake in `scenario{ … duration = -1 … }` is
// reported at the line of `duration`, found by plain text search (never the user's text as a pattern).
#include "engine/scenario/scenario_dsl.hpp"

namespace rvs::engine {

namespace {

bool is_name_char(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_'; }
bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// Whether the line assigns `key`: the key as a whole word, then spaces and one '=' (not '==').
// A plain search: the key is the user's text and must not be read as a pattern.
bool assigns_key(const std::string& line, const std::string& key) {
  for (std::size_t at = line.find(key); at != std::string::npos; at = line.find(key, at + 1)) {
    if (at > 0 && is_name_char(line[at - 1])) continue;
    std::size_t i = at + key.size();
    while (i < line.size() && is_space(line[i])) ++i;
    if (i < line.size() && line[i] == '=' && (i + 1 == line.size() || line[i + 1] != '=')) return true;
  }
  return false;
}

// Whether the line starts a new top-level statement: a (dotted) name, then '{' or '('.
bool starts_statement(const std::string& line) {
  if (line.empty() || !is_name_char(line[0]) || (line[0] >= '0' && line[0] <= '9')) return false;
  std::size_t i = 1;
  while (i < line.size() && (is_name_char(line[i]) || line[i] == '.')) ++i;
  while (i < line.size() && is_space(line[i])) ++i;
  return i < line.size() && (line[i] == '{' || line[i] == '(');
}

}  // namespace

// In a declaration spread over several lines the call's line is its first; the key's own line is
// more useful. It is the one line, up to the next top-level statement, that assigns the key;
// with none or several (the same key in two targets) the call's line stays.
std::string ScenarioScriptLua::Impl::key_where(const std::string& call_where, const std::string& key) const {
  const auto colon = call_where.rfind(':');
  if (key.empty() || colon == std::string::npos || call_where.substr(0, colon) != chunk) return call_where;
  const int call_line = std::atoi(call_where.c_str() + colon + 1);
  const std::string bare = key.substr(0, key.find('['));  // position[2] → position
  if (bare.empty()) return call_where;
  int found = 0, matches = 0;
  for (int line = call_line; line >= 1 && line <= static_cast<int>(source_lines.size()) && line < call_line + 200; ++line) {
    const std::string& text = source_lines[line - 1];
    if (line > call_line && starts_statement(text)) break;
    if (assigns_key(text, bare)) {
      found = line;
      ++matches;
    }
  }
  return matches == 1 ? chunk + ":" + std::to_string(found) : call_where;
}

}  // namespace rvs::engine
