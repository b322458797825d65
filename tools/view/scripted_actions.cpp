// `rvs view --actions` (see scripted_actions.hpp).
#include "scripted_actions.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace rvs::view {
namespace {

void key_direction(const std::string& key, int* body_x, int* body_y) {
  if (key == "w" || key == "up") *body_x = 1;
  else if (key == "s" || key == "down") *body_x = -1;
  else if (key == "d" || key == "right") *body_y = 1;
  else if (key == "a" || key == "left") *body_y = -1;
  else throw std::invalid_argument("key \"" + key + "\": expected w, a, s, d, up, down, left or right");
}

}  // namespace

std::vector<DriverAction> load_driver(const std::string& path) {
  std::vector<DriverAction> out;
  if (path.empty()) return out;
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("--actions " + path + ": cannot read the file");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_array()) throw std::invalid_argument("--actions " + path + ": expected a JSON list of actions");
  for (std::size_t i = 0; i < j.size(); ++i) {
    const auto& a = j[i];
    const std::string where = "--actions " + path + ": action " + std::to_string(i + 1) + ": ";
    if (!a.is_object() || !a.contains("t") || !a["t"].is_number() || a["t"].get<double>() < 0.0) {
      throw std::invalid_argument(where + "needs \"t\": the simulated time (s, >= 0)");
    }
    DriverAction d;
    d.tick = std::llround(a["t"].get<double>() * 1000.0);
    if (a.contains("click")) {
      const auto& c = a["click"];
      if (!c.is_array() || c.size() != 2 || !c[0].is_number() || !c[1].is_number() || c[0] < 0 || c[0] > 1 || c[1] < 0 ||
          c[1] > 1) {
        throw std::invalid_argument(where + "\"click\" must be [x, y], fractions (0 … 1) of the 3D view");
      }
      d.click = true;
      d.x = c[0].get<double>();
      d.y = c[1].get<double>();
      if (a.contains("speed")) {
        if (!a["speed"].is_number() || !(a["speed"].get<double>() > 0.0)) throw std::invalid_argument(where + "\"speed\" must be positive (m/s)");
        d.speed = a["speed"].get<double>();
      }
    } else if (a.contains("key")) {
      if (!a["key"].is_string()) throw std::invalid_argument(where + "\"key\" must be a string such as \"right\"");
      try {
        key_direction(a["key"].get<std::string>(), &d.body_x, &d.body_y);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(where + e.what());
      }
      const double hold = a.contains("hold") && a["hold"].is_number() ? a["hold"].get<double>() : 0.0;
      if (!(hold > 0.0)) throw std::invalid_argument(where + "\"hold\" must be how long the key is held (s, > 0)");
      d.hold_ticks = std::llround(hold * 1000.0);
    } else {
      throw std::invalid_argument(where + "expected \"click\": [x, y] or \"key\": \"…\" with \"hold\"");
    }
    out.push_back(d);
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.tick < b.tick; });
  return out;
}

}  // namespace rvs::view
