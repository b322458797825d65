// First-order motor lag, discretised exactly so the step response does not depend on dt.
#include "engine/vehicle/motor_model.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace rvs::engine {

MotorModel::MotorModel(const MotorParams& params, double initial_thrust) : params_(params) {
  assert(params_.time_constant > 0.0 && params_.max_thrust > 0.0);
  reset(initial_thrust);
}

double MotorModel::step(double commanded_thrust, double dt) {
  const double target = std::clamp(commanded_thrust, 0.0, params_.max_thrust);
  // Exact solution of T' = (T_cmd − T)/τ over dt for a held command: after n steps of dt with
  // n·dt = τ the thrust has covered exactly 1 − 1/e of a step.
  const double alpha = -std::expm1(-dt / params_.time_constant);
  thrust_ = std::clamp(thrust_ + alpha * (target - thrust_), 0.0, params_.max_thrust);
  return thrust_;
}

void MotorModel::reset(double thrust) { thrust_ = std::clamp(thrust, 0.0, params_.max_thrust); }

}  // namespace rvs::engine
