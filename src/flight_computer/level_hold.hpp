// What the stack flies while its filter cannot: the drone levelled on the gravity direction in the
// body, integrated from the gyro from the filter's last estimate. A quadrotor's accelerometer
// measures its thrust, not gravity, so once the filter is declared diverged nothing else onboard
// knows which way is down: zero rates hold whatever tilt a dodge left, hover thrust at that tilt
// sends the drone sideways and down, and a filter started again from the accelerometer believes
// it is level. The same direction is the new filter's gravity prior (IteratedEkf::set_gravity_prior).
#pragma once

#include <algorithm>
#include <cmath>

#include "interface/eigen_types.hpp"
#include "manifold/so3.hpp"

namespace rvs {

class LevelHold {
 public:
  /// The filter's gravity estimate (body, m/s²) at time t, taken while it flies the drone.
  void follow(const Vec3& g_body, double t) {
    if (!g_body.allFinite() || g_body.norm() < 1e-6) return;
    down_ = g_body.normalized();
    t_ = t;
    valid_ = true;
  }

  /// One gyro sample (bias removed). A world direction seen from the body turns against the body's
  /// rotation: ĝ(t + dt) = Exp(−ω dt) ĝ(t).
  void propagate(double t, const Vec3& gyro) {
    if (!valid_ || !gyro.allFinite() || !std::isfinite(t)) return;
    const double dt = t - t_;
    if (dt > 0.0 && dt < kMaxStep) down_ = (so3::Exp(-gyro * dt) * down_).normalized();
    if (dt > 0.0) t_ = t;
  }

  /// Down is no longer known: a gyro sample was replaced (frozen, saturated, a spike), so what
  /// would be integrated is the command, not the motion. Until the next follow().
  void lose() { valid_ = false; }
  /// True once the filter has flown and no replaced gyro sample came since its last estimate;
  /// before the first (power-up) the drone is level and at rest.
  bool valid() const { return valid_; }
  /// The gravity direction in the body (unit).
  const Vec3& down() const { return down_; }

  /// Rates that turn the body level, ω = k (e3 × ĝ) (for a small tilt δ = ĝ − e3, dĝ/dt = −k δ),
  /// no yaw, and the thrust whose vertical part holds the height, g / cos(tilt) up to 60°; all
  /// within the task's bounds.
  Vec4 command(const Vec4& u_min, const Vec4& u_max, double gravity) const {
    Vec3 axis = Vec3::UnitZ().cross(down_);
    if (axis.norm() < 1e-6 && down_.z() < 0.0) axis = Vec3::UnitX();  // upside down: roll over
    const Vec3 rate = kLevelGain * axis;
    const double cos_tilt = std::max(down_.z(), 0.5);
    const Vec4 u(rate.x(), rate.y(), 0.0, gravity / cos_tilt);
    return u.cwiseMax(u_min).cwiseMin(u_max);
  }

 private:
  static constexpr double kLevelGain = 4.0;  // 1/s: a 45° tilt levels at about 3 rad/s
  static constexpr double kMaxStep = 0.1;     // s: a longer gap between samples is not integrated
  Vec3 down_ = Vec3::UnitZ();
  double t_ = 0.0;
  bool valid_ = false;
};

}  // namespace rvs
