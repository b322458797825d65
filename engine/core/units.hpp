// Unit conversions the scenario language needs (it speaks degrees where a person would).
#pragma once

#include <cmath>

namespace rvs::engine {

inline constexpr double kRadPerDeg = M_PI / 180.0;
inline constexpr double deg_to_rad(double deg) { return deg * kRadPerDeg; }

}  // namespace rvs::engine
