// Synthetic flights for filter tests: a rigid body flown in the world frame with smooth, exciting
// motion in front of two targets (and optionally a thrown ball), sampled as a noisy IMU with bias
// random walks and as noisy target measurements — the continuous model with known noise.
#pragma once

#include <cmath>
#include <vector>

#include "estimation/iterated_ekf.hpp"
#include "manifold/so3.hpp"
#include "support/random_samples.hpp"

namespace rvs::testing {

struct SyntheticFlightSpec {
  double duration = 10.0;         ///< s
  double imu_rate = 400.0;        ///< Hz
  int imu_per_measurement = 10;   ///< 40 Hz camera
  double excitation = 1.0;        ///< scales the motion (0: constant velocity, no rotation)
  ImuNoise imu;                   ///< noise the IMU really has
  double target_sigma = 0.02;     ///< m
  double direction_sigma = 0.02;  ///< rad
  double obstacle_sigma = 0.05;   ///< m
  Vec3 initial_velocity = Vec3::Zero();  ///< m/s, world
  Vec3 gyro_bias = Vec3::Zero();         ///< rad/s at t = 0
  Vec3 accel_bias = Vec3::Zero();        ///< m/s² at t = 0
  Vec3 target_i{3.0, -0.25, -1.5};
  Vec3 target_j{3.0, 0.25, -1.5};
  bool throw_ball = false;
  Vec3 ball_position{6.0, 0.3, -2.0};  ///< world, at t = 0
  Vec3 ball_velocity{-7.0, 0.0, -1.0};
};

struct SyntheticSample {
  double t = 0.0;
  ImuSample imu;
  bool has_measurement = false;
  TaskMeasurement measurement;
  ManifoldState<Append<AvoidLayout, Part::kBg, Part::kBa>::type> truth;  ///< every part, body frame
};

/// Generates the flight; sample k holds the IMU reading at t_k that is in force on [t_k, t_{k+1}).
inline std::vector<SyntheticSample> synthetic_flight(const SyntheticFlightSpec& spec, std::uint64_t seed) {
  Samples s(seed);
  const double dt = 1.0 / spec.imu_rate;
  const int steps = static_cast<int>(std::lround(spec.duration * spec.imu_rate));
  const Vec3 g_W(0, 0, 9.81);
  Mat3 R = Mat3::Identity();
  Vec3 x(0, 0, -1.5), v = spec.initial_velocity;
  Vec3 b_g = spec.gyro_bias, b_a = spec.accel_bias;
  Vec3 ball = spec.ball_position, ball_v = spec.ball_velocity;
  const double k = spec.excitation;
  std::vector<SyntheticSample> out;
  out.reserve(static_cast<std::size_t>(steps));
  for (int i = 0; i < steps; ++i) {
    const double t = i * dt;
    // Smooth excitation: body rates and world accelerations as sums of sines (rad/s, m/s²).
    const Vec3 w = k * Vec3(0.6 * std::sin(1.1 * t), 0.5 * std::sin(0.7 * t + 1.0), 0.4 * std::sin(0.5 * t + 2.0));
    // Zero at t = 0: the filter initialises gravity from the accelerometer near rest.
    const Vec3 a_W = k * Vec3(1.2 * std::sin(0.9 * t), 1.0 * std::sin(1.3 * t), 0.8 * std::sin(0.8 * t));
    const Vec3 f = R.transpose() * (a_W - g_W);  // specific force, held over the interval

    SyntheticSample smp;
    smp.t = t;
    auto& tr = smp.truth;
    tr[Part::kP] = R.transpose() * (spec.target_i - x);
    tr[Part::kV] = R.transpose() * v;
    tr[Part::kPObs] = R.transpose() * (ball - x);
    tr[Part::kVObs] = R.transpose() * ball_v;
    tr[Part::kG] = R.transpose() * g_W;
    tr[Part::kR] = R.transpose() * (spec.target_j - spec.target_i).normalized();
    tr[Part::kBg] = b_g;
    tr[Part::kBa] = b_a;

    const double sg = spec.imu.gyro_noise_density / std::sqrt(dt);
    const double sa = spec.imu.accel_noise_density / std::sqrt(dt);
    smp.imu.t = t;
    smp.imu.gyro = w + b_g + s.normal_vector<3>(sg);
    smp.imu.accel = f + b_a + s.normal_vector<3>(sa);
    if (i % spec.imu_per_measurement == 0) {
      smp.has_measurement = true;
      auto& z = smp.measurement;
      z.t_capture = t;
      z.has_target = true;
      z.body_p = tr[Part::kP] + s.normal_vector<3>(spec.target_sigma);
      z.has_direction = true;
      z.body_r = s2::boxplus(tr[Part::kR], s.normal_vector<2>(spec.direction_sigma));
      z.has_obstacle = spec.throw_ball;
      z.body_p_obs = tr[Part::kPObs] + s.normal_vector<3>(spec.obstacle_sigma);
    }
    out.push_back(smp);

    // Integrate the world-frame rigid body over [t, t + dt) with the held ω and f (fine substeps).
    constexpr int kSub = 10;
    const double h = dt / kSub;
    for (int j = 0; j < kSub; ++j) {
      const Mat3 Rm = R * so3::Exp(w * (j + 0.5) * h);
      const Vec3 a = Rm * f + g_W;
      x += h * v + 0.5 * h * h * a;
      v += h * a;
    }
    R = R * so3::Exp(w * dt);
    ball += dt * ball_v + 0.5 * dt * dt * g_W;
    ball_v += dt * g_W;
    b_g += spec.imu.gyro_random_walk * std::sqrt(dt) * s.normal_vector<3>();
    b_a += spec.imu.accel_random_walk * std::sqrt(dt) * s.normal_vector<3>();
  }
  return out;
}

/// The truth restricted to the filter's layout.
template <class FilterState, class Truth>
FilterState truth_as(const Truth& truth) {
  FilterState out;
  for (Part p : FilterState::Layout::kOrder) out[p] = truth[p];
  return out;
}

}  // namespace rvs::testing
