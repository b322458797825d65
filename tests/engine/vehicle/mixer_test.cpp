// Mixer: exact when unsaturated, never negative, and the saturation priorities.
#include "engine/vehicle/mixer.hpp"

#include <gtest/gtest.h>

#include "engine/core/random.hpp"

namespace rvs::engine {
namespace {

TEST(Mixer, ReproducesCollectiveAndTorquesWhenUnsaturated) {
  const QuadrotorParams params;
  const Mixer mixer(params);
  Random rng(11);
  for (int k = 0; k < 1000; ++k) {
    const double F = rng.uniform(6.0, 14.0);
    const Eigen::Vector3d tau(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), rng.uniform(-0.02, 0.02));
    const MixerOutput out = mixer.mix(F, tau);
    ASSERT_EQ(out.roll_pitch_scale, 1.0);
    ASSERT_EQ(out.yaw_scale, 1.0);
    ASSERT_FALSE(out.collective_clipped);
    ASSERT_NEAR(out.collective, F, 1e-12);
    ASSERT_LT((out.torque - tau).norm(), 1e-12);
    const Eigen::Vector4d w = mixer.wrench(out.thrust);
    ASSERT_NEAR(w[0], F, 1e-12);
  }
}

TEST(Mixer, HoverSplitsEvenly) {
  const QuadrotorParams params;
  const MixerOutput out = Mixer(params).mix(params.mass * 9.81, Eigen::Vector3d::Zero());
  for (double t : out.thrust) EXPECT_NEAR(t, params.mass * 9.81 / 4.0, 1e-12);
}

TEST(Mixer, RollTorqueUsesTheLeftMotors) {
  // +roll (right side down) needs more thrust on the left (y < 0): motors 1 (RL) and 2 (FL).
  const QuadrotorParams params;
  const MixerOutput out = Mixer(params).mix(8.0, Eigen::Vector3d(0.05, 0.0, 0.0));
  EXPECT_GT(out.thrust[1], out.thrust[0]);
  EXPECT_GT(out.thrust[2], out.thrust[3]);
  // +yaw: the counter-clockwise props (0, 1) speed up.
  const MixerOutput yaw = Mixer(params).mix(8.0, Eigen::Vector3d(0.0, 0.0, 0.02));
  EXPECT_GT(yaw.thrust[0], yaw.thrust[2]);
  EXPECT_GT(yaw.thrust[1], yaw.thrust[3]);
}

TEST(Mixer, NeverNegativeNorAboveMax) {
  const QuadrotorParams params;
  const Mixer mixer(params);
  Random rng(12);
  for (int k = 0; k < 20000; ++k) {
    const double F = rng.uniform(-5.0, 40.0);
    const Eigen::Vector3d tau(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-1, 1));
    const MixerOutput out = mixer.mix(F, tau);
    for (double t : out.thrust) {
      ASSERT_GE(t, 0.0);
      ASSERT_LE(t, params.motor.max_thrust);
    }
  }
}

TEST(Mixer, SaturatedYawGivesWayToRollPitchAndCollective) {
  const QuadrotorParams params;
  const Mixer mixer(params);
  const double F = params.mass * 9.81;
  const Eigen::Vector3d tau(0.08, -0.05, 1.0);  // far more yaw than the rotors can give
  const MixerOutput out = mixer.mix(F, tau);
  EXPECT_EQ(out.roll_pitch_scale, 1.0);
  EXPECT_NEAR(out.collective, F, 1e-9);
  EXPECT_NEAR(out.torque.x(), tau.x(), 1e-9);
  EXPECT_NEAR(out.torque.y(), tau.y(), 1e-9);
  EXPECT_GT(out.torque.z(), 0.0);  // as much yaw as fits, in the right direction
  EXPECT_LT(out.yaw_scale, 1.0);
  EXPECT_TRUE(out.axis_saturated[2]);
  EXPECT_FALSE(out.axis_saturated[0]);
}

TEST(Mixer, RollPitchBeforeCollective) {
  const QuadrotorParams params;
  const Mixer mixer(params);
  // Near full throttle a large roll demand fits only if the collective comes down.
  const double F = 4.0 * params.motor.max_thrust * 0.95;
  const MixerOutput out = mixer.mix(F, Eigen::Vector3d(0.3, 0.0, 0.0));
  EXPECT_EQ(out.roll_pitch_scale, 1.0);
  EXPECT_NEAR(out.torque.x(), 0.3, 1e-9);
  EXPECT_TRUE(out.collective_clipped);
  EXPECT_LT(out.collective, F);
  // At zero collective roll still gets thrust to work with, not negative motors.
  const MixerOutput idle = mixer.mix(0.0, Eigen::Vector3d(0.1, 0.0, 0.0));
  EXPECT_NEAR(idle.torque.x(), 0.1, 1e-9);
  for (double t : idle.thrust) EXPECT_GE(t, 0.0);
  // A demand beyond any collective is scaled, keeping its direction.
  const MixerOutput huge = mixer.mix(12.0, Eigen::Vector3d(3.0, 3.0, 0.0));
  EXPECT_LT(huge.roll_pitch_scale, 1.0);
  EXPECT_NEAR(huge.torque.x(), huge.torque.y(), 1e-9);
}

}  // namespace
}  // namespace rvs::engine
