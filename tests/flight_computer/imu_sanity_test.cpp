// Onboard IMU sanity: each kind of bad sample is caught and replaced, a real step is
// accepted, and the replacement follows the commands across a long gap.
#include "flight_computer/imu_sanity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "support/allocation_counter.hpp"
#include "support/random_samples.hpp"

namespace rvs {
namespace {

// A hovering IMU at 400 Hz: a small rate, -g, and a few LSB of noise (fixed seed).
struct Stream {
  testing::Samples noise{11};
  double t = 0.0;
  ImuSample next() {
    t += 0.0025;
    ImuSample s;
    s.t = t;
    s.gyro = Eigen::Vector3d(0.05, -0.02, 0.01) + 0.005 * noise.normal_vector<3>();
    s.accel = Eigen::Vector3d(0.0, 0.0, -9.81) + 0.05 * noise.normal_vector<3>();
    return s;
  }
};

struct Checked {
  ImuVerdict verdict;
  ImuSample out;
  double scale;
};

Checked check(ImuSanity* sanity, const ImuSample& raw, const RateThrustCommand& cmd = {}) {
  Checked c;
  c.verdict = sanity->check(raw, cmd, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), &c.out, &c.scale);
  return c;
}

TEST(ImuSanity, GoodSamplesPassUnchanged) {
  ImuSanity sanity;
  Stream s;
  for (int k = 0; k < 2000; ++k) {
    const ImuSample raw = s.next();
    const Checked c = check(&sanity, raw);
    ASSERT_EQ(c.verdict, ImuVerdict::kGood) << k;
    EXPECT_EQ(c.out.gyro, raw.gyro);
    EXPECT_EQ(c.out.accel, raw.accel);
    EXPECT_EQ(c.scale, 1.0);
  }
  EXPECT_EQ(sanity.counts().total(), 0);
}

TEST(ImuSanity, NonFiniteAndSpikeSamplesAreReplacedAndSaturatedOnesDistrusted) {
  ImuSanitySettings settings;
  settings.accel_range = 10.0;  // a ±1 g sensor at hover: close to its stops
  ImuSanity sanity(settings);
  Stream s;
  ImuSample good;
  for (int k = 0; k < 10; ++k) check(&sanity, good = s.next());

  ImuSample nan = s.next();
  nan.gyro.y() = std::numeric_limits<double>::quiet_NaN();
  Checked c = check(&sanity, nan);
  EXPECT_EQ(c.verdict, ImuVerdict::kNonFinite);
  EXPECT_EQ(c.out.gyro, good.gyro);
  EXPECT_EQ(c.out.t, nan.t);
  EXPECT_EQ(c.scale, sanity.settings().hold_noise_scale);

  ImuSample clipped = s.next();
  clipped.accel.z() = -sanity.settings().accel_range;  // at the full scale: the truth is beyond it
  c = check(&sanity, clipped);
  EXPECT_EQ(c.verdict, ImuVerdict::kSaturated);
  EXPECT_EQ(c.out.accel, clipped.accel) << "kept: its sign and lower bound are the best guess";
  EXPECT_EQ(c.scale, sanity.settings().noise_scale);

  ImuSample spike = s.next();
  spike.gyro += Eigen::Vector3d(0.0, 20.0, 0.0);  // one sample, gone in the next
  c = check(&sanity, spike);
  EXPECT_EQ(c.verdict, ImuVerdict::kSpike);
  EXPECT_EQ(c.out.gyro, good.gyro);
  EXPECT_EQ(check(&sanity, s.next()).verdict, ImuVerdict::kGood);

  EXPECT_EQ(sanity.counts().non_finite, 1);
  EXPECT_EQ(sanity.counts().saturated, 1);
  EXPECT_EQ(sanity.counts().spikes, 1);
  EXPECT_EQ(sanity.counts().replaced_by_command, 0);
}

TEST(ImuSanity, ASpikeThatClipsIsASpike) {
  ImuSanity sanity;
  Stream s;
  ImuSample good;
  for (int k = 0; k < 10; ++k) check(&sanity, good = s.next());
  ImuSample spike = s.next();
  spike.gyro.x() = sanity.settings().gyro_range;  // from 0.05 rad/s to the stops in one sample
  const Checked c = check(&sanity, spike);
  EXPECT_EQ(c.verdict, ImuVerdict::kSpike);
  EXPECT_EQ(c.out.gyro, good.gyro);
  EXPECT_EQ(check(&sanity, s.next()).verdict, ImuVerdict::kGood);
  // The same level twice is real (a tumble beyond the range): kept, as saturated.
  ImuSample a = s.next(), b = s.next();
  a.gyro.x() = b.gyro.x() = sanity.settings().gyro_range;
  EXPECT_EQ(check(&sanity, a).verdict, ImuVerdict::kSpike);
  const Checked second = check(&sanity, b);
  EXPECT_EQ(second.verdict, ImuVerdict::kSaturated);
  EXPECT_EQ(second.out.gyro, b.gyro);
}

TEST(ImuSanity, AStepThatStaysIsTheTruthAndAcceptedOnTheNextSample) {
  // A 20 rad/s yaw impulse (a stab, a ball hit): one sample is held back, then the new level is good.
  ImuSanity sanity;
  Stream s;
  for (int k = 0; k < 10; ++k) check(&sanity, s.next());
  const Eigen::Vector3d step(0.0, 0.0, 20.0);
  ImuSample a = s.next(), b = s.next(), c = s.next();
  a.gyro += step;
  b.gyro += step;
  c.gyro += step;
  EXPECT_EQ(check(&sanity, a).verdict, ImuVerdict::kSpike);
  const Checked second = check(&sanity, b);
  EXPECT_EQ(second.verdict, ImuVerdict::kGood);
  EXPECT_EQ(second.out.gyro, b.gyro);
  EXPECT_EQ(check(&sanity, c).verdict, ImuVerdict::kGood);
}

TEST(ImuSanity, AFrozenDriverIsCaughtAndALongGapFollowsTheCommands) {
  ImuSanitySettings settings;
  ImuSanity sanity(settings);
  Stream s;
  ImuSample last;
  for (int k = 0; k < 10; ++k) check(&sanity, last = s.next());
  RateThrustCommand cmd;
  cmd.body_rate = Eigen::Vector3d(0.3, -0.2, 0.1);
  cmd.thrust_acc = 10.5;
  const Eigen::Vector3d bg(0.01, 0.02, 0.03), ba(0.1, 0.0, -0.1);
  int frozen = 0, by_command = 0;
  for (int k = 0; k < 40; ++k) {  // 0.1 s of the same values, advancing timestamps
    ImuSample stuck = last;
    stuck.t = s.next().t;
    ImuSample out;
    double scale = 0.0;
    const ImuVerdict v = sanity.check(stuck, cmd, bg, ba, &out, &scale);
    // `last` was the first of the identical samples: stuck sample k is identical sample k + 2.
    if (k + 2 < settings.frozen_after) {
      EXPECT_EQ(v, ImuVerdict::kGood) << "too few repeats to tell, k = " << k;
      continue;
    }
    EXPECT_EQ(v, ImuVerdict::kFrozen) << k;
    ++frozen;
    if (sanity.bad_run() > settings.hold_samples) {
      ++by_command;
      EXPECT_TRUE(out.gyro.isApprox(cmd.body_rate + bg));
      EXPECT_TRUE(out.accel.isApprox(Eigen::Vector3d(0, 0, -10.5) + ba));
    } else {
      EXPECT_EQ(out.gyro, last.gyro);
    }
  }
  EXPECT_EQ(sanity.counts().frozen, frozen);
  EXPECT_EQ(frozen, 40 - (settings.frozen_after - 2));
  EXPECT_EQ(sanity.counts().replaced_by_command, by_command);
  EXPECT_GT(by_command, 20);
  // The driver comes back: live samples are good at once.
  EXPECT_EQ(check(&sanity, s.next()).verdict, ImuVerdict::kGood);
  EXPECT_EQ(sanity.bad_run(), 0);
}

TEST(ImuSanity, AllocatesNothing) {
  ImuSanity sanity;
  Stream s;
  ImuSample raw = s.next();
  check(&sanity, raw);
  testing::AllocationScope allocations;
  for (int k = 0; k < 1000; ++k) {
    raw = s.next();
    if (k % 100 == 7) raw.gyro.x() = 1e9;
    check(&sanity, raw);
  }
  EXPECT_EQ(allocations.allocations(), 0u);
}

}  // namespace
}  // namespace rvs
