// The ball's predicted miss: how close the straight-line relative motion from one predicted state
// passes the drone, as a residual for the iMPC's terminal stage. The paper's obstacle cost (23)
// weighs the distance now; a ball headed straight at the drone then pulls equally in every
// direction across its path, and the cheapest way to raise ‖p_obs‖ over a short horizon is to back
// away along it, which only delays the hit. The miss looks past the horizon, to where the ball
// will pass.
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
};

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
  const Vec3 closest = p_obs + t * w;
  const double m = closest.norm();
  if (!(m < d_miss)) return miss;
  Vec3 away;
  if (m > 1e-6) {
    away = closest / m;
  } else {
    const Vec3 up = -g.normalized();
    away = (up - up.dot(w) / ww * w).normalized();
  }
  miss.active = true;
  miss.residual = d_miss - m;
  miss.time_to_closest = t;
  miss.dr_dp_obs = -away;
  miss.dr_dv_obs = -t * away;
  miss.dr_dv = t * away;
  return miss;
}

}  // namespace rvs
