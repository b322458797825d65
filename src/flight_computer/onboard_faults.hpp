// What the flight computer reports about the faults it met: how it is flying now, the
// IMU samples it would not trust, the filter re-initialisations and the commands it had to repair.
#pragma once

#include "estimation/filter_health.hpp"
#include "flight_computer/imu_sanity.hpp"
#include "interface/onboard_computer.hpp"

namespace rvs {

struct OnboardFaultStatus {
  OnboardMode mode = OnboardMode::kAcquiring;
  ImuSanityCounts imu_rejected;   ///< samples replaced, by verdict
  int filter_resets = 0;          ///< filters declared diverged and re-initialised
  double last_reset_t = -1.0;     ///< s (filter time), -1: none
  FilterFault last_reset_reason = FilterFault::kNone;
  double mean_nis = 0.0;          ///< windowed mean NIS / dof of the accepted updates
  int gate_rejections_in_a_row = 0;
  double last_accepted_t = -1.0;  ///< capture time of the last accepted measurement (s)
  int commands_repaired = 0;      ///< commands that were not finite (replaced by hover) or out of bounds
};

}  // namespace rvs
