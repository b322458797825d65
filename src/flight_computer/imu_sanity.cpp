// Onboard IMU sanity checks (see imu_sanity.hpp).
#include "flight_computer/imu_sanity.hpp"

#include <cmath>

namespace rvs {

const char* to_string(ImuVerdict verdict) {
  switch (verdict) {
    case ImuVerdict::kGood: return "good";
    case ImuVerdict::kNonFinite: return "non-finite";
    case ImuVerdict::kSaturated: return "saturated";
    case ImuVerdict::kSpike: return "spike";
    case ImuVerdict::kFrozen: return "frozen";
  }
  return "?";
}

namespace {

bool same_values(const ImuSample& a, const ImuSample& b) { return a.gyro == b.gyro && a.accel == b.accel; }

bool jumps(const ImuSample& from, const ImuSample& to, const ImuSanitySettings& s) {
  return (to.gyro - from.gyro).norm() > s.max_gyro_jump || (to.accel - from.accel).norm() > s.max_accel_jump;
}

}  // namespace

ImuVerdict ImuSanity::judge(const ImuSample& raw) {
  if (!std::isfinite(raw.t) || !raw.gyro.allFinite() || !raw.accel.allFinite()) return ImuVerdict::kNonFinite;

  identical_run_ = has_previous_ && same_values(raw, previous_) ? identical_run_ + 1 : 0;
  previous_ = raw;
  has_previous_ = true;
  // The samples before the run was long enough to tell were used; from here on none is.
  if (identical_run_ >= settings_.frozen_after - 1) return ImuVerdict::kFrozen;

  const double g = settings_.saturation_margin * settings_.gyro_range;
  const double a = settings_.saturation_margin * settings_.accel_range;
  const bool saturated = (raw.gyro.array().abs() >= g).any() || (raw.accel.array().abs() >= a).any();
  const ImuVerdict level = saturated ? ImuVerdict::kSaturated : ImuVerdict::kGood;

  // The jump test comes first: a spike large enough to clip is still a spike.
  if (has_good_ && jumps(last_good_, raw, settings_)) {
    // A jump is a spike unless the next sample is near it too: then the truth itself stepped.
    if (has_candidate_ && !jumps(candidate_, raw, settings_)) {
      has_candidate_ = false;
      return level;
    }
    candidate_ = raw;
    has_candidate_ = true;
    return ImuVerdict::kSpike;
  }
  has_candidate_ = false;
  return level;
}

void ImuSanity::count(ImuVerdict verdict) {
  switch (verdict) {
    case ImuVerdict::kGood: break;
    case ImuVerdict::kNonFinite: ++counts_.non_finite; break;
    case ImuVerdict::kSaturated: ++counts_.saturated; break;
    case ImuVerdict::kSpike: ++counts_.spikes; break;
    case ImuVerdict::kFrozen: ++counts_.frozen; break;
  }
}

ImuVerdict ImuSanity::check(const ImuSample& raw, const RateThrustCommand& command, const Eigen::Vector3d& gyro_bias,
                            const Eigen::Vector3d& accel_bias, ImuSample* out, double* noise_scale) {
  const ImuVerdict verdict = judge(raw);
  count(verdict);
  if (verdict == ImuVerdict::kGood) {
    last_good_ = raw;
    has_good_ = true;
    bad_run_ = 0;
    *out = raw;
    *noise_scale = 1.0;
    return verdict;
  }
  ++bad_run_;
  *noise_scale = settings_.noise_scale;
  // The replacement carries this sample's time (a non-finite one: none to carry, so the filter's
  // caller rejects it by time).
  out->t = raw.t;
  if (verdict == ImuVerdict::kSaturated) {
    // The truth is beyond the range: the clipped reading has its sign and is nearest to it (the
    // last good sample, from before a 6 rad/s stab, would say the drone is not turning at all).
    *out = raw;
  } else if (has_good_ && bad_run_ <= settings_.hold_samples) {
    *noise_scale = settings_.hold_noise_scale;
    out->gyro = last_good_.gyro;
    out->accel = last_good_.accel;
  } else {
    // Long gap: the flight controller tracks the commanded rate and the motors the thrust, so the
    // commands are the best guess of what the IMU would read (model (2): f_B = -a_T e3).
    out->gyro = command.body_rate + gyro_bias;
    out->accel = Eigen::Vector3d(0.0, 0.0, -command.thrust_acc) + accel_bias;
    ++counts_.replaced_by_command;
  }
  return verdict;
}

}  // namespace rvs
