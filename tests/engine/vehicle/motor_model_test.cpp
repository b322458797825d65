// Motor lag and saturation.
#include "engine/vehicle/motor_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace rvs::engine {
namespace {

TEST(MotorModel, ReachesSixtyThreePercentOfAStepAfterOneTimeConstant) {
  MotorParams params;
  MotorModel motor(params, 1.0);
  const double dt = 1e-3;
  const int n_tau = static_cast<int>(std::lround(params.time_constant / dt));
  for (int n = 0; n < n_tau; ++n) motor.step(5.0, dt);
  const double fraction = (motor.thrust() - 1.0) / (5.0 - 1.0);
  EXPECT_NEAR(fraction, 1.0 - std::exp(-1.0), 1e-12);
  for (int n = 0; n < 20 * n_tau; ++n) motor.step(5.0, dt);
  EXPECT_NEAR(motor.thrust(), 5.0, 1e-6);
}

TEST(MotorModel, ResponseDoesNotDependOnTheStep) {
  MotorModel fine, coarse;
  for (int n = 0; n < 40; ++n) fine.step(3.0, 0.25e-3);
  for (int n = 0; n < 10; ++n) coarse.step(3.0, 1e-3);
  EXPECT_NEAR(fine.thrust(), coarse.thrust(), 1e-12);
}

TEST(MotorModel, ThrustStaysWithinZeroAndMax) {
  MotorParams params;
  MotorModel motor(params);
  for (int n = 0; n < 1000; ++n) motor.step(100.0, 1e-3);
  EXPECT_NEAR(motor.thrust(), params.max_thrust, 1e-9);
  for (int n = 0; n < 1000; ++n) {
    motor.step(-100.0, 1e-3);
    ASSERT_GE(motor.thrust(), 0.0);
  }
  EXPECT_LT(motor.thrust(), 1e-10);
  motor.reset(-1.0);
  EXPECT_EQ(motor.thrust(), 0.0);
}

}  // namespace
}  // namespace rvs::engine
