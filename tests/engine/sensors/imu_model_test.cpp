// IMU model: specific force from the real Bullet world (at rest, free fall), noise densities and
// bias random walks against their Kalibr definitions, saturation and seeding.
#include "engine/sensors/imu_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "engine/vehicle/airframe_hull.hpp"
#include "engine/vehicle/quadrotor_params.hpp"
#include "engine/world/physics_world.hpp"

namespace rvs::engine {
namespace {

constexpr double kG = 9.81;

ImuTruth truth_of(const PhysicsWorld& world) {
  const QuadrotorState s = world.quadrotor_state();
  return ImuTruth{world.time(), s.world_T_body.linear(), s.world_v, s.body_rate};
}

void add_drone(PhysicsWorld* world, const Eigen::Vector3d& world_p) {
  const QuadrotorParams params;
  QuadrotorBodySpec spec;
  spec.mass = params.mass;
  spec.inertia = params.inertia;
  spec.hull_points = approximate_hull_points(params);
  spec.world_T_body.translation() = world_p;
  world->add_quadrotor(spec);
}

ImuSpec no_walk() {
  ImuSpec spec;
  spec.gyro_random_walk = 0.0;
  spec.accel_random_walk = 0.0;
  return spec;
}

// Mean of the samples of a run: bias + truth, the noise averaging out.
struct Means {
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_true_force_error = Eigen::Vector3d::Zero();
  int count = 0;
};

TEST(ImuModel, AtRestOnTheGroundReadsMinusGravityPlusBias) {
  PhysicsWorld world;
  add_drone(&world, Eigen::Vector3d(0, 0, -0.085));
  for (int n = 0; n < 500; ++n) world.step();  // settle on the skids
  ImuModel imu(no_walk(), Random(3));
  imu.reset(truth_of(world));
  Means m;
  ImuSample s;
  double max_force_error = 0.0;
  for (int n = 0; n < 4000; ++n) {
    world.step();
    if (imu.step(truth_of(world), &s)) {
      m.gyro += s.gyro;
      m.accel += s.accel;
      ++m.count;
    }
    max_force_error = std::max(max_force_error, (imu.true_specific_force() - Eigen::Vector3d(0, 0, -kG)).norm());
  }
  ASSERT_EQ(m.count, 1600);  // 400 Hz over 4 s
  m.gyro /= m.count;
  m.accel /= m.count;
  std::printf("[ imu rest ] mean accel (%.4f %.4f %.4f), bias (%.4f %.4f %.4f), step force error "
              "max %.2e\n", m.accel.x(), m.accel.y(), m.accel.z(), imu.accel_bias().x(),
              imu.accel_bias().y(), imu.accel_bias().z(), max_force_error);
  EXPECT_LT(max_force_error, 0.05);  // Bullet's resting contact is quiet
  EXPECT_LT((m.accel - imu.accel_bias() - Eigen::Vector3d(0, 0, -kG)).norm(), 5e-3);
  EXPECT_LT((m.gyro - imu.gyro_bias()).norm(), 5e-4);
  EXPECT_GT(imu.accel_bias().norm(), 0.01);  // a turn-on bias is there to be estimated
}

TEST(ImuModel, InFreeFallReadsZero) {
  PhysicsWorld world;
  add_drone(&world, Eigen::Vector3d(0, 0, -50.0));
  ImuModel imu(no_walk(), Random(4));
  imu.reset(truth_of(world));
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int count = 0;
  double max_force = 0.0;
  ImuSample s;
  for (int n = 0; n < 2000; ++n) {
    world.step();
    if (imu.step(truth_of(world), &s)) {
      mean += s.accel;
      ++count;
    }
    max_force = std::max(max_force, imu.true_specific_force().norm());
  }
  mean /= count;
  std::printf("[ imu free fall ] max |f| per step %.2e m/s^2\n", max_force);
  EXPECT_LT(max_force, 0.02);  // single-precision Bullet velocities, differenced over 1 ms
  EXPECT_LT((mean - imu.accel_bias()).norm(), 5e-3);
}

TEST(ImuModel, TiltedAtRestSeesGravityInBodyAxes) {
  ImuModel imu(ImuSpec{}, Random(5));
  ImuTruth truth;
  truth.world_R_body = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  imu.reset(truth);
  truth.t = 1e-3;
  ImuSample s;
  imu.step(truth, &s);
  // Rolled 90° right: the right wing (y_B) points down; specific force points up = −y_B.
  EXPECT_LT((imu.true_specific_force() - Eigen::Vector3d(0, -kG, 0)).norm(), 1e-12);
}

// Synthetic truth at rest, fed at `feed_hz`. Returns (sample − bias) · √Δt: white with std σ.
void normalised_noise(double feed_hz, int samples, std::vector<Eigen::Vector3d>* gyro,
                      std::vector<Eigen::Vector3d>* accel) {
  ImuSpec spec = no_walk();
  ImuModel imu(spec, Random(21));
  ImuTruth truth;
  imu.reset(truth);
  ImuSample s;
  double t_last = 0.0;
  for (long long n = 1; static_cast<int>(gyro->size()) < samples; ++n) {
    truth.t = static_cast<double>(n) / feed_hz;
    if (!imu.step(truth, &s)) continue;
    const double sqrt_dt = std::sqrt(s.t - t_last);
    t_last = s.t;
    gyro->push_back((s.gyro - imu.gyro_bias()) * sqrt_dt);
    accel->push_back((s.accel - imu.accel_bias() - Eigen::Vector3d(0, 0, -kG)) * sqrt_dt);
  }
}

Eigen::Vector3d std_of(const std::vector<Eigen::Vector3d>& x) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), sq = Eigen::Vector3d::Zero();
  for (const auto& v : x) mean += v;
  mean /= static_cast<double>(x.size());
  for (const auto& v : x) sq += (v - mean).cwiseAbs2();
  return (sq / static_cast<double>(x.size() - 1)).cwiseSqrt();
}

TEST(ImuModel, WhiteNoiseMatchesTheDensities) {
  const ImuSpec spec;
  for (double feed_hz : {400.0, 1000.0}) {
    std::vector<Eigen::Vector3d> g, a;
    normalised_noise(feed_hz, 200000, &g, &a);
    const Eigen::Vector3d sg = std_of(g) / spec.gyro_noise_density;
    const Eigen::Vector3d sa = std_of(a) / spec.accel_noise_density;
    std::printf("[ imu noise ] fed at %.0f Hz: gyro std/density (%.4f %.4f %.4f), accel (%.4f %.4f %.4f)\n",
                feed_hz, sg.x(), sg.y(), sg.z(), sa.x(), sa.y(), sa.z());
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(sg[k], 1.0, 0.01);
      EXPECT_NEAR(sa[k], 1.0, 0.01);
    }
  }
  // And the per-sample std at 400 Hz is σ·√400.
  std::vector<Eigen::Vector3d> g, a;
  normalised_noise(400.0, 50000, &g, &a);
  EXPECT_NEAR(std_of(g).x() / std::sqrt(1.0 / 400.0), spec.gyro_noise_density * 20.0,
              0.02 * spec.gyro_noise_density * 20.0);
}

TEST(ImuModel, BiasRandomWalkGrowsLikeSqrtTime) {
  ImuSpec spec;
  spec.gyro_noise_density = 0.0;
  spec.accel_noise_density = 0.0;
  const int kRuns = 300;
  const double kTimes[] = {1.0, 4.0, 16.0};
  // Std over runs and axes of b(t) − b(0).
  double sum_g[3] = {0, 0, 0}, sum_a[3] = {0, 0, 0};
  Random seeds(77);
  for (int r = 0; r < kRuns; ++r) {
    ImuModel imu(spec, seeds.fork());
    ImuTruth truth;
    imu.reset(truth);
    const Eigen::Vector3d bg0 = imu.gyro_bias(), ba0 = imu.accel_bias();
    ImuSample s;
    long long n = 0;
    for (int k = 0; k < 3; ++k) {
      for (; n < static_cast<long long>(kTimes[k] * 400.0); ) {
        truth.t = static_cast<double>(++n) / 400.0;
        imu.step(truth, &s);
      }
      sum_g[k] += (imu.gyro_bias() - bg0).squaredNorm();
      sum_a[k] += (imu.accel_bias() - ba0).squaredNorm();
    }
  }
  for (int k = 0; k < 3; ++k) {
    const double std_g = std::sqrt(sum_g[k] / (3.0 * kRuns));
    const double std_a = std::sqrt(sum_a[k] / (3.0 * kRuns));
    const double expect_g = spec.gyro_random_walk * std::sqrt(kTimes[k]);
    const double expect_a = spec.accel_random_walk * std::sqrt(kTimes[k]);
    std::printf("[ imu bias walk ] t = %4.0f s: gyro %.3e (σ√t %.3e), accel %.3e (σ√t %.3e)\n",
                kTimes[k], std_g, expect_g, std_a, expect_a);
    // 900 values per estimate: the std of a std is ~2.4 %; 8 % is > 3σ.
    EXPECT_NEAR(std_g / expect_g, 1.0, 0.08);
    EXPECT_NEAR(std_a / expect_a, 1.0, 0.08);
  }
}

TEST(ImuModel, SaturatesAtItsRanges) {
  const ImuSpec spec;
  ImuModel imu(spec, Random(8));
  ImuTruth truth;
  imu.reset(truth);
  truth.body_rate = Eigen::Vector3d(60.0, -60.0, 1.0);
  truth.world_v = Eigen::Vector3d(1.0, 0.0, 0.0);  // 1 m/s in 2.5 ms: 400 m/s²
  truth.t = 1.0 / 400.0;
  ImuSample s;
  ASSERT_TRUE(imu.step(truth, &s));
  EXPECT_DOUBLE_EQ(s.gyro.x(), spec.gyro_range);
  EXPECT_DOUBLE_EQ(s.gyro.y(), -spec.gyro_range);
  EXPECT_DOUBLE_EQ(s.accel.x(), spec.accel_range);
  EXPECT_LT(std::abs(s.gyro.z() - 1.0), 0.1);
}

// Faults. A sample stream of a slowly turning IMU, with the given faults.
std::vector<ImuSample> fault_run(const ImuSpec& spec, double freeze_from = -1.0, double freeze_to = -1.0) {
  ImuModel imu(spec, Random(12));
  imu.set_fault_stream(Random(13));
  ImuTruth truth;
  imu.reset(truth);
  std::vector<ImuSample> out;
  ImuSample s;
  for (int n = 1; n <= 4000; ++n) {
    truth.t = n * 1e-3;
    truth.body_rate = Eigen::Vector3d(std::sin(truth.t), 0.2, 0.0);
    if (freeze_from >= 0.0 && std::abs(truth.t - freeze_from) < 1e-9) imu.freeze_until(freeze_to);
    if (imu.step(truth, &s)) out.push_back(s);
  }
  return out;
}

TEST(ImuModel, SpikesCorruptSingleSamplesAtTheirRateAndChangeNoOtherDraw) {
  const ImuSpec clean;
  ImuSpec spiky;
  spiky.spike_rate = 20.0;  // per second: 80 expected in 4 s
  spiky.spike_gyro = 10.0;
  spiky.spike_accel = 50.0;
  const auto a = fault_run(clean), b = fault_run(spiky);
  ASSERT_EQ(a.size(), b.size());
  int spikes = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a[k].gyro == b[k].gyro && a[k].accel == b[k].accel) continue;  // bit-identical: the streams are apart
    ++spikes;
    EXPECT_NEAR((b[k].gyro - a[k].gyro).norm(), 10.0, 1e-9) << k;
    EXPECT_NEAR((b[k].accel - a[k].accel).norm(), 50.0, 1e-9) << k;
  }
  ImuModel counter(spiky, Random(12));
  EXPECT_EQ(counter.spikes_injected(), 0);
  // Binomial(1600, 20/400): 80 ± 8.7; ±4σ.
  EXPECT_NEAR(spikes, 80, 35);
}

TEST(ImuModel, AFrozenDriverRepeatsItsLastSampleAndResumesOnTheSameStream) {
  const ImuSpec spec;
  const auto a = fault_run(spec), b = fault_run(spec, 1.0, 1.5 - 1e-6);  // set at 1 s, before that tick's sample
  ASSERT_EQ(a.size(), b.size());
  int frozen = 0;
  const ImuSample* held = nullptr;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].t, b[k].t) << "timestamps advance through a freeze";
    if (b[k].t > 1.0 - 1e-9 && b[k].t < 1.5 - 1e-6) {
      if (!held) held = &b[k - 1];
      EXPECT_EQ(b[k].gyro, held->gyro) << k;
      EXPECT_EQ(b[k].accel, held->accel) << k;
      ++frozen;
    } else {
      EXPECT_EQ(a[k].gyro, b[k].gyro) << "outside the freeze the samples are the same, k = " << k;
      EXPECT_EQ(a[k].accel, b[k].accel) << k;
    }
  }
  EXPECT_EQ(frozen, 200);  // 0.5 s at 400 Hz
}

TEST(ImuModel, CountsSaturatedSamples) {
  ImuSpec spec;
  spec.gyro_range = 0.5;  // |sin t| > 0.5 on (π/6, 5π/6) and (7π/6, 4) s: 2.43 s of the 4
  ImuModel imu(spec, Random(12));
  ImuTruth truth;
  imu.reset(truth);
  ImuSample s;
  int clipped = 0;
  for (int n = 1; n <= 4000; ++n) {
    truth.t = n * 1e-3;
    truth.body_rate = Eigen::Vector3d(std::sin(truth.t), 0.2, 0.0);
    if (imu.step(truth, &s)) clipped += std::abs(s.gyro.x()) == 0.5;  // clipped exactly at the range
  }
  EXPECT_EQ(imu.saturated_samples(), clipped);
  EXPECT_NEAR(clipped, (4.0 - 7.0 * M_PI / 6.0 + 4.0 * M_PI / 6.0) * 400, 10);
}

std::vector<double> samples_for(std::uint64_t seed) {
  ImuModel imu(ImuSpec{}, Random(seed));
  ImuTruth truth;
  imu.reset(truth);
  std::vector<double> out;
  ImuSample s;
  for (int n = 1; n <= 1000; ++n) {
    truth.t = n * 1e-3;
    truth.body_rate = Eigen::Vector3d(std::sin(truth.t), 0.0, 0.0);
    if (imu.step(truth, &s)) {
      out.insert(out.end(), s.gyro.data(), s.gyro.data() + 3);
      out.insert(out.end(), s.accel.data(), s.accel.data() + 3);
      out.push_back(s.t);
    }
  }
  return out;
}

TEST(ImuModel, SameSeedSameSamplesOtherSeedOthers) {
  const std::vector<double> a = samples_for(1), b = samples_for(1), c = samples_for(2);
  ASSERT_EQ(a.size(), 400u * 7u);
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(double)));
  int differing = 0;
  for (std::size_t i = 0; i < a.size(); ++i) differing += a[i] != c[i];
  EXPECT_GT(differing, static_cast<int>(a.size() * 6 / 7) - 10);  // everything but the timestamps
}

TEST(ImuModel, SamplesAtFourHundredHertzFromAOneKilohertzFeed) {
  ImuModel imu(ImuSpec{}, Random(9));
  ImuTruth truth;
  imu.reset(truth);
  ImuSample s;
  std::vector<double> times;
  for (int n = 1; n <= 1000; ++n) {
    truth.t = n * 1e-3;
    if (imu.step(truth, &s)) times.push_back(s.t);
  }
  ASSERT_EQ(times.size(), 400u);
  for (std::size_t k = 0; k < times.size(); ++k) {
    const double due = (k + 1) * 2.5e-3;
    EXPECT_GE(times[k], due - 1e-12);
    EXPECT_LT(times[k], due + 1e-3);  // the first physics step at or after the due time
  }
}

}  // namespace
}  // namespace rvs::engine
