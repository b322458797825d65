// The onboard flight computer (see flight_computer.hpp): the IMU check, perception, the task's
// pipeline (task_pipeline.hpp), the command repair and the fault report; the simulator's view of
// it. Nothing here allocates after construction.
#include "flight_computer/flight_computer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "flight_computer/task_pipeline.hpp"

namespace rvs {

namespace {

perception::PerceptionSettings perception_for(const FlightComputerSettings& s) {
  perception::PerceptionSettings p = s.perception;
  p.tracker.targets = s.targets > 0 ? s.targets : s.task == Task::kHoverOneTarget ? 1 : 2;
  return p;
}

}  // namespace

FlightComputer::FlightComputer(const FlightComputerSettings& settings)
    : settings_(settings), perception_(perception_for(settings)), imu_sanity_(settings.imu_sanity) {
  last_command_.thrust_acc = settings_.ekf.gravity;
  if (std::string e = settings_.validate(); !e.empty()) throw std::invalid_argument(e);
  switch (settings_.task) {
    case Task::kHoverOneTarget:
      pipeline_ = std::make_unique<TaskPipeline<HoverOneTargetLayout>>(settings_, settings_.hover_mpc);
      break;
    case Task::kHoverTwoTargets:
      pipeline_ = std::make_unique<TaskPipeline<HoverTwoTargetsLayout>>(settings_, settings_.hover_mpc);
      break;
    case Task::kAvoid:
      pipeline_ = std::make_unique<TaskPipeline<AvoidLayout>>(settings_, settings_.avoid_mpc);
      break;
  }
  publish_view();
}

FlightComputer::~FlightComputer() = default;

void FlightComputer::on_imu(const ImuSample& raw) {
  // The driver is not trusted: what reaches the filter is checked, and replaced if bad.
  ImuSample imu;
  double noise_scale = 1.0;
  const ImuVerdict verdict = imu_sanity_.check(raw, last_command_, status_.gyro_bias, status_.accel_bias, &imu, &noise_scale);
  pipeline_->imu(imu, noise_scale);
  update_fault_status();
  publish_view();
  if (!std::isfinite(imu.t)) return;
  last_imu_t_ = imu.t;
  gyro_.add(imu.t, imu.gyro - status_.gyro_bias);
  if (verdict == ImuVerdict::kGood) level_.propagate(imu.t, imu.gyro - status_.gyro_bias);
  else level_.lose();
}

void FlightComputer::on_measurements(const TargetMeasurements& z) {
  status_.last_observations = z;
  TaskMeasurement m;
  m.t_capture = z.t_capture;
  Vec3 body_p_j = Vec3::Zero();
  bool has_j = false;
  for (int i = 0; i < z.count && i < TargetMeasurements::kMaxObservations; ++i) {
    const auto& o = z.observations[i];
    const Vec3 body_p = settings_.body_R_camera * o.camera_p + settings_.body_p_camera;
    if (o.id == 0) {
      m.has_target = true;
      m.body_p = body_p;
    } else if (o.id == 1) {
      has_j = true;
      body_p_j = body_p;
    } else if (o.id == kObstacleId) {
      m.has_obstacle = true;
      m.body_p_obs = body_p;
    }
  }
  if (m.has_target && has_j && (body_p_j - m.body_p).norm() > 1e-6) {
    m.has_direction = true;
    m.body_r = (body_p_j - m.body_p).normalized();  // r = (p_j - p_i)/‖p_j - p_i‖ (Sec. II-A)
  }
  // Where down is, should this frame start the filter again after a reset (level_hold.hpp).
  if (level_.valid()) pipeline_->set_gravity_prior(level_.down());
  const EkfStatus st = pipeline_->measure(m);
  status_.last_measurement_status = st;
  if (st == EkfStatus::kOk) ++status_.measurements_used;
  else if (st != EkfStatus::kNotInitialised) ++status_.measurements_rejected;
  update_fault_status();
  publish_view();
}

void FlightComputer::on_rgbd_frame(const RgbdFrame& frame) {
  if (last_frame_t_ >= 0.0 && frame.t_capture > last_frame_t_) {
    const Eigen::Isometry3d motion =
        gyro_.camera_motion(last_frame_t_, frame.t_capture, settings_.body_R_camera, settings_.body_p_camera);
    perception_.process(frame, &frame_measurements_, &motion);
  } else {
    perception_.process(frame, &frame_measurements_);
  }
  last_frame_t_ = frame.t_capture;
  ++status_.frames_processed;
  publish_detections(frame.t_capture);
  on_measurements(frame_measurements_);
}

RateThrustCommand FlightComputer::compute_command(double t) {
  RateThrustCommand out;
  if (pipeline_->command(t, settings_, status_.last_observations, &status_, &out)) {
    // The filter's down, while it is trusted: its IMU stream real, its last frame not gated out.
    // A filter bridged over replaced samples, or one whose frames the gate refuses, may be
    // drifting towards the divergence that would hand it to the level hold.
    if (imu_sanity_.bad_run() == 0 && status_.last_measurement_status != EkfStatus::kRejectedByGate)
      level_.follow(status_.estimate[Part::kG], last_imu_t_);
  } else if (level_.valid()) {
    const ImpcSettings& bounds = settings_.task_mpc();
    const Vec4 u = level_.command(bounds.u_min, bounds.u_max, settings_.ekf.gravity);
    out.body_rate = u.head<3>();
    out.thrust_acc = u[3];
  }
  repair_command(&out);
  last_command_ = out;
  update_fault_status();
  publish_view();
  return out;
}

std::unique_ptr<OnboardComputer> make_onboard_computer(const FlightComputerSettings& settings) {
  return std::make_unique<FlightComputer>(settings);
}

// ---- the simulator's view ---------------------------------------------------------------------

void FlightComputer::publish_view() {
  OnboardView& v = view_;
  const FlightComputerStatus& st = status_;
  v.initialised = st.initialised;
  v.goal_set = st.goal_set;
  v.obstacle_tracked = st.obstacle_tracked;
  v.avoidance_engaged = st.avoidance_engaged;
  v.approaching_goal = st.approaching_goal;
  v.estimate.p = st.estimate[Part::kP];
  v.estimate.v = st.estimate[Part::kV];
  v.estimate.g = st.estimate[Part::kG];
  v.estimate.r = st.estimate[Part::kR];
  v.estimate.p_obs = st.estimate[Part::kPObs];
  v.estimate.v_obs = st.estimate[Part::kVObs];
  v.covariance_trace = st.covariance_trace;
  v.p_h = st.p_h;
  v.r_h = st.r_h;
  v.solver_iterations = st.mpc.iterations;
  v.qp_iterations = st.mpc.qp_iterations;
  v.solver_cost = st.mpc.cost;
  v.last_observations = st.last_observations;
  v.frames_processed = st.frames_processed;
  v.measurements_rejected = st.measurements_rejected;
  v.mode = st.faults.mode;
  v.filter_resets = st.faults.filter_resets;
  v.last_reset_reason = to_string(st.faults.last_reset_reason);
  v.mean_nis = st.faults.mean_nis;
  v.imu_rejected = st.faults.imu_rejected;
  v.commands_repaired = st.faults.commands_repaired;
}

// Each blob of the frame with the identity the tracker gave it (a track updated by this frame at
// that very pixel).
void FlightComputer::publish_detections(double t_capture) {
  const auto& blobs = perception_.blobs();
  view_.detection_count = std::min<int>(static_cast<int>(blobs.size()), OnboardView::kMaxDetections);
  for (int k = 0; k < view_.detection_count; ++k) {
    OnboardDetection& d = view_.detections[k];
    d.pixel = blobs[k].pixel;
    d.radius_px = blobs[k].radius_px;
    d.has_depth = blobs[k].has_depth;
    d.id = -1;
    for (int id = 0; id <= perception::TargetTracker::kObstacleId; ++id) {
      const auto& tr = perception_.tracker().track(id);
      if (tr.last_seen == t_capture && (tr.pixel - d.pixel).norm() < 1e-9) d.id = id;
    }
  }
}

// ---- fault handling ----------------------------------------------------------------------

const char* to_string(OnboardMode mode) {
  switch (mode) {
    case OnboardMode::kNominal: return "nominal";
    case OnboardMode::kPredictionOnly: return "prediction-only";
    case OnboardMode::kDegradedImu: return "degraded IMU";
    case OnboardMode::kReinitialising: return "re-initialising";
    case OnboardMode::kAcquiring: return "acquiring";
  }
  return "?";
}

// The last line of defence: whatever happened upstream, the flight controller gets a finite
// command inside the task's bounds (a non-finite one becomes level hover thrust).
void FlightComputer::repair_command(RateThrustCommand* cmd) {
  const ImpcSettings& mpc = settings_.task_mpc();
  Vec4 u(cmd->body_rate.x(), cmd->body_rate.y(), cmd->body_rate.z(), cmd->thrust_acc);
  bool repaired = false;
  if (!u.allFinite()) {
    u = Vec4(0.0, 0.0, 0.0, settings_.ekf.gravity);
    repaired = true;
  }
  const Vec4 bounded = u.cwiseMax(mpc.u_min).cwiseMin(mpc.u_max);
  repaired = repaired || bounded != u;
  cmd->body_rate = bounded.head<3>();
  cmd->thrust_acc = bounded[3];
  status_.faults.commands_repaired += repaired;
}

void FlightComputer::update_fault_status() {
  OnboardFaultStatus& f = status_.faults;
  f.imu_rejected = imu_sanity_.counts();
  pipeline_->report_health(&f);
  if (!status_.initialised && f.filter_resets == 0) f.mode = OnboardMode::kAcquiring;
  else if (f.filter_resets > 0 && f.last_accepted_t < f.last_reset_t) f.mode = OnboardMode::kReinitialising;
  else if (imu_sanity_.bad_run() > 0) f.mode = OnboardMode::kDegradedImu;
  else if (last_imu_t_ - f.last_accepted_t > settings_.prediction_only_after) f.mode = OnboardMode::kPredictionOnly;
  else f.mode = OnboardMode::kNominal;
}

}  // namespace rvs
