// `rvs view --actions FILE`: the operator's clicks and held keys as a JSON list, so that a session
// can be driven without a person at the window (the README's example, the window's tests). A click
// is given in fractions of the 3D view and thrown from the chase pose of its tick, so it throws the
// same at any frame rate.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rvs::view {

struct DriverAction {
  std::int64_t tick = 0;
  bool click = false;        // else a key held
  double x = 0.5, y = 0.5;   // click: fractions of the 3D view
  double speed = -1.0;       // click: the throw speed (m/s); < 0: the slider's
  int body_x = 0, body_y = 0;  // key: the push direction (forward, right)
  std::int64_t hold_ticks = 0;
};

/// The actions of a JSON file ([{"t": 3.0, "click": [0.5, 0.47]}, {"t": 4, "key": "right", "hold":
/// 0.5}, ...]) in time order; none for an empty path. Throws std::invalid_argument naming the
/// action and what would be right.
std::vector<DriverAction> load_driver(const std::string& path);

}  // namespace rvs::view
