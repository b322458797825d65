// The level hold: the gravity direction integrated from the gyro, and the command that levels the
// drone on it while the filter cannot fly; the filter's gravity prior for a start in flight.
#include "flight_computer/level_hold.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "estimation/iterated_ekf.hpp"

namespace rvs {
namespace {

TEST(LevelHold, IntegratesTheGyroIntoTheGravityDirection) {
  LevelHold level;
  level.propagate(0.0, Vec3(1.0, 0.0, 0.0));
  EXPECT_FALSE(level.valid()) << "before the filter has flown there is nothing to integrate from";
  level.follow(Vec3(0.0, 0.0, 9.81), 0.0);
  ASSERT_TRUE(level.valid());
  // Rolling right at 1 rad/s for 0.5 s: seen from the body, down turns left about x by 0.5 rad.
  for (int k = 1; k <= 500; ++k) level.propagate(k * 0.001, Vec3(1.0, 0.0, 0.0));
  EXPECT_NEAR(level.down().y(), std::sin(0.5), 1e-9);
  EXPECT_NEAR(level.down().z(), std::cos(0.5), 1e-9);
  // A gap longer than the IMU could leave is not integrated (it would be a guess).
  level.propagate(10.0, Vec3(1.0, 0.0, 0.0));
  EXPECT_NEAR(level.down().y(), std::sin(0.5), 1e-9);
}

TEST(LevelHold, AReplacedGyroSampleLosesDownUntilTheFilterFliesAgain) {
  // The flight computer calls lose() for a sample its sanity check replaced: integrating the
  // commanded rates would turn down with the commands, not with the drone (faults/frozen_roll.lua).
  LevelHold level;
  level.follow(Vec3(0.0, 0.0, 9.81), 0.0);
  level.lose();
  EXPECT_FALSE(level.valid());
  level.propagate(0.001, Vec3(1.0, 0.0, 0.0));
  EXPECT_FALSE(level.valid()) << "a real sample after the replaced ones does not bring down back";
  level.follow(9.81 * Vec3(0.0, std::sin(0.2), std::cos(0.2)), 0.002);
  ASSERT_TRUE(level.valid());
  EXPECT_NEAR(level.down().y(), std::sin(0.2), 1e-12);
}

TEST(LevelHold, ItsCommandLevelsATiltedDroneAndHoldsTheHeight) {
  LevelHold level;
  const double tilt = 0.8;  // rad, about the tilt a hard dodge leaves
  level.follow(9.81 * Vec3(0.3, std::sin(tilt), std::cos(tilt)).normalized(), 0.0);
  const Vec4 u_min(-3.5, -3.5, -1.75, 2.0), u_max(3.5, 3.5, 1.75, 22.0);
  const Vec4 first = level.command(u_min, u_max, 9.81);
  EXPECT_EQ(first[2], 0.0) << "no yaw";
  EXPECT_GT(first[3], 9.81 * 1.3) << "the vertical part of the thrust holds the height";
  double t = 0.0;
  for (int k = 0; k < 1000; ++k) {  // 1 s with the rates flown exactly
    const Vec4 u = level.command(u_min, u_max, 9.81);
    ASSERT_TRUE((u.array() >= u_min.array()).all() && (u.array() <= u_max.array()).all());
    t += 0.001;
    level.propagate(t, u.head<3>());
  }
  EXPECT_GT(level.down().z(), std::cos(0.02)) << "level within 1 s";
  EXPECT_NEAR(level.command(u_min, u_max, 9.81)[3], 9.81, 0.01);
}

TEST(IteratedEkf, StartsFromTheGravityPriorRatherThanTheAccelerometer) {
  IteratedEkf<HoverTwoTargetsLayout> ekf;
  const Vec3 down = Vec3(0.0, std::sin(0.7), std::cos(0.7));
  ImuSample imu;
  imu.t = 0.0;
  imu.accel = Vec3(0.0, 0.0, -9.81);  // the thrust, along the body axis at any tilt
  ekf.add_imu(imu);
  ekf.set_gravity_prior(down);
  TaskMeasurement z;
  z.t_capture = 0.0;
  z.has_target = true;
  z.body_p = Vec3(2.0, 0.0, 0.0);
  z.has_direction = true;
  z.body_r = Vec3(0.0, 1.0, 0.0);
  ASSERT_EQ(ekf.add_measurement(z), EkfStatus::kOk);
  EXPECT_NEAR((ekf.state()[Part::kG] - 9.81 * down).norm(), 0.0, 1e-9);

  ekf.reset();  // the prior is used once: a later start is from the accelerometer again
  ASSERT_EQ(ekf.add_measurement(z), EkfStatus::kOk);
  EXPECT_NEAR((ekf.state()[Part::kG] - Vec3(0.0, 0.0, 9.81)).norm(), 0.0, 1e-9);
}

}  // namespace
}  // namespace rvs
