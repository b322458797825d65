// The flight controller's body-rate loop (a Pixhawk's rate controller at 1 kHz): PID on the body
// rate with derivative on the measurement, anti-windup, and the rigid-body feed-forward ω × Jω.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

#include "engine/vehicle/quadrotor_params.hpp"

namespace rvs::engine {

class RateController {
 public:
  /// inertia: kg·m² about the CoM in B.
  RateController(const RateGains& gains, const Eigen::Matrix3d& inertia);

  /// Clears the integrator and the derivative's memory.
  void reset();

  /// Body torque demand (N·m, B) for a rate setpoint and a measured rate (rad/s, B) after dt (s).
  /// axis_saturated: the mixer's flags from the previous step; a saturated axis stops integrating
  /// in the direction that would wind it up further.
  Eigen::Vector3d update(const Eigen::Vector3d& body_rate_setpoint,
                         const Eigen::Vector3d& body_rate_measured, double dt,
                         const std::array<bool, 3>& axis_saturated = {false, false, false});

  /// Integral term Ki ∫e (rad/s², B), for telemetry and tests.
  const Eigen::Vector3d& integral_term() const { return integral_term_; }
  /// Filtered measured angular acceleration (rad/s², B).
  const Eigen::Vector3d& rate_derivative() const { return rate_derivative_; }

 private:
  RateGains gains_;
  Eigen::Matrix3d inertia_;
  Eigen::Vector3d integral_term_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d previous_rate_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d rate_derivative_ = Eigen::Vector3d::Zero();
  bool has_previous_ = false;
};

}  // namespace rvs::engine
