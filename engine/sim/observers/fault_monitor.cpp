// Observer: the fault monitor. What was injected and how the onboard stack responded (modes,
// filter re-initialisations, estimate error, commands).
#include "engine/sim/game_loop.hpp"

namespace rvs::engine {

// After every other stream: a scenario without faults draws exactly what it drew before.
void GameLoop::setup_fault_streams() {
  imu_.set_fault_stream(rng_.fork());
  hole_rng_ = rng_.fork();
  if (camera_) camera_->set_fault_stream(hole_rng_.fork());
  faults_.filter_resets.reserve(64);  // nothing is allocated while stepping
}

// ‖p̂ − p‖ right after a command: the estimate was just exported (at the newest IMU sample, at
// most 3 ms old), so this is the filter's error, not the 50 Hz export's lag behind a pitching
// drone (ω × p is 8 m/s at 3 rad/s and 2.5 m).
void GameLoop::track_estimate_error() {
  auto& track = record_.estimate_error;
  if (!onboard_->view().initialised || track.size() == track.capacity()) return;
  const double e = (onboard_->view().estimate.p - true_state().p).norm();
  track.emplace_back(time(), e);
  faults_.max_estimate_error_m = std::max(faults_.max_estimate_error_m, e);
}

// Per tick: time in each degraded mode, and each re-initialisation with how long it took to fly
// on the new filter again.
void GameLoop::track_fault_response() {
  const OnboardView& f = onboard_->view();
  if (f.mode == OnboardMode::kPredictionOnly) faults_.prediction_only_s += kPhysicsDt;
  if (f.mode == OnboardMode::kDegradedImu) faults_.degraded_imu_s += kPhysicsDt;
  if (f.mode == OnboardMode::kReinitialising) faults_.reinitialising_s += kPhysicsDt;
  faults_.max_mean_nis = std::max(faults_.max_mean_nis, f.mean_nis);
  if (f.filter_resets > faults_.filter_reset_count) {
    faults_.filter_reset_count = f.filter_resets;
    if (faults_.filter_resets.size() < faults_.filter_resets.capacity()) {
      faults_.filter_resets.push_back({time(), f.last_reset_reason, -1.0});
    }
  }
  if (!faults_.filter_resets.empty() && faults_.filter_resets.back().recovered_after < 0.0 &&
      f.mode != OnboardMode::kReinitialising && f.initialised) {
    faults_.filter_resets.back().recovered_after = time() - faults_.filter_resets.back().t;
  }
}

/// Injected counts (from the sensors) and the onboard response so far.
FaultReport GameLoop::fault_report() const {
  FaultReport r = faults_;
  r.frames_dropped = frames_dropped_;
  r.imu_spikes = imu_.spikes_injected();
  r.imu_saturated = imu_.saturated_samples();
  r.imu_frozen = imu_.frozen_samples();
  const OnboardView& st = onboard_->view();
  r.frames_processed = st.frames_processed;
  r.measurements_rejected = st.measurements_rejected;
  r.imu_rejected = st.imu_rejected;
  r.commands_repaired = st.commands_repaired;
  return r;
}

}  // namespace rvs::engine
