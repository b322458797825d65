// Throw aiming: the drag-free low arc in closed form, then a few shooting corrections that move the
// aim point against the miss of a drag-affected flight.
#include "engine/sim/ballistics.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace rvs::engine {
namespace {

// |d/T - g T/2| = s  ⇔  (|g|²/4) T⁴ - (d·g + s²) T² + |d|² = 0; the low arc is the smaller root.
bool drag_free_velocity(const Eigen::Vector3d& d, double speed, const Eigen::Vector3d& g, Eigen::Vector3d* v) {
  const double a = 0.25 * g.squaredNorm(), b = -(d.dot(g) + speed * speed), c = d.squaredNorm();
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return false;
  const double T2 = (-b - std::sqrt(disc)) / (2.0 * a);
  if (!(T2 > 0.0)) return false;
  const double T = std::sqrt(T2);
  *v = d / T - 0.5 * g * T;
  return true;
}

// Closest approach of a simulated flight (1 ms steps, semi-implicit like the physics) to `to`.
Eigen::Vector3d miss(const Eigen::Vector3d& from, const Eigen::Vector3d& v0, const Eigen::Vector3d& to,
                     const BallFlight& ball) {
  const double dt = 1e-3;
  const double k = ball.air_drag ? 0.5 * ball.air_density * ball.drag_coefficient * M_PI * ball.radius *
                                       ball.radius / ball.mass
                                 : 0.0;
  Eigen::Vector3d p = from, v = v0, best = from - to;
  for (int i = 0; i < 20000; ++i) {
    v += dt * (ball.gravity - k * v.norm() * v);
    p += dt * v;
    const Eigen::Vector3d e = p - to;
    if (e.squaredNorm() < best.squaredNorm()) best = e;
    else if (e.dot(v) > 0.0) break;  // moving away
  }
  return best;
}

}  // namespace

Eigen::Vector3d aim_throw(const Eigen::Vector3d& world_from, const Eigen::Vector3d& world_to, double speed,
                          const BallFlight& ball) {
  const Eigen::Vector3d d = world_to - world_from;
  Eigen::Vector3d v;
  if (!(speed > 0.0) || !drag_free_velocity(d, speed, ball.gravity, &v)) {
    // Minimum speed of a drag-free throw over this displacement: s² = |g|(|d| - d·ĝ).
    const double g = ball.gravity.norm();
    const double vmin = std::sqrt(g * (d.norm() - d.dot(ball.gravity) / g));
    std::ostringstream msg;
    msg << "throw at " << speed << " m/s cannot reach a target " << d.norm() << " m away; need at least "
        << vmin << " m/s";
    throw std::invalid_argument(msg.str());
  }
  Eigen::Vector3d aim = world_to;
  for (int it = 0; it < 8; ++it) {
    const Eigen::Vector3d e = miss(world_from, v, world_to, ball);
    if (e.norm() < 1e-3) break;
    aim -= e;
    if (!drag_free_velocity(aim - world_from, speed, ball.gravity, &v)) break;
  }
  return v;
}

}  // namespace rvs::engine
