// Where the drone is to hover (paper Sec. IV-E): recorded from the first settled estimate, or taught.
#pragma once

#include <cmath>

#include "control/impc.hpp"
#include "interface/onboard_settings.hpp"

namespace rvs {

/// Sec. IV-E: record p0, r0 (and g0) and set p_h = p0 + hover_offset, r_h by (21); or, with a
/// taught goal view, p_h = target i there and r0 towards target j, level.
template <class L>
HoverGoal<L> hover_goal(const ManifoldState<L>& x, const FlightComputerSettings& settings) {
  const double g = settings.ekf.gravity;
  if (settings.goal_view_count > 0) {
    const Vec3 r0 = settings.goal_view_count > 1 ? Vec3((settings.goal_view[1] - settings.goal_view[0]).normalized())
                                                 : Vec3::UnitY();
    // (21) with the heading θ that the view has: r_h = (s sin θ, s cos θ, c).
    return make_hover_goal<L>(settings.goal_view[0], Vec3(0.0, 0.0, g), r0, g, std::atan2(r0.x(), r0.y()));
  }
  const Vec3 r0 = L::has(Part::kR) ? Vec3(x[Part::kR]) : Vec3::UnitY();
  return make_hover_goal<L>(Vec3(x[Part::kP] + settings.hover_offset), x[Part::kG], r0, g);
}

}  // namespace rvs
