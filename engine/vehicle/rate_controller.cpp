// Body-rate PID. Gains act on angular acceleration and are mapped through J, so one set of gains
// fits any inertia; ω × Jω cancels the gyroscopic coupling Bullet integrates.
#include "engine/vehicle/rate_controller.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace rvs::engine {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

RateController::RateController(const RateGains& gains, const Eigen::Matrix3d& inertia)
    : gains_(gains), inertia_(inertia) {
  assert(gains_.derivative_cutoff_hz > 0.0);
}

void RateController::reset() {
  integral_term_.setZero();
  previous_rate_.setZero();
  rate_derivative_.setZero();
  has_previous_ = false;
}

Eigen::Vector3d RateController::update(const Eigen::Vector3d& body_rate_setpoint,
                                       const Eigen::Vector3d& body_rate_measured, double dt,
                                       const std::array<bool, 3>& axis_saturated) {
  assert(dt > 0.0);
  const Eigen::Vector3d error = body_rate_setpoint - body_rate_measured;

  // Derivative on the measurement: a setpoint step gives no kick. The first sample has no history.
  if (has_previous_) {
    const Eigen::Vector3d raw = (body_rate_measured - previous_rate_) / dt;
    const double rc = 1.0 / (2.0 * kPi * gains_.derivative_cutoff_hz);
    rate_derivative_ += (dt / (dt + rc)) * (raw - rate_derivative_);
  }
  previous_rate_ = body_rate_measured;
  has_previous_ = true;

  for (int a = 0; a < 3; ++a) {
    const double increment = gains_.ki[a] * error[a] * dt;
    // Conditional integration: while the mixer cannot deliver this axis, only unwind.
    const double next = std::clamp(integral_term_[a] + increment, -gains_.integral_limit[a],
                                   gains_.integral_limit[a]);
    if (axis_saturated[a] && std::abs(next) > std::abs(integral_term_[a])) continue;
    integral_term_[a] = next;
  }

  const Eigen::Vector3d angular_acceleration = gains_.kp.cwiseProduct(error) + integral_term_ -
                                               gains_.kd.cwiseProduct(rate_derivative_);
  return inertia_ * angular_acceleration +
         body_rate_measured.cross(inertia_ * body_rate_measured);
}

}  // namespace rvs::engine
