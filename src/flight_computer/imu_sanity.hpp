// Onboard input sanity for the IMU driver: the flight computer cannot trust its drivers.
// Each sample is judged — non-finite, clipped at the sensor's full scale, a spike, or one of a run
// of bit-identical samples (a frozen driver) — and a bad one is replaced before it reaches the
// filter: by the last good sample across a short gap, by the commands the rate loop is tracking
// across a long one. A clipped reading is kept (its sign and lower bound are the best information
// there is) but trusted less. Replacements are propagated with inflated noise and counted.
#pragma once

#include <Eigen/Core>

#include "interface/onboard_io.hpp"

namespace rvs {

struct ImuSanitySettings {
  /// The driver's configured full scale (BMI088-like: ±2000 °/s, ±24 g). A reading within
  /// `saturation_margin` of it is taken as clipped: the true value is unknown.
  double gyro_range = 34.906585039886591;  ///< rad/s
  double accel_range = 235.3596;           ///< m/s²
  double saturation_margin = 0.995;
  /// A jump from the last good sample larger than this is a spike unless the next sample confirms
  /// it (a real step: a ball hit or a rate impulse changes the truth at once and stays).
  double max_gyro_jump = 15.0;    ///< rad/s
  double max_accel_jump = 80.0;   ///< m/s²
  /// This many bit-identical consecutive samples (all six values): the driver is frozen. With
  /// MEMS noise of a few LSB per axis one repeat is already improbable; eight is 20 ms at 400 Hz.
  int frozen_after = 8;
  /// A gap of more than this many replaced samples is bridged by the commands, not the last good
  /// sample (which grows stale while the drone manoeuvres).
  int hold_samples = 8;
  /// The filter's IMU noise densities are scaled by these for replaced samples: a few samples'
  /// hold of the last good one is nearly right (the truth changes little in milliseconds); a
  /// clipped reading or the commands can be off by the whole manoeuvre.
  double hold_noise_scale = 3.0;
  double noise_scale = 30.0;
};

enum class ImuVerdict {
  kGood,
  kNonFinite,  ///< NaN or Inf in any component
  kSaturated,  ///< a component at the full scale
  kSpike,      ///< an unconfirmed jump from the last good sample
  kFrozen,     ///< part of a run of bit-identical samples
};
const char* to_string(ImuVerdict verdict);

/// Counts of rejected samples, by verdict.
struct ImuSanityCounts {
  int non_finite = 0, saturated = 0, spikes = 0, frozen = 0;
  int replaced_by_command = 0;  ///< of those, bridged by the commands (long gaps)
  int total() const { return non_finite + saturated + spikes + frozen; }
};

class ImuSanity {
 public:
  explicit ImuSanity(const ImuSanitySettings& settings = {}) : settings_(settings) {}

  /// Judges `raw` and writes what the filter should use into `out` (raw itself when good).
  /// `command`: the rate/thrust command in force, `gyro_bias`/`accel_bias`: the filter's bias
  /// estimates (a command-based replacement is a raw reading, so the biases are added back).
  /// Returns the verdict; *noise_scale is 1 for a good sample, larger for a replaced one.
  ImuVerdict check(const ImuSample& raw, const RateThrustCommand& command, const Eigen::Vector3d& gyro_bias,
                   const Eigen::Vector3d& accel_bias, ImuSample* out, double* noise_scale);

  const ImuSanityCounts& counts() const { return counts_; }
  /// Consecutive samples replaced so far (0 while the stream is good).
  int bad_run() const { return bad_run_; }
  const ImuSanitySettings& settings() const { return settings_; }

 private:
  ImuVerdict judge(const ImuSample& raw);
  void count(ImuVerdict verdict);

  ImuSanitySettings settings_;
  ImuSanityCounts counts_;
  bool has_good_ = false;
  ImuSample last_good_;
  bool has_previous_ = false;
  ImuSample previous_;    // the last raw sample, for the frozen test
  int identical_run_ = 0;  // raw samples bit-identical to their predecessor, in a row
  bool has_candidate_ = false;
  ImuSample candidate_;   // an unconfirmed jump: accepted if the next sample agrees with it
  int bad_run_ = 0;
};

}  // namespace rvs
