// The ball's predicted miss: how close the ball's path from one predicted state passes the drone,
// as a residual for the iMPC's stage at the horizon's end or where the ball crosses
// (ImpcSettings::miss_at). The paper's obstacle cost (23)
// weighs the distance now; a ball headed straight at the drone then pulls equally in every
// direction across its path, and the cheapest way to raise ‖p_obs‖ over a short horizon is to back
// away along it, which only delays the hit. The miss looks past the horizon, to where the ball
// will pass: on a straight line (predicted_miss), or on its ballistic arc (ballistic_miss), which
// for a slow throw or a lob falls tens of centimetres below the line within a few tenths of a
// second.
#pragma once

#include <cmath>

#include "interface/eigen_types.hpp"

namespace rvs {

struct PredictedMiss {
  bool active = false;
  double residual = 0.0;        ///< r = d_miss − m (m), positive when active
  double time_to_closest = 0.0; ///< s
  Vec3 dr_dp_obs = Vec3::Zero();  ///< ∂r/∂p_obs, ∂r/∂v_obs and ∂r/∂v (body frame)
  Vec3 dr_dv_obs = Vec3::Zero();
  Vec3 dr_dv = Vec3::Zero();
  Vec3 dr_dg = Vec3::Zero();      ///< ∂r/∂g in ambient coordinates (ballistic_miss; zero on a line)
};

namespace detail {

/// The miss at a closest approach (the ball at `closest`, moving along `travel`, at time t), shared
/// by both paths: the residual, and ∂r/∂p_obs, ∂r/∂v_obs along ĉ. Through the centre ĉ is undefined
/// and the miss opens upwards, across the direction of travel. Null when m ≥ d_miss.
inline PredictedMiss miss_at_closest(const Vec3& closest, const Vec3& travel, const Vec3& g, double t, double d_miss) {
  PredictedMiss miss;
  const double m = closest.norm();
  if (!(m < d_miss)) return miss;
  Vec3 away;
  if (m > 1e-6) {
    away = closest / m;
  } else {
    const Vec3 up = -g.normalized();
    away = (up - up.dot(travel) / travel.squaredNorm() * travel).normalized();
  }
  miss.active = true;
  miss.residual = d_miss - m;
  miss.time_to_closest = t;
  miss.dr_dp_obs = -away;
  miss.dr_dv_obs = -t * away;
  return miss;
}

}  // namespace detail

/// The ball at p_obs moving at v_obs, the drone at v, all in the body frame; g the gravity
/// direction in the body (for a head-on ball, with no side to prefer, the miss opens upwards).
/// Closest approach of p_obs + t (v_obs − v) at t* = −p·w / w·w; the miss m = ‖p + t* w‖. Active
/// while the approach is ahead (0 < t* ≤ max_time) and m < d_miss. At t* the derivative of m with
/// respect to t vanishes, so ∂m/∂p = ĉ and ∂m/∂w = t* ĉ, ĉ the unit vector to the closest point.
inline PredictedMiss predicted_miss(const Vec3& p_obs, const Vec3& v_obs, const Vec3& v, const Vec3& g, double d_miss,
                                    double max_time) {
  PredictedMiss miss;
  const Vec3 w = v_obs - v;
  const double ww = w.squaredNorm();
  if (!(ww > 1e-6)) return miss;
  const double t = -p_obs.dot(w) / ww;
  if (!(t > 0.0 && t <= max_time)) return miss;
  miss = detail::miss_at_closest(p_obs + t * w, w, g, t, d_miss);
  if (miss.active) miss.dr_dv = -miss.dr_dv_obs;
  return miss;
}

/// The ball at p_obs moving at v_obs under gravity g, the drone at rest, all in the body frame:
/// closest approach of c(t) = p_obs + t v_obs + ½ t² g at the first t* in (0, max_time] where
/// d‖c‖²/dt = 2 cᵀ c' turns from negative to positive (c' = v_obs + t g), the miss m = ‖c(t*)‖.
/// Active while the ball closes in now (p_obsᵀ v_obs < 0), that approach ends within max_time and
/// m < d_miss. At t* ∂m/∂t vanishes, so ∂m/∂p = ĉ, ∂m/∂v_obs = t* ĉ and ∂m/∂g = ½ t*² ĉ: with g's
/// term a rotation of the body, which turns p_obs, v_obs and g together, leaves m unchanged.
inline PredictedMiss ballistic_miss(const Vec3& p_obs, const Vec3& v_obs, const Vec3& g, double d_miss,
                                    double max_time) {
  PredictedMiss miss;
  auto slope = [&](double t) {  // ½ d‖c‖²/dt
    return (p_obs + t * v_obs + 0.5 * t * t * g).dot(v_obs + t * g);
  };
  if (!(slope(0.0) < 0.0)) return miss;
  // The first sign change on a grid fine enough that no approach fits between two points, then
  // bisection: a fixed number of steps, so the result depends on nothing but the inputs.
  constexpr int kGrid = 64;
  constexpr int kBisections = 40;
  double before = 0.0, after = -1.0;
  for (int i = 1; i <= kGrid; ++i) {
    const double t = max_time * i / kGrid;
    if (slope(t) >= 0.0) {
      after = t;
      break;
    }
    before = t;
  }
  if (!(after > 0.0)) return miss;
  for (int i = 0; i < kBisections; ++i) {
    const double mid = 0.5 * (before + after);
    (slope(mid) < 0.0 ? before : after) = mid;
  }
  const double t = 0.5 * (before + after);
  miss = detail::miss_at_closest(p_obs + t * v_obs + 0.5 * t * t * g, v_obs + t * g, g, t, d_miss);
  if (miss.active) miss.dr_dg = -0.5 * t * t * -miss.dr_dp_obs;  // −½ t² ĉ
  return miss;
}

}  // namespace rvs
