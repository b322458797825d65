// The onboard flight computer (see flight_computer.hpp). One templated pipeline per task layout
// behind a small virtual interface; nothing here allocates after construction.
#include "flight_computer/flight_computer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <type_traits>

#include "manifold/so3.hpp"

namespace rvs {

const char* to_string(Task task) {
  switch (task) {
    case Task::kHoverOneTarget: return "hover-one-target";
    case Task::kHoverTwoTargets: return "hover-two-targets";
    case Task::kAvoid: return "avoid";
  }
  return "?";
}

const char* to_string(ControlLaw law) { return law == ControlLaw::kIbvs ? "ibvs" : "impc"; }

std::string FlightComputerSettings::validate() const {
  if (std::string e = hover_mpc.validate(); !e.empty()) return "controller (hover): " + e;
  if (std::string e = avoid_mpc.validate(); !e.empty()) return "controller (avoid): " + e;
  if (!hover_offset.allFinite()) return "hover offset must be finite";
  if (!(goal_delay >= 0.0)) return "goal_delay must be non-negative";
  if (!(actuation_delay >= 0.0 && actuation_delay <= 0.2)) return "actuation_delay must be in [0, 0.2] s";
  if (!body_p_camera.allFinite() || !body_R_camera.allFinite() ||
      (body_R_camera.transpose() * body_R_camera - Mat3::Identity()).norm() > 1e-6) {
    return "camera extrinsic: body_R_camera must be a rotation";
  }
  if (!(ekf.target_sigma > 0 && ekf.direction_sigma > 0 && ekf.obstacle_sigma > 0)) {
    return "filter: measurement sigmas must be positive";
  }
  const int needed = task == Task::kHoverOneTarget ? 1 : 2;
  if (targets != 0 && (targets < needed || targets > kMaxTargets || (task == Task::kHoverOneTarget && targets != 1))) {
    return std::string("targets = ") + std::to_string(targets) + ": task " + to_string(task) + " needs " +
           (task == Task::kHoverOneTarget ? "exactly 1" : "2 to " + std::to_string(kMaxTargets));
  }
  if (goal_view_count < 0 || goal_view_count > kMaxTargets || (goal_view_count > 0 && goal_view_count < needed)) {
    return "goal view: needs the task's targets (" + std::to_string(needed) + " or more, at most " +
           std::to_string(kMaxTargets) + "), got " + std::to_string(goal_view_count);
  }
  if (control_law == ControlLaw::kIbvs) {
    if (std::string e = ibvs.validate(); !e.empty()) return e;
    if (task != Task::kHoverTwoTargets) return "the IBVS baseline flies the hover task only (controller{ task = \"hover\" })";
    if (goal_view_count < ibvs.min_points || targets < ibvs.min_points) {
      return "the IBVS baseline needs " + std::to_string(ibvs.min_points) +
             " targets and a goal view of them (hover{ goal = {x, y, z} }); got " + std::to_string(targets) + " targets";
    }
  }
  if (std::string e = filter_health.validate(); !e.empty()) return e;
  if (!(imu_sanity.gyro_range > 0.0 && imu_sanity.accel_range > 0.0)) return "IMU sanity: the ranges must be positive";
  return {};
}

// The recovery iMPC: the hover task's controller (its weights, horizon, rate bounds, one iteration
// linearised at the hover point) with two changes for the state a dodge leaves behind.
//   Thrust 2-16 m/s² (the avoidance range): a dodge can leave the drone tilted 60 deg and sinking
//     at 1-2 m/s, which 12 m/s² does not catch before the ground.
//   Q_g = 160 instead of 10: with the paper's tilt weight the return from a 1-2 m error rolls the
//     drone past 90 deg (the cheapest way down at minimum thrust is upside down).
// It stays linearised at the hover point with one iteration: full Gauss-Newton steps far from
// hover chatter between the rate bounds. Measurements: README, "Why the defaults are what they are".
ImpcSettings recovery_mpc_settings(const FlightComputerSettings& s) {
  ImpcSettings r = s.hover_mpc;
  r.u_min[3] = s.avoid_mpc.u_min[3];
  r.u_max[3] = s.avoid_mpc.u_max[3];
  r.Q.g = r.P_N.g = Vec2(160.0, 160.0);
  return r;
}

struct FlightComputer::Pipeline {
  virtual ~Pipeline() = default;
  virtual EkfStatus imu(const ImuSample& s) = 0;
  /// An IMU sample the sanity check replaced (noise_scale > 1); a pipeline without a filter
  /// health monitor treats it as any sample.
  virtual EkfStatus imu_scaled(const ImuSample& s, double noise_scale) {
    (void)noise_scale;
    return imu(s);
  }
  /// The filter's health and re-initialisations (fills the filter fields of `faults`).
  virtual void report_health(OnboardFaultStatus* faults) const { (void)faults; }
  virtual EkfStatus measure(const TaskMeasurement& z) = 0;
  /// `observed`: the last frame's measurements (the IBVS baseline servos on them).
  virtual void command(double t, const FlightComputerSettings& settings, const TargetMeasurements& observed,
                       FlightComputerStatus* status, RateThrustCommand* out) = 0;
};

namespace {

template <class L>
class TaskPipeline final : public FlightComputer::Pipeline {
 public:
  TaskPipeline(const FlightComputerSettings& s, const ImpcSettings& mpc)
      : filter_(s.ekf), mpc_(mpc, HoverGoal<L>{}), recovery_(make_recovery(s)), ibvs_(ibvs_settings(s, mpc)),
        health_(s.filter_health) {
    if (s.control_law == ControlLaw::kIbvs) {
      std::array<Vec3, kMaxTargets> camera_points{};
      for (int k = 0; k < s.goal_view_count; ++k) {
        camera_points[k] = s.body_R_camera.transpose() * (s.goal_view[k] - s.body_p_camera);
      }
      ibvs_.set_goal(camera_points, s.goal_view_count, s.body_R_camera, s.ekf.gravity);
    }
  }

  EkfStatus imu(const ImuSample& s) override { return imu_scaled(s, 1.0); }
  EkfStatus imu_scaled(const ImuSample& s, double noise_scale) override {
    const EkfStatus st = filter_.add_imu(s, noise_scale);
    if (filter_.initialised() && init_time_ < 0.0) init_time_ = filter_.time();
    if (filter_.initialised()) check_state();
    return st;
  }
  EkfStatus measure(const TaskMeasurement& z) override {
    const EkfStatus st = filter_.add_measurement(z);
    if (filter_.initialised() && init_time_ < 0.0) init_time_ = filter_.time();
    if (st == EkfStatus::kOk || st == EkfStatus::kRejectedByGate) {
      if (st == EkfStatus::kOk) last_accepted_t_ = z.t_capture;
      const FilterFault f = health_.observe_update(st, filter_.last_nis(), filter_.last_dof());
      if (f != FilterFault::kNone) reinitialise(f);
      else check_state();
    }
    return st;
  }
  void report_health(OnboardFaultStatus* faults) const override {
    faults->filter_resets = resets_;
    faults->last_reset_t = last_reset_t_;
    faults->last_reset_reason = last_reset_reason_;
    faults->mean_nis = health_.mean_nis();
    faults->gate_rejections_in_a_row = health_.consecutive_rejections();
    faults->last_accepted_t = last_accepted_t_;
  }

  void command(double t, const FlightComputerSettings& settings, const TargetMeasurements& observed,
               FlightComputerStatus* status, RateThrustCommand* out) override {
    status->initialised = filter_.initialised();
    out->t = t;
    out->body_rate.setZero();
    out->thrust_acc = settings.ekf.gravity;
    if (!filter_.initialised()) return;
    const auto x = filter_.task_state();
    export_estimate(x, status);
    if (!goal_set_ && filter_.time() - init_time_ >= settings.goal_delay) {
      goal_ = hover_goal(x, settings);
      mpc_.set_goal(goal_);
      mpc_.reset();
      if constexpr (kHasRecovery) {
        recovery_.set_goal(hover_part(goal_));
        recovery_.reset();
      }
      goal_set_ = true;
    }
    status->goal_set = goal_set_;
    if (!goal_set_) return;
    // Re-initialised (a diverged filter): hover thrust until the new velocity estimate has settled,
    // as at power-up; the goal is kept.
    if (resets_ > 0 && filter_.time() - init_time_ < settings.goal_delay) return;
    status->p_h = goal_.x_h[Part::kP];
    status->position_error = (x[Part::kP] - goal_.x_h[Part::kP]).norm();
    if constexpr (L::has(Part::kR)) {
      status->r_h = goal_.x_h[Part::kR];
      status->direction_error = s2::boxminus(x[Part::kR], goal_.x_h[Part::kR]).norm();
    }
    status->control_law = settings.control_law;
    if (settings.control_law == ControlLaw::kIbvs) {
      last_command_ = ibvs_command(x, observed, status);
    } else {
      const ManifoldState<L> x_init = predict(x, settings.actuation_delay);
      status->mpc = solve_impc(x_init, settings, status);
      status->last_mpc_status = status->mpc.status;
      last_command_ = status->mpc.command;
    }
    out->body_rate = last_command_.template head<3>();
    out->thrust_acc = last_command_[3];
  }

 private:
  static IbvsSettings ibvs_settings(const FlightComputerSettings& s, const ImpcSettings& mpc) {
    IbvsSettings b = s.ibvs;
    b.u_min = mpc.u_min;  // the same input bounds as the iMPC: a fair comparison
    b.u_max = mpc.u_max;
    return b;
  }

  // Sec. IV-E: record p0, r0 (and g0) and set p_h = p0 + offset, r_h by (21); or, with a taught
  // goal view, p_h = target i there and r0 towards target j, level.
  static HoverGoal<L> hover_goal(const ManifoldState<L>& x, const FlightComputerSettings& settings) {
    const double g = settings.ekf.gravity;
    if (settings.goal_view_count > 0) {
      const Vec3 r0 = settings.goal_view_count > 1 ? Vec3((settings.goal_view[1] - settings.goal_view[0]).normalized())
                                                   : Vec3::UnitY();
      // (21) with the heading θ that the view has: r_h = (s sin θ, s cos θ, c).
      return make_hover_goal<L>(settings.goal_view[0], Vec3(0.0, 0.0, g), r0, g, std::atan2(r0.x(), r0.y()));
    }
    const Vec3 r0 = L::has(Part::kR) ? Vec3(x[Part::kR]) : Vec3::UnitY();
    return make_hover_goal<L>(Vec3(x[Part::kP] + settings.hover_offset), x[Part::kG], r0, g);
  }

  // The IBVS baseline on the last frame's targets (all of them, in C).
  Vec4 ibvs_command(const ManifoldState<L>& x, const TargetMeasurements& z, FlightComputerStatus* status) const {
    std::array<Vec3, kMaxTargets> points{};
    int count = 0;
    for (int i = 0; i < z.count; ++i) {
      if (z.observations[i].id >= 0 && z.observations[i].id < kMaxTargets) points[count++] = z.observations[i].camera_p;
    }
    const IbvsController::Result r = ibvs_.command(points, count, x[Part::kG], x[Part::kV]);
    status->ibvs_servoing = r.servoing;
    status->ibvs_feature_error = r.feature_error;
    return r.command;
  }

  static constexpr bool kHasRecovery = L::has(Part::kPObs);
  struct NoRecovery {};
  // Avoid task: the hover iMPC that flies while no ball threatens (FlightComputerSettings::recovery).
  using RecoveryMpc = std::conditional_t<kHasRecovery, Impc<HoverTwoTargetsLayout>, NoRecovery>;
  static RecoveryMpc make_recovery(const FlightComputerSettings& s) {
    if constexpr (kHasRecovery) return RecoveryMpc(recovery_mpc_settings(s), HoverGoal<HoverTwoTargetsLayout>{});
    else return NoRecovery{};
  }

  // The hover parts (p, v, g, r) of an avoidance state or goal.
  static ManifoldState<HoverTwoTargetsLayout> hover_part(const ManifoldState<L>& x) {
    ManifoldState<HoverTwoTargetsLayout> h;
    for (Part p : HoverTwoTargetsLayout::kOrder) h[p] = x[p];
    return h;
  }
  static HoverGoal<HoverTwoTargetsLayout> hover_part(const HoverGoal<L>& goal) {
    return {hover_part(goal.x_h), goal.u_h};
  }

  // A tracked ball has passed once it moves away from the drone faster than kRecedingSpeed along the
  // line of sight: d‖p_obs‖/dt = p̂_obsᵀ (v_obs − v) (the rotation term −ω × p_obs does not change
  // the distance). The margin keeps a ball whose velocity estimate is still settling (it starts at
  // zero) from counting as gone; a passing ball recedes at metres per second.
  static constexpr double kRecedingSpeed = 0.5;  // m/s
  // (Instantiated only for the avoidance layout: solve_impc calls it under kHasRecovery.)
  static bool ball_receding(const ManifoldState<L>& x) {
    const Vec3 p_obs = x[Part::kPObs];
    return p_obs.dot(x[Part::kVObs] - x[Part::kV]) > kRecedingSpeed * p_obs.norm();
  }

  // recovery = kHover: the avoidance iMPC flies until a tracked ball has passed; then the hover
  // iMPC flies the return, and keeps flying until a tracked ball approaches again. Before the first
  // ball the avoidance iMPC hovers, as in the paper, so a dodge always starts from its own hover.
  // Each controller's warm start is dropped when it takes over: the other one flew meanwhile.
  ImpcResult solve_impc(const ManifoldState<L>& x_init, const FlightComputerSettings& settings,
                        FlightComputerStatus* status) {
    if constexpr (kHasRecovery) {
      if (settings.recovery == FlightComputerSettings::Recovery::kAvoid) {
        recovering_ = false;
      } else if (filter_.obstacle_tracked()) {
        const bool passed = ball_receding(x_init);
        if (recovering_ && !passed) mpc_.reset();
        if (!recovering_ && passed) recovery_.reset();
        recovering_ = passed;
      }
      status->avoidance_engaged = !recovering_;
      if (recovering_) return recovery_.solve(hover_part(x_init));
    }
    return mpc_.solve(x_init);
  }

  // The estimate carried forward through the model with the command in force (actuation delay).
  ManifoldState<L> predict(ManifoldState<L> x, double horizon) const {
    constexpr double kStep = 0.005;
    for (double t = 0.0; t < horizon - 1e-9; t += kStep) {
      x = RobocentricModel<L>::step(x, body_input_from_command(last_command_), std::min(kStep, horizon - t));
    }
    return x;
  }

  void export_estimate(const ManifoldState<L>& x, FlightComputerStatus* status) const {
    status->estimate.x.setZero();
    for (Part p : L::kOrder) status->estimate[p] = x[p];
    if constexpr (!L::has(Part::kPObs)) status->estimate[Part::kPObs] = kParkedObstacle;
    status->obstacle_tracked = filter_.obstacle_tracked();
    status->gyro_bias = filter_.state()[Part::kBg];
    status->accel_bias = filter_.state()[Part::kBa];
    status->covariance_trace = filter_.covariance().trace();
  }

  // A diverged filter is no better than none: non-finite or exploded covariance, checked after
  // every step. The obstacle's block is left out (it is parked at 100 m σ while untracked).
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

  // Start the filter again from the next measurements, as at power-up. The goal stays: p_h and r_h
  // are where the targets should be in the body frame, whatever the filter thought before. The
  // warm start was planned from the diverged estimate and goes.
  void reinitialise(FilterFault why) {
    ++resets_;
    last_reset_t_ = filter_.time();
    last_reset_reason_ = why;
    filter_.reset();
    health_.reset();
    mpc_.reset();
    if constexpr (kHasRecovery) recovery_.reset();
    init_time_ = -1.0;  // set again when the filter initialises
  }

  IteratedEkf<L> filter_;
  Impc<L> mpc_;
  RecoveryMpc recovery_;
  bool recovering_ = false;  // avoid task: the hover iMPC flies the return after a dodge
  IbvsController ibvs_;
  HoverGoal<L> goal_;
  bool goal_set_ = false;
  double init_time_ = -1.0;
  Vec4 last_command_ = Vec4(0.0, 0.0, 0.0, 9.81);
  FilterHealth health_;
  int resets_ = 0;
  double last_reset_t_ = -1.0;
  FilterFault last_reset_reason_ = FilterFault::kNone;
  double last_accepted_t_ = -1.0;
};

}  // namespace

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
  imu_sanity_.check(raw, last_command_, status_.gyro_bias, status_.accel_bias, &imu, &noise_scale);
  pipeline_->imu_scaled(imu, noise_scale);
  update_fault_status();
  publish_view();
  if (!std::isfinite(imu.t)) return;
  last_imu_t_ = imu.t;
  gyro_[gyro_next_] = {imu.t, imu.gyro - status_.gyro_bias};
  gyro_next_ = (gyro_next_ + 1) % kGyroHistory;
  gyro_count_ = std::min(gyro_count_ + 1, kGyroHistory);
}

// The camera's motion between two capture times, from the gyro alone (the drone's translation in
// 25 ms is centimetres; its rotation at up to 7 rad/s is what moves the image): body_before_R_body_now
// integrated sample by sample (zero-order hold), moved into the camera frame through the extrinsic.
Eigen::Isometry3d FlightComputer::camera_motion(double t_before, double t_now) const {
  Mat3 R = Mat3::Identity();
  double t_prev = -1.0;
  for (int k = 0; k < gyro_count_; ++k) {  // oldest first
    const auto& [t, w] = gyro_[(gyro_next_ - gyro_count_ + k + kGyroHistory) % kGyroHistory];
    if (t_prev >= 0.0) {
      const double a = std::max(t_prev, t_before), b = std::min(t, t_now);
      if (b > a) R = R * so3::Exp(Vec3(w * (b - a)));
    }
    t_prev = t;
  }
  Eigen::Isometry3d body_T_camera = Eigen::Isometry3d::Identity();
  body_T_camera.linear() = settings_.body_R_camera;
  body_T_camera.translation() = settings_.body_p_camera;
  Eigen::Isometry3d body_now_T_body_before = Eigen::Isometry3d::Identity();
  body_now_T_body_before.linear() = R.transpose();
  return body_T_camera.inverse() * body_now_T_body_before * body_T_camera;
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
  const EkfStatus st = pipeline_->measure(m);
  status_.last_measurement_status = st;
  if (st == EkfStatus::kOk) ++status_.measurements_used;
  else if (st != EkfStatus::kNotInitialised) ++status_.measurements_rejected;
  update_fault_status();
  publish_view();
}

void FlightComputer::on_rgbd_frame(const RgbdFrame& frame) {
  if (last_frame_t_ >= 0.0 && frame.t_capture > last_frame_t_) {
    const Eigen::Isometry3d motion = camera_motion(last_frame_t_, frame.t_capture);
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
  pipeline_->command(t, settings_, status_.last_observations, &status_, &out);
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
