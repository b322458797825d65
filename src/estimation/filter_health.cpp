// Divergence detection (see filter_health.hpp).
#include "estimation/filter_health.hpp"

#include <cmath>
#include <string>

namespace rvs {

const char* to_string(FilterFault fault) {
  switch (fault) {
    case FilterFault::kNone: return "none";
    case FilterFault::kNonFinite: return "non-finite state";
    case FilterFault::kCovarianceExploded: return "covariance exploded";
    case FilterFault::kGateRejections: return "consecutive gate rejections";
    case FilterFault::kInconsistent: return "innovations inconsistent (mean NIS)";
  }
  return "?";
}

std::string FilterHealthSettings::validate() const {
  if (max_gate_rejections < 1) return "filter health: max_gate_rejections must be at least 1";
  if (nis_window < 1 || nis_window > FilterHealth::kMaxWindow)
    return "filter health: nis_window must be 1 … " + std::to_string(FilterHealth::kMaxWindow) + " updates";
  if (!(max_mean_nis > 1.0)) return "filter health: max_mean_nis must exceed 1 (the consistent filter's mean)";
  if (!(max_covariance_trace > 0.0)) return "filter health: max_covariance_trace must be positive";
  return {};
}

FilterFault FilterHealth::observe_update(EkfStatus status, double nis, int dof) {
  if (status == EkfStatus::kRejectedByGate) {
    if (++rejections_ >= settings_.max_gate_rejections) return FilterFault::kGateRejections;
    return FilterFault::kNone;
  }
  if (status != EkfStatus::kOk || dof <= 0) return FilterFault::kNone;  // nothing was tested
  rejections_ = 0;
  // A running sum over a ring; re-summed when full so rounding cannot accumulate.
  const double value = nis / dof;
  if (count_ == settings_.nis_window) {
    sum_ -= window_[next_];
  } else {
    ++count_;
  }
  window_[next_] = value;
  sum_ += value;
  next_ = (next_ + 1) % settings_.nis_window;
  if (next_ == 0) {
    sum_ = 0.0;
    for (int i = 0; i < count_; ++i) sum_ += window_[i];
  }
  if (count_ == settings_.nis_window && mean_nis() > settings_.max_mean_nis) return FilterFault::kInconsistent;
  return FilterFault::kNone;
}

FilterFault FilterHealth::observe_state(bool finite, double covariance_trace) const {
  if (!finite || !std::isfinite(covariance_trace)) return FilterFault::kNonFinite;
  if (covariance_trace > settings_.max_covariance_trace) return FilterFault::kCovarianceExploded;
  return FilterFault::kNone;
}

void FilterHealth::reset() {
  rejections_ = 0;
  next_ = count_ = 0;
  sum_ = 0.0;
}

}  // namespace rvs
