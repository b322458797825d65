// The flight computer under faults, fed directly through its interface: a drone at rest
// in front of two targets, a 400 Hz IMU and 40 Hz target measurements, commands at 50 Hz. Faults
// are injected into what it is fed; every command must stay finite and inside the bounds.
#include "flight_computer/flight_computer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "support/random_samples.hpp"

namespace rvs {
namespace {

struct Feed {
  FlightComputerSettings settings;
  testing::Samples noise{31};
  Vec3 target_offset = Vec3::Zero();  // added to what the camera measures (m, B)
  bool nan_imu = false;
  int commands = 0, bad_commands = 0;

  Feed() { settings.task = Task::kHoverTwoTargets; }

  TargetMeasurements frame(double t) {
    TargetMeasurements z;
    z.t_capture = t;
    z.count = 2;
    const Vec3 body_p[2] = {Vec3(2.5, -0.25, 0.0), Vec3(2.5, 0.25, 0.0)};
    for (int i = 0; i < 2; ++i) {
      const Vec3 p = body_p[i] + target_offset + noise.normal_vector<3>(0.005);
      z.observations[i].id = i;
      z.observations[i].camera_p = settings.body_R_camera.transpose() * (p - settings.body_p_camera);
    }
    return z;
  }

  // Runs [t0, t1) at 1 kHz ticks: IMU every 2.5 ms, a frame every 25 ms, a command every 20 ms.
  void run(FlightComputer* fc, double t0, double t1) {
    for (long tick = std::lround(t0 * 1000.0); tick < std::lround(t1 * 1000.0); ++tick) {
      const double t = tick * 1e-3;
      if (tick % 5 == 0 || tick % 5 == 2) {  // 400 Hz on a 1 kHz clock: 2 and 3 ms apart
        ImuSample s;
        s.t = t;
        s.gyro = noise.normal_vector<3>(0.005);
        s.accel = Vec3(0.0, 0.0, -9.81) + noise.normal_vector<3>(0.05);
        if (nan_imu) s.gyro.y() = std::numeric_limits<double>::quiet_NaN();
        fc->on_imu(s);
      }
      if (tick % 25 == 0) fc->on_measurements(frame(t));
      if (tick % 20 == 0) check(fc->compute_command(t));
    }
  }

  void check(const RateThrustCommand& c) {
    ++commands;
    const ImpcSettings& m = settings.hover_mpc;
    const Vec4 u(c.body_rate.x(), c.body_rate.y(), c.body_rate.z(), c.thrust_acc);
    bad_commands += !u.allFinite() || (u.array() < m.u_min.array()).any() || (u.array() > m.u_max.array()).any();
  }
};

TEST(FlightComputerFaults, AFilterThatLostTheTargetsIsDetectedAndReinitialised) {
  Feed feed;
  FlightComputer fc(feed.settings);
  feed.run(&fc, 0.0, 2.0);
  ASSERT_TRUE(fc.status().initialised);
  EXPECT_EQ(fc.status().faults.mode, OnboardMode::kNominal);
  EXPECT_EQ(fc.status().faults.filter_resets, 0);
  // The picture jumps 0.6 m sideways and stays (what the filter sees after an undetected fault
  // moved its estimate): the gate rejects every frame until the monitor calls it diverged.
  feed.target_offset = Vec3(0.0, 0.6, 0.0);
  feed.run(&fc, 2.0, 2.45);
  EXPECT_EQ(fc.status().faults.filter_resets, 0) << "fewer than max_gate_rejections frames yet";
  feed.run(&fc, 2.45, 2.6);
  const OnboardFaultStatus& f = fc.status().faults;
  ASSERT_EQ(f.filter_resets, 1);
  EXPECT_EQ(f.last_reset_reason, FilterFault::kGateRejections);
  // 20 rejected frames from 2.0 s: the 20th is captured at 2.475 s.
  EXPECT_NEAR(f.last_reset_t, 2.0 + 0.025 * (feed.settings.filter_health.max_gate_rejections - 1), 0.003);
  feed.run(&fc, 2.6, 4.0);
  EXPECT_EQ(fc.status().faults.filter_resets, 1) << "the new filter agrees with the measurements";
  EXPECT_EQ(fc.status().faults.mode, OnboardMode::kNominal);
  EXPECT_TRUE(fc.status().initialised);
  EXPECT_LT((Vec3(fc.status().estimate[Part::kP]) - Vec3(2.5, 0.35, 0.0)).norm(), 0.03);
  EXPECT_EQ(feed.bad_commands, 0) << "of " << feed.commands;
}

TEST(FlightComputerFaults, ANonFiniteImuStreamIsBridgedWithFiniteCommands) {
  Feed feed;
  FlightComputer fc(feed.settings);
  feed.run(&fc, 0.0, 2.0);
  feed.nan_imu = true;
  feed.run(&fc, 2.0, 2.5);
  EXPECT_EQ(fc.status().faults.mode, OnboardMode::kDegradedImu);
  EXPECT_EQ(fc.status().faults.imu_rejected.non_finite, 200);  // 0.5 s at 400 Hz
  EXPECT_GT(fc.status().faults.imu_rejected.replaced_by_command, 150);
  feed.nan_imu = false;
  feed.run(&fc, 2.5, 3.5);
  EXPECT_EQ(fc.status().faults.mode, OnboardMode::kNominal);
  EXPECT_EQ(fc.status().faults.filter_resets, 0);
  EXPECT_LT((Vec3(fc.status().estimate[Part::kP]) - Vec3(2.5, -0.25, 0.0)).norm(), 0.03);
  EXPECT_EQ(feed.bad_commands, 0) << "of " << feed.commands;
}

TEST(FlightComputerFaults, LosingEveryFrameIsPredictionOnly) {
  Feed feed;
  FlightComputer fc(feed.settings);
  feed.run(&fc, 0.0, 2.0);
  // Frames stop (a dropout): only IMU samples and commands.
  for (long tick = 2000; tick < 2500; ++tick) {
    const double t = tick * 1e-3;
    if (tick % 5 == 0 || tick % 5 == 2) {
      ImuSample s;
      s.t = t;
      s.accel = Vec3(0.0, 0.0, -9.81);
      s.gyro = feed.noise.normal_vector<3>(0.005);
      fc.on_imu(s);
    }
    if (tick % 20 == 0) feed.check(fc.compute_command(t));
  }
  EXPECT_EQ(fc.status().faults.mode, OnboardMode::kPredictionOnly);
  EXPECT_EQ(fc.status().faults.filter_resets, 0);
  EXPECT_EQ(feed.bad_commands, 0);
}

}  // namespace
}  // namespace rvs
