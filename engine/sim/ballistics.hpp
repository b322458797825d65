// Aiming a throw: the velocity that carries a ball from a launch point to a target point with a
// given speed under gravity and quadratic air drag (the low arc).
#pragma once

#include <Eigen/Core>
#include <string>

#include "engine/world/physics_world.hpp"

namespace rvs::engine {

struct BallFlight {
  double radius = 0.0335, mass = 0.057;
  bool air_drag = true;
  double drag_coefficient = 0.55, air_density = 1.225;
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, 9.81);
};

/// The flight properties of a ball the physics world will spawn.
inline BallFlight flight_of(const BallSpec& ball) {
  BallFlight f;
  f.radius = ball.radius;
  f.mass = ball.mass;
  f.air_drag = ball.air_drag;
  f.drag_coefficient = ball.drag_coefficient;
  f.air_density = ball.air_density;
  return f;
}

/// The launch velocity (m/s, W) with |v| = speed whose drag-affected flight passes through
/// `world_to` (within 1 mm). Throws std::invalid_argument when the speed cannot reach the target
/// (the message says the minimum speed).
Eigen::Vector3d aim_throw(const Eigen::Vector3d& world_from, const Eigen::Vector3d& world_to, double speed,
                          const BallFlight& ball);

}  // namespace rvs::engine
