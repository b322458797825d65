// The filter under supervision: a diverged filter is no better than none, so every step is checked
// (non-finite state or covariance, exploded covariance, a run of gated measurements, a high mean
// NIS; estimation/filter_health.hpp) and a diverged filter starts again from the next measurements,
// as at power-up.
#pragma once

#include "estimation/filter_health.hpp"
#include "estimation/iterated_ekf.hpp"
#include "flight_computer/onboard_faults.hpp"

namespace rvs {

template <class L>
class SupervisedFilter {
 public:
  SupervisedFilter(const EkfSettings& ekf, const FilterHealthSettings& health) : filter_(ekf), health_(health) {}

  /// An IMU sample; noise_scale > 1 for one the sanity check replaced.
  EkfStatus add_imu(const ImuSample& s, double noise_scale) {
    const EkfStatus st = filter_.add_imu(s, noise_scale);
    note_initialised();
    if (filter_.initialised()) check_state();
    return st;
  }

  EkfStatus add_measurement(const TaskMeasurement& z) {
    const EkfStatus st = filter_.add_measurement(z);
    note_initialised();
    if (st == EkfStatus::kOk || st == EkfStatus::kRejectedByGate) {
      if (st == EkfStatus::kOk) last_accepted_t_ = z.t_capture;
      const FilterFault f = health_.observe_update(st, filter_.last_nis(), filter_.last_dof());
      if (f != FilterFault::kNone) reinitialise(f);
      else check_state();
    }
    return st;
  }

  /// The filter fields of `faults`: re-initialisations, why, the windowed NIS.
  void report(OnboardFaultStatus* faults) const {
    faults->filter_resets = resets_;
    faults->last_reset_t = last_reset_t_;
    faults->last_reset_reason = last_reset_reason_;
    faults->mean_nis = health_.mean_nis();
    faults->gate_rejections_in_a_row = health_.consecutive_rejections();
    faults->last_accepted_t = last_accepted_t_;
  }

  const IteratedEkf<L>& filter() const { return filter_; }
  /// Where down is for the next initialisation (IteratedEkf::set_gravity_prior).
  void set_gravity_prior(const Vec3& down) { filter_.set_gravity_prior(down); }
  /// Filter time of the (latest) initialisation (s); -1 while not initialised.
  double init_time() const { return init_time_; }
  /// Re-initialisations so far: whoever planned on the old estimate must drop that plan.
  int resets() const { return resets_; }

 private:
  void note_initialised() {
    if (filter_.initialised() && init_time_ < 0.0) init_time_ = filter_.time();
  }

  // Checked after every step. The obstacle's block is left out: it is parked at 100 m σ while
  // untracked.
  void check_state() {
    const auto& P = filter_.covariance();
    double trace = P.trace();
    if constexpr (L::has(Part::kPObs)) {
      using FL = typename IteratedEkf<L>::Layout;
      for (Part p : {Part::kPObs, Part::kVObs}) trace -= P.diagonal().segment(FL::tangent(p), tangent_size(p)).sum();
    }
    const bool finite = filter_.state().x.allFinite() && P.allFinite();
    const FilterFault f = health_.observe_state(finite, trace);
    if (f != FilterFault::kNone) reinitialise(f);
  }

  void reinitialise(FilterFault why) {
    ++resets_;
    last_reset_t_ = filter_.time();
    last_reset_reason_ = why;
    filter_.reset();
    health_.reset();
    init_time_ = -1.0;  // set again when the filter initialises
  }

  IteratedEkf<L> filter_;
  FilterHealth health_;
  double init_time_ = -1.0;
  int resets_ = 0;
  double last_reset_t_ = -1.0;
  FilterFault last_reset_reason_ = FilterFault::kNone;
  double last_accepted_t_ = -1.0;
};

}  // namespace rvs
