// One task's onboard pipeline (flight_computer.cpp builds the one the task needs): the supervised
// filter on the task's robocentric layout, the hover goal, and the controller that flies it — the
// iMPC (with the avoid task's handover to the hover iMPC) or the IBVS baseline.
#pragma once

#include <algorithm>
#include <array>

#include "control/ibvs.hpp"
#include "control/impc.hpp"
#include "flight_computer/controller_handover.hpp"
#include "flight_computer/filter_supervisor.hpp"
#include "flight_computer/flight_computer.hpp"
#include "flight_computer/hover_goal.hpp"

namespace rvs {

struct FlightComputer::Pipeline {
  virtual ~Pipeline() = default;
  /// An IMU sample; noise_scale > 1 for one the sanity check replaced.
  virtual EkfStatus imu(const ImuSample& s, double noise_scale) = 0;
  virtual EkfStatus measure(const TaskMeasurement& z) = 0;
  /// The filter's health and re-initialisations (fills the filter fields of `faults`).
  virtual void report_health(OnboardFaultStatus* faults) const = 0;
  /// `observed`: the last frame's measurements (the IBVS baseline servos on them). True when the
  /// task's controller flew; false while the filter or the goal is not ready (`out` then holds
  /// level hover thrust).
  virtual bool command(double t, const FlightComputerSettings& settings, const TargetMeasurements& observed,
                       FlightComputerStatus* status, RateThrustCommand* out) = 0;
  /// The gravity direction the filter starts from when it initialises again (level_hold.hpp).
  virtual void set_gravity_prior(const Vec3& down) = 0;
};

template <class L>
class TaskPipeline final : public FlightComputer::Pipeline {
 public:
  TaskPipeline(const FlightComputerSettings& s, const ImpcSettings& mpc)
      : filter_(s.ekf, s.filter_health), controllers_(s, mpc), ibvs_(ibvs_settings(s, mpc)) {
    if (s.control_law == ControlLaw::kIbvs) {
      std::array<Vec3, kMaxTargets> camera_points{};
      for (int k = 0; k < s.goal_view_count; ++k) {
        camera_points[k] = s.body_R_camera.transpose() * (s.goal_view[k] - s.body_p_camera);
      }
      ibvs_.set_goal(camera_points, s.goal_view_count, s.body_R_camera, s.ekf.gravity);
    }
  }

  EkfStatus imu(const ImuSample& s, double noise_scale) override {
    const EkfStatus st = filter_.add_imu(s, noise_scale);
    drop_plans_after_a_reset();
    return st;
  }
  EkfStatus measure(const TaskMeasurement& z) override {
    const EkfStatus st = filter_.add_measurement(z);
    drop_plans_after_a_reset();
    return st;
  }
  void report_health(OnboardFaultStatus* faults) const override { filter_.report(faults); }
  void set_gravity_prior(const Vec3& down) override { filter_.set_gravity_prior(down); }

  bool command(double t, const FlightComputerSettings& settings, const TargetMeasurements& observed,
               FlightComputerStatus* status, RateThrustCommand* out) override {
    const IteratedEkf<L>& filter = filter_.filter();
    status->initialised = filter.initialised();
    out->t = t;
    out->body_rate.setZero();
    out->thrust_acc = settings.ekf.gravity;
    if (!filter.initialised()) return false;
    const auto x = filter.task_state();
    export_estimate(x, status);
    if (!goal_set_ && filter.time() - filter_.init_time() >= settings.goal_delay) {
      goal_ = hover_goal(x, settings);
      controllers_.set_goal(goal_);
      goal_set_ = true;
    }
    status->goal_set = goal_set_;
    if (!goal_set_) return false;
    // Re-initialised (a diverged filter): no controller until the new velocity estimate has settled,
    // as at power-up; the goal is kept.
    if (filter_.resets() > 0 && filter.time() - filter_.init_time() < settings.goal_delay) return false;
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
      const ManifoldState<L> x_init = predict(x, settings.task_mpc().actuation_delay);
      status->mpc = controllers_.solve(x_init, filter.obstacle_tracked(), settings, status);
      status->last_mpc_status = status->mpc.status;
      last_command_ = status->mpc.command;
    }
    out->body_rate = last_command_.template head<3>();
    out->thrust_acc = last_command_[3];
    return true;
  }

 private:
  static IbvsSettings ibvs_settings(const FlightComputerSettings& s, const ImpcSettings& mpc) {
    IbvsSettings b = s.ibvs;
    b.u_min = mpc.u_min;  // the same input bounds as the iMPC: a fair comparison
    b.u_max = mpc.u_max;
    return b;
  }

  // The goal stays through a re-initialisation: p_h and r_h are where the targets should be in the
  // body frame, whatever the filter thought before. The warm starts were planned from the diverged
  // estimate and go.
  void drop_plans_after_a_reset() {
    if (filter_.resets() == resets_seen_) return;
    resets_seen_ = filter_.resets();
    controllers_.reset();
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

  // The estimate carried forward through the model with the command in force (actuation delay).
  ManifoldState<L> predict(ManifoldState<L> x, double horizon) const {
    constexpr double kStep = 0.005;
    for (double t = 0.0; t < horizon - 1e-9; t += kStep) {
      x = RobocentricModel<L>::step(x, body_input_from_command(last_command_), std::min(kStep, horizon - t));
    }
    return x;
  }

  void export_estimate(const ManifoldState<L>& x, FlightComputerStatus* status) const {
    const IteratedEkf<L>& filter = filter_.filter();
    status->estimate.x.setZero();
    for (Part p : L::kOrder) status->estimate[p] = x[p];
    if constexpr (!L::has(Part::kPObs)) status->estimate[Part::kPObs] = kParkedObstacle;
    status->obstacle_tracked = filter.obstacle_tracked();
    status->gyro_bias = filter.state()[Part::kBg];
    status->accel_bias = filter.state()[Part::kBa];
    status->covariance_trace = filter.covariance().trace();
  }

  SupervisedFilter<L> filter_;
  ControllerHandover<L> controllers_;
  IbvsController ibvs_;
  HoverGoal<L> goal_;
  bool goal_set_ = false;
  int resets_seen_ = 0;
  Vec4 last_command_ = Vec4(0.0, 0.0, 0.0, 9.81);
};

}  // namespace rvs
