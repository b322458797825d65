// One motor and propeller as the plant sees it: thrust follows the command with a first-order lag
// and is clamped to what the motor can give.
#pragma once

#include "engine/vehicle/quadrotor_params.hpp"

namespace rvs::engine {

class MotorModel {
 public:
  explicit MotorModel(const MotorParams& params = MotorParams{}, double initial_thrust = 0.0);

  /// Advances by dt (s) toward the commanded thrust (N); returns the new thrust (N).
  double step(double commanded_thrust, double dt);
  /// Sets the thrust (N) directly, e.g. a drone that starts already hovering.
  void reset(double thrust);

  double thrust() const { return thrust_; }  ///< N
  const MotorParams& params() const { return params_; }

 private:
  MotorParams params_;
  double thrust_ = 0.0;
};

}  // namespace rvs::engine
