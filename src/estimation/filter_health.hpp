// Divergence detection for the iterated EKF. A filter that has lost the truth shows it in
// its innovations long before anyone sees the state: measurements it gates out frame after frame,
// or accepted ones whose normalised innovation squared (NIS) stays far above its expectation (the
// measurement's dimension), or a covariance that is no longer finite or has exploded. The flight
// computer re-initialises a filter this monitor declares diverged.
#pragma once

#include <array>
#include <string>

#include "estimation/iterated_ekf.hpp"
#include "interface/onboard_settings.hpp"

namespace rvs {

enum class FilterFault {
  kNone,
  kNonFinite,           ///< state or covariance not finite
  kCovarianceExploded,  ///< covariance trace above the bound
  kGateRejections,      ///< too many consecutive gated frames
  kInconsistent,        ///< windowed mean NIS / dof above the bound
};
const char* to_string(FilterFault fault);

class FilterHealth {
 public:
  static constexpr int kMaxWindow = 128;
  explicit FilterHealth(const FilterHealthSettings& settings = {}) : settings_(settings) {}

  /// After every measurement update: its status and, when the gate looked at it, NIS and dof.
  FilterFault observe_update(EkfStatus status, double nis, int dof);
  /// After any filter step: whether the state and covariance are finite, and the covariance trace.
  FilterFault observe_state(bool finite, double covariance_trace) const;

  /// Clears the history (after the filter was re-initialised).
  void reset();

  int consecutive_rejections() const { return rejections_; }
  /// Mean NIS / dof over the window (0 until it holds an update).
  double mean_nis() const { return count_ > 0 ? sum_ / count_ : 0.0; }
  const FilterHealthSettings& settings() const { return settings_; }

 private:
  FilterHealthSettings settings_;
  int rejections_ = 0;
  std::array<double, kMaxWindow> window_{};
  int next_ = 0, count_ = 0;
  double sum_ = 0.0;
};

}  // namespace rvs
