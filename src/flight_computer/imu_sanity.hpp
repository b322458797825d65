// Onboard input sanity for the IMU driver: the flight computer cannot trust its drivers.
// Each sample is judged — non-finite, clipped at the sensor's full scale, a spike, or one of a run
// of bit-identical samples (a frozen driver) — and a bad one is replaced before it reaches the
// filter: by the last good sample across a short gap, by the commands the rate loop is tracking
// across a long one. A clipped reading is kept (its sign and lower bound are the best information
// there is) but trusted less. Replacements are propagated with inflated noise and counted.
#pragma once

#include <Eigen/Core>

#include "interface/onboard_computer.hpp"
#include "interface/onboard_io.hpp"
#include "interface/onboard_settings.hpp"

namespace rvs {

enum class ImuVerdict {
  kGood,
  kNonFinite,  ///< NaN or Inf in any component
  kSaturated,  ///< a component at the full scale
  kSpike,      ///< an unconfirmed jump from the last good sample
  kFrozen,     ///< part of a run of bit-identical samples
};
const char* to_string(ImuVerdict verdict);

/// Counts of rejected samples, by verdict.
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
