// IMU error model: discrete white noise σ/√Δt and bias random walk σ_b·√Δt per sample, over the
// sample's actual interval (2 or 3 ms when 400 Hz is taken from a 1 kHz physics step).
#include "engine/sensors/imu_model.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace rvs::engine {

ImuModel::ImuModel(const ImuSpec& spec, Random rng) : spec_(spec), rng_(rng) {
  assert(spec_.rate_hz > 0.0);
  gyro_bias_ = draw(spec_.gyro_turn_on_bias);
  accel_bias_ = draw(spec_.accel_turn_on_bias);
}

Eigen::Vector3d ImuModel::draw(double sigma) {
  // Always three draws, whatever sigma: the stream stays aligned when a parameter is zeroed.
  const double x = rng_.normal(), y = rng_.normal(), z = rng_.normal();
  return sigma * Eigen::Vector3d(x, y, z);
}

Eigen::Vector3d ImuModel::saturate(const Eigen::Vector3d& v, double range) {
  return v.cwiseMax(-range).cwiseMin(range);
}

// One Bernoulli draw per sample (p = spike_rate / rate_hz) and, always, a direction for each
// sensor: the fault stream advances the same way whether a spike happens or not.
void ImuModel::add_spike(ImuSample* out, bool apply) {
  if (!(spec_.spike_rate > 0.0)) return;
  const bool spike = fault_rng_.uniform() < spec_.spike_rate / spec_.rate_hz && apply;
  const Eigen::Vector3d dg(fault_rng_.normal(), fault_rng_.normal(), fault_rng_.normal());
  const Eigen::Vector3d da(fault_rng_.normal(), fault_rng_.normal(), fault_rng_.normal());
  if (!spike) return;
  ++spikes_;
  out->gyro += spec_.spike_gyro * dg.normalized();
  out->accel += spec_.spike_accel * da.normalized();
}

void ImuModel::reset(const ImuTruth& truth) {
  started_ = true;
  t_previous_ = truth.t;
  world_v_previous_ = truth.world_v;
  step_specific_force_ = -truth.world_R_body.transpose() * spec_.world_gravity;
  t_start_ = truth.t;
  next_sample_ = 1;
  interval_ = 0.0;
  rate_integral_.setZero();
  force_integral_.setZero();
}

bool ImuModel::step(const ImuTruth& truth, ImuSample* out) {
  if (!started_) {
    reset(truth);
    return false;
  }
  const double dt = truth.t - t_previous_;
  assert(dt > 0.0 && "ImuModel::step needs increasing time");
  const Eigen::Vector3d world_a = (truth.world_v - world_v_previous_) / dt;
  step_specific_force_ = truth.world_R_body.transpose() * (world_a - spec_.world_gravity);
  t_previous_ = truth.t;
  world_v_previous_ = truth.world_v;

  interval_ += dt;
  rate_integral_ += truth.body_rate * dt;
  force_integral_ += step_specific_force_ * dt;

  const double period = 1.0 / spec_.rate_hz;
  const double due = t_start_ + static_cast<double>(next_sample_) * period;
  if (truth.t < due - 1e-9 * period) return false;
  // A physics step longer than the period would skip samples; count them as taken.
  while (t_start_ + static_cast<double>(next_sample_) * period <= truth.t + 1e-9 * period) ++next_sample_;

  const double T = interval_;
  const double sqrt_T = std::sqrt(T);
  // Fixed draw order (gyro noise, accel noise, gyro walk, accel walk) keeps runs reproducible.
  const Eigen::Vector3d gyro_noise = draw(spec_.gyro_noise_density / sqrt_T);
  const Eigen::Vector3d accel_noise = draw(spec_.accel_noise_density / sqrt_T);
  out->t = truth.t;
  out->gyro = rate_integral_ / T + gyro_bias_ + gyro_noise;
  out->accel = force_integral_ / T + accel_bias_ + accel_noise;
  gyro_bias_ += draw(spec_.gyro_random_walk * sqrt_T);
  accel_bias_ += draw(spec_.accel_random_walk * sqrt_T);
  // A frozen driver repeats its last sample. Every draw above (and the spike draws) still happens,
  // so the streams, and every sample after the freeze, are the same as without the fault.
  const bool frozen = has_output_ && out->t < frozen_until_;
  add_spike(out, !frozen);
  if (frozen) {
    out->gyro = last_output_.gyro;
    out->accel = last_output_.accel;
    ++frozen_;
  } else {
    const Eigen::Vector3d gyro = saturate(out->gyro, spec_.gyro_range), accel = saturate(out->accel, spec_.accel_range);
    saturated_ += gyro != out->gyro || accel != out->accel;
    out->gyro = gyro;
    out->accel = accel;
  }
  last_output_ = *out;
  has_output_ = true;

  interval_ = 0.0;
  rate_integral_.setZero();
  force_integral_.setZero();
  return true;
}

}  // namespace rvs::engine
